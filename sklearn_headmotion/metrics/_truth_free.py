"""Head motion scored without a truth: coupled to its own speech, and moving as people do.

A talking-head generator's videos rarely come with a recording of the same speech to
compare with. These figures need only the motion and the speech it was made for:

- :func:`speech_coupling`: the peak correlation of head speed with the voice's log
  energy over lags of 0 to 0.5 s (the head before the voice, as people's heads lead it),
  minus the same against the other clips' speech, so that it is near zero for motion
  unrelated to the speech, however lively;
- :func:`motion_amplitude`, :func:`stillness`, :func:`velocity_mean_frequency`: how
  much, how often and at which rhythm the head moves;
- beside a reference population of real people (:func:`reference_population`), the
  distances of the velocity spectrum and of the speed histogram to theirs
  (:func:`truth_free_figures`).

Every figure but the two distances is a mean over clips, so its bootstrap over clips is
one weighted sum per resample; the distances pool per-clip sums the same way.
"""

import json
from importlib import resources
from numbers import Real

import numpy as np
from sklearn.utils import Bunch

from .._compat import Interval, validate_params
from .._sequences import check_sequences
from ._rhythm import _spectrum_distance, _spectrum_sums
from ._timing import (
    CHANCE_CONSTRAINTS,
    MAX_PARTNERS,
    SPEED_CONSTRAINTS,
    SPEED_SMOOTHING,
    _partners,
    _pearson,
    _speed,
    _stretched,
)

__all__ = [
    "motion_amplitude",
    "range_verdict",
    "real_range",
    "reference_population",
    "speech_coupling",
    "stillness",
    "truth_free_figures",
    "velocity_mean_frequency",
]

#: Largest lag (s) of the head before the voice that speech coupling looks at.
MAX_COUPLING_LAG = 0.5
#: Smoothed head speed (degrees/s) below which a frame counts as still: above a video
#: tracker's jitter (real people tracked from video move slower in about 2% of frames).
STILL_SPEED = 5.0
#: Highest frequency (Hz) of the velocity spectrum.
MAX_FREQUENCY = 10.0
#: Equal bins of the speed histogram below the reference's 99th percentile (+1 above).
SPEED_BINS = 30


def _checked_energy(y, energy):
    energy = [np.asarray(e, dtype=np.float64).ravel() for e in energy]
    if len(energy) != len(y):
        raise ValueError(f"energy has {len(energy)} clips but y has {len(y)}.")
    for i, (motion, e) in enumerate(zip(y, energy)):
        if abs(len(motion) - len(e)) > 2:
            raise ValueError(
                f"y[{i}] has {len(motion)} frames but energy[{i}] has {len(e)}; give both "
                "at the same frame rate."
            )
        if not np.all(np.isfinite(e)):
            raise ValueError(f"energy[{i}] contains NaN or infinite values.")
    return energy


def _peak(speed, energy, shifts):
    """The largest correlation of ``speed[t]`` with ``energy[t + k]`` over ``shifts``."""
    n = min(len(speed), len(energy))
    best, best_shift = None, 0
    for k in shifts:
        if n - k < 3:
            break
        r = _pearson(speed[: n - k], energy[k:n])
        if r is not None and (best is None or r > best):
            best, best_shift = r, k
    return best, best_shift


@validate_params(
    {
        "y": ["array-like"],
        "energy": ["array-like"],
        **SPEED_CONSTRAINTS,
        **CHANCE_CONSTRAINTS,
        "max_lag": [Interval(Real, 0, None, closed="left")],
    },
    prefer_skip_nested_validation=True,
)
def speech_coupling(
    y,
    energy,
    *,
    frame_rate=100.0,
    max_lag=MAX_COUPLING_LAG,
    smoothing=SPEED_SMOOTHING,
    average=True,
    max_partners=MAX_PARTNERS,
    random_state=0,
):
    """How much the head's speed follows its own speech's loudness, above chance.

    For each clip, the Pearson correlation of the smoothed head speed
    (:func:`head_speed`) at ``t`` with the log energy of the speech at ``t + L``, at
    its largest over lags ``L`` from 0 to ``max_lag`` (the head moving before the
    voice, as a person's does by 150-300 ms); its chance level is the same peak with
    the speech of each other clip (stretched to the clip's length), averaged. The
    coupling is the peak minus its chance level: near zero for motion unrelated to the
    speech, as lively or smooth as it may be, and above zero for motion that moves
    with the voice. No true motion is needed.

    Parameters
    ----------
    y : list of array-like of shape (n_frames_i, n_angles)
        Head motion in degrees, one clip each; at least two clips.
    energy : list of array-like of shape (n_frames_i,)
        The log energy of each clip's speech per frame, at the same frame rate.
    frame_rate : float, default=100.0
        Frames per second of both.
    max_lag : float, default=0.5
        Largest lag (s) of the head before the voice.
    smoothing : float, default=0.1
        Standard deviation (s) of the Gaussian smoothing the speed.
    average : bool, default=True
        Return means over clips; False returns one value per clip.
    max_partners : int, default=200
        Most other clips behind one clip's chance level (a seeded draw beyond).
    random_state : int, RandomState instance or None, default=0
        Seeds that draw.

    Returns
    -------
    Bunch
        ``above_chance`` (the coupling), ``peak`` (the correlation at its best lag),
        ``chance`` (its chance level) and ``lag`` (the best lag, s): floats, or arrays
        of shape (n_clips,) with ``average=False``; NaN for a clip that does not move
        or whose speech is constant.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> loud = [np.convolve(rng.normal(size=800), np.ones(25) / 25, "same") for _ in range(6)]
    >>> head = [np.column_stack([np.cumsum(np.roll(e, -20) + 1) / 100, 0 * e, 0 * e])
    ...         for e in loud]  # speed = the loudness 200 ms later
    >>> bool(speech_coupling(head, loud, smoothing=0).above_chance > 0.5)
    True
    """
    y = check_sequences(y, input_name="y")
    energy = _checked_energy(y, energy)
    if len(y) < 2:
        raise ValueError(
            "speech_coupling needs at least two clips: the other clips' speech is the "
            "chance level of each."
        )
    shifts = range(int(round(max_lag * frame_rate)) + 1)
    speeds = [_speed(motion, frame_rate, smoothing) for motion in y]
    peak, chance, lag = (np.full(len(y), np.nan) for _ in range(3))
    for i, partners in enumerate(_partners(len(y), max_partners, random_state)):
        own, shift = _peak(speeds[i], energy[i], shifts)
        null = [
            _peak(speeds[i], _stretched(energy[j], len(speeds[i])), shifts)[0] for j in partners
        ]
        null = [r for r in null if r is not None]
        if own is None or not null:
            continue
        peak[i], chance[i], lag[i] = own, float(np.mean(null)), shift / frame_rate
    figures = Bunch(above_chance=peak - chance, peak=peak, chance=chance, lag=lag)
    if not average:
        return figures
    if np.all(np.isnan(peak)):
        raise ValueError("No clip's head moves (or no clip's speech varies): no coupling.")
    return Bunch(**{key: float(np.nanmean(value)) for key, value in figures.items()})


def _per_clip(function, y, frame_rate, average):
    values = np.array([function(np.asarray(x, dtype=np.float64)) for x in y])
    return float(values.mean()) if average else values


@validate_params({"y": ["array-like"], "average": ["boolean"]}, prefer_skip_nested_validation=True)
def motion_amplitude(y, *, average=True):
    """How far the head moves: each clip's standard deviation per angle, averaged.

    Parameters
    ----------
    y : list of array-like of shape (n_frames_i, n_angles)
        Head motion in degrees, one clip each.
    average : bool, default=True
        Return the mean over clips; False returns one value per clip.

    Returns
    -------
    float or ndarray of shape (n_clips,)
        Degrees: the within-clip standard deviation, averaged over the angles.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(500) / 100
    >>> y = [np.column_stack([2 * np.sin(2 * np.pi * t)] * 3)]
    >>> round(motion_amplitude(y), 2)
    1.41
    """
    y = check_sequences(y, input_name="y")
    return _per_clip(lambda x: float(x.std(axis=0).mean()), y, None, average)


@validate_params(
    {
        "y": ["array-like"],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "threshold": [Interval(Real, 0, None, closed="neither")],
        "smoothing": [Interval(Real, 0, None, closed="left")],
        "average": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def stillness(
    y, *, frame_rate=100.0, threshold=STILL_SPEED, smoothing=SPEED_SMOOTHING, average=True
):
    """The share of frames in which the head is still.

    A frame is still when the smoothed head speed (:func:`head_speed`) is below
    ``threshold`` degrees per second: a frozen head scores 1, one that never stops 0.

    Parameters
    ----------
    y : list of array-like of shape (n_frames_i, n_angles)
        Head motion in degrees, one clip each.
    frame_rate : float, default=100.0
        Frames per second.
    threshold : float, default=5.0
        Speed (degrees/s) below which a frame is still.
    smoothing : float, default=0.1
        Standard deviation (s) of the Gaussian smoothing the speed.
    average : bool, default=True
        Return the mean over clips; False returns one value per clip.

    Returns
    -------
    float or ndarray of shape (n_clips,)
        In ``[0, 1]``.

    Examples
    --------
    >>> import numpy as np
    >>> stillness([np.zeros((200, 3))])
    1.0
    """
    y = check_sequences(y, input_name="y")
    return _per_clip(
        lambda x: float(np.mean(_speed(x, frame_rate, smoothing) < threshold)), y, None, average
    )


def _mean_frequencies(spectra, frequencies):
    """Mean frequency (Hz) of pooled velocity spectra, shape (n_rows, n_angles, n_freq)."""
    power = spectra.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        per_angle = (spectra * frequencies).sum(axis=-1) / power
    moving = power > 0
    per_angle = np.where(moving, per_angle, 0.0)
    counts = moving.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, per_angle.sum(axis=-1) / counts, np.nan)


def _frequencies(frame_rate, max_frequency):
    n = max(int(round(2.0 * frame_rate)), 4)
    frequencies = np.fft.rfftfreq(n, 1.0 / frame_rate)
    return frequencies[frequencies <= max_frequency]


@validate_params(
    {
        "y": ["array-like"],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "max_frequency": [Interval(Real, 0, None, closed="neither")],
    },
    prefer_skip_nested_validation=True,
)
def velocity_mean_frequency(y, *, frame_rate=100.0, max_frequency=MAX_FREQUENCY):
    """The mean frequency (Hz) of the head's velocity spectrum, pooled over clips.

    Each angle's velocity has its Welch spectrum (2 s segments, up to
    ``max_frequency``) pooled over the clips as :func:`velocity_spectrum_distance`
    pools it; the mean frequency is its centroid, averaged over the angles that move.
    People's heads swing at 0.8-2.3 Hz; trembling or jittery motion has a higher one.

    Parameters
    ----------
    y : list of array-like of shape (n_frames_i, n_angles)
        Head motion in degrees, clips of at least 2 s.
    frame_rate : float, default=100.0
        Frames per second.
    max_frequency : float, default=10.0
        Highest frequency (Hz) of the spectrum.

    Returns
    -------
    float
        Hz; NaN when no clip moves or is as long as a segment.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(1000) / 100
    >>> y = [np.column_stack([np.sin(2 * np.pi * 1.5 * t)] * 3)]
    >>> 1.0 < velocity_mean_frequency(y) < 2.5
    True
    """
    y = check_sequences(y, input_name="y")
    spectra = sum(_spectrum_sums(x, frame_rate, max_frequency) for x in y)
    return float(_mean_frequencies(spectra[None], _frequencies(frame_rate, max_frequency))[0])


def clip_statistics(y, energy, *, frame_rate, speed_edges, diversity=None, random_state=0):
    """Every clip's share of the truth-free figures, to be averaged or pooled.

    Parameters
    ----------
    y : list of ndarray of shape (n_frames_i, 3)
        Head motion in degrees.
    energy : list of ndarray of shape (n_frames_i,) or None
        Log energy of each clip's speech; None leaves out the coupling.
    frame_rate : float
        Frames per second of both.
    speed_edges : ndarray
        Edges of the speed histogram (degrees/s), the reference's.
    diversity : array-like of shape (n_clips,), default=None
        How much several takes of each clip's speech differ (:func:`motion_diversity`'s
        ``spread``), NaN where there is one take; None: one take of every clip.
    random_state : int, default=0
        Seeds the draw of chance partners beyond 200 clips.

    Returns
    -------
    Bunch
        Per clip: ``coupling``, ``lag``, ``amplitude``, ``stillness``, ``diversity``
        (shape (n_clips,)), ``spectrum`` (n_clips, n_angles, n_frequencies) and
        ``speed_counts`` (n_clips, n_bins); ``frequencies`` of the spectrum.
    """
    if energy is None:
        coupling = lag = np.full(len(y), np.nan)
    else:
        figures = speech_coupling(
            y, energy, frame_rate=frame_rate, average=False, random_state=random_state
        )
        coupling, lag = figures.above_chance, figures.lag
    speeds = [_speed(x, frame_rate, SPEED_SMOOTHING) for x in y]
    return Bunch(
        coupling=coupling,
        lag=lag,
        amplitude=motion_amplitude(y, average=False),
        stillness=np.array([np.mean(s < STILL_SPEED) for s in speeds]),
        diversity=(
            np.full(len(y), np.nan)
            if diversity is None
            else np.asarray(diversity, dtype=np.float64)
        ),
        spectrum=np.stack([_spectrum_sums(x, frame_rate, MAX_FREQUENCY) for x in y]),
        speed_counts=np.stack([np.histogram(s, speed_edges)[0] for s in speeds]).astype(float),
        frequencies=_frequencies(frame_rate, MAX_FREQUENCY),
    )


def _hellinger(p, q):
    p = p / np.maximum(p.sum(axis=-1, keepdims=True), 1e-300)
    q = q / np.maximum(q.sum(axis=-1, keepdims=True), 1e-300)
    return np.sqrt(np.maximum(0.0, 1.0 - np.sum(np.sqrt(p * q), axis=-1)))


#: The truth-free figures, in the order of the reports.
FIGURES = (
    "coupling",
    "lag",
    "amplitude",
    "mean_frequency",
    "stillness",
    "diversity",
    "spectrum_distance",
    "speed_distance",
)


@validate_params(
    {"statistics": [Bunch], "weights": ["array-like"], "reference": [Bunch, None]},
    prefer_skip_nested_validation=True,
)
def truth_free_figures(statistics, weights, reference=None):
    """The truth-free figures of clips weighted by ``weights`` (one row per resample).

    Parameters
    ----------
    statistics : Bunch
        From :func:`clip_statistics`.
    weights : ndarray of shape (n_rows, n_clips)
        How often each row (the full set, a bootstrap resample) counts each clip.
    reference : Bunch, default=None
        A reference population (:func:`reference_population`); without one, the two
        distances are NaN.

    Returns
    -------
    dict of str to ndarray of shape (n_rows,)
        One array per name of :data:`FIGURES`.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import make_talking_head_corpus
    >>> from sklearn_headmotion.features import speech_energy
    >>> from sklearn_headmotion.metrics import truth_free_figures
    >>> from sklearn_headmotion.metrics._truth_free import clip_statistics
    >>> corpus = make_talking_head_corpus(n_utterances=4, duration=(2, 3), random_state=0)
    >>> energy = [
    ...     speech_energy(a, corpus.sr, corpus.frame_rate, len(h))
    ...     for a, h in zip(corpus.audio, corpus.head)
    ... ]
    >>> statistics = clip_statistics(
    ...     corpus.head, energy, frame_rate=corpus.frame_rate, speed_edges=np.linspace(0, 200, 21)
    ... )
    >>> figures = truth_free_figures(statistics, np.ones((1, 4)))  # every clip once
    >>> sorted(figures)[:4]
    ['amplitude', 'coupling', 'diversity', 'lag']
    """
    weights = np.asarray(weights, dtype=float)
    figures = {}
    for name in ("coupling", "lag", "amplitude", "stillness", "diversity"):
        values = statistics[name]
        defined = np.isfinite(values)
        w = weights * defined
        with np.errstate(invalid="ignore", divide="ignore"):
            figures[name] = (w @ np.where(defined, values, 0.0)) / w.sum(axis=1)
    spectra = np.einsum("rc,caf->raf", weights, statistics.spectrum)
    figures["mean_frequency"] = _mean_frequencies(spectra, statistics.frequencies)
    counts = weights @ statistics.speed_counts
    if reference is None:
        figures["spectrum_distance"] = figures["speed_distance"] = np.full(len(weights), np.nan)
    else:
        target = np.broadcast_to(np.asarray(reference.spectrum), spectra.shape)
        figures["spectrum_distance"] = _spectrum_distance(target, spectra)
        figures["speed_distance"] = _hellinger(counts, np.asarray(reference.speed_histogram))
    return {name: figures[name] for name in FIGURES}


def _speed_edges(speeds):
    top = float(np.percentile(np.concatenate(speeds), 99)) if len(speeds) else 0.0
    top = top if top > 0 else 1.0
    return np.append(np.linspace(0.0, top, SPEED_BINS + 1), np.inf)


#: The figures real people have a range of (take diversity needs several takes of one
#: speech, which a recording of a person has not).
RANGED_FIGURES = tuple(name for name in FIGURES if name != "diversity")
#: Fewest speakers for the range to be their 5th-95th percentiles; with fewer, it is
#: their smallest and largest values.
MIN_SPEAKERS_FOR_PERCENTILES = 20


@validate_params({"values": ["array-like"]}, prefer_skip_nested_validation=True)
def real_range(values):
    """The median and range of real speakers' values of one figure.

    Parameters
    ----------
    values : array-like of shape (n_speakers,)
        One value per speaker; NaN where a speaker has none.

    Returns
    -------
    dict
        ``median``, ``low``, ``high`` and ``kind``: ``"5th-95th percentile of N
        speakers"`` with at least :data:`MIN_SPEAKERS_FOR_PERCENTILES` speakers,
        ``"min-max of N speakers"`` below; NaN bounds when no speaker has a value.

    Examples
    --------
    >>> real_range([1.0, 2.0, 4.0])["kind"]
    'min-max of 3 speakers'
    """
    values = np.asarray(values, dtype=np.float64)
    values = values[np.isfinite(values)]
    n = len(values)
    if n == 0:
        return {"median": np.nan, "low": np.nan, "high": np.nan, "kind": "no speakers"}
    if n >= MIN_SPEAKERS_FOR_PERCENTILES:
        low, high = np.percentile(values, [5, 95])
        kind = f"5th-95th percentile of {n} speakers"
    else:
        low, high = values.min(), values.max()
        kind = f"min-max of {n} speakers"
    return {"median": float(np.median(values)), "low": float(low), "high": float(high),
            "kind": kind}  # fmt: skip


@validate_params(
    {"value": [Real], "interval": ["array-like"], "real": [dict]},
    prefer_skip_nested_validation=True,
)
def range_verdict(value, interval, real):
    """Where a system's figure lies against real people's range, and how surely.

    Parameters
    ----------
    value : float
        The system's figure.
    interval : sequence of two floats
        Its 95% interval (NaN bounds where it has none).
    real : dict
        The real range (:func:`real_range`): ``low`` and ``high``.

    Returns
    -------
    dict
        ``position``: ``"inside"``, ``"below"`` or ``"above"`` the range (None when the
        figure or the range is undefined); ``whole_interval``: True when the system's
        whole interval lies there too, so that the verdict holds beyond its own
        uncertainty (None without an interval).

    Examples
    --------
    >>> range_verdict(1.9, [1.7, 2.1], {"low": 2.8, "high": 4.2})
    {'position': 'below', 'whole_interval': True}
    """
    # A range stored as JSON has null where it is undefined.
    low, high = (np.nan if real[k] is None else float(real[k]) for k in ("low", "high"))
    if not np.isfinite([value, low, high]).all():
        return {"position": None, "whole_interval": None}
    position = "below" if value < low else "above" if value > high else "inside"
    start, end = (float(v) for v in interval)
    if not np.isfinite([start, end]).all():
        return {"position": position, "whole_interval": None}
    whole = {
        "below": end < low,
        "above": start > high,
        "inside": low <= start and end <= high,
    }[position]
    return {"position": position, "whole_interval": bool(whole)}


def _speaker_figures(statistics, speakers):
    """Each speaker's figures, their clips pooled; the distances to the other speakers."""
    names = list(dict.fromkeys(speakers))
    members = np.array([[s == name for s in speakers] for name in names], dtype=float)
    figures = truth_free_figures(statistics, members)
    figures["spectrum_distance"] = np.full(len(names), np.nan)
    figures["speed_distance"] = np.full(len(names), np.nan)
    if len(names) > 1:
        for i in range(len(names)):
            others = 1.0 - members[i]
            # A speaker's distance to the pooled rest: how far a real person is from people.
            rest = Bunch(
                spectrum=np.einsum("c,caf->af", others, statistics.spectrum),
                speed_histogram=others @ statistics.speed_counts,
            )
            own = truth_free_figures(statistics, members[i : i + 1], rest)
            figures["spectrum_distance"][i] = own["spectrum_distance"][0]
            figures["speed_distance"][i] = own["speed_distance"][0]
    return names, members.sum(axis=1).astype(int), figures


@validate_params(
    {
        "y": ["array-like", None],
        "energy": ["array-like", None],
        "frame_rate": [Interval(Real, 0, None, closed="neither"), None],
        "speakers": ["array-like", None],
        "source": [str, None],
    },
    prefer_skip_nested_validation=True,
)
def reference_population(y=None, energy=None, *, frame_rate=None, speakers=None, source=None):
    """Real people's truth-free figures, the yardstick of a system's, with their range.

    Without arguments, the population shipped with the package: the real development
    recordings' statistics (see the model card, "Reference population"), fitted by
    ``scripts/build_reference_population.py``; nothing per frame is shipped. With a
    corpus's motion and its speech's log energy, that corpus's.

    Every figure is given for the whole population (its clips pooled) and for each
    speaker (their clips pooled, so that a speaker with many clips counts once), with
    the speakers' median and range (:func:`real_range`): the real range that a
    system's figure is inside, below or above. A speaker's spectrum and speed
    distances are to the other speakers pooled.

    Parameters
    ----------
    y : list of array-like of shape (n_frames_i, 3), default=None
        Real head motion in degrees, one clip each.
    energy : list of array-like of shape (n_frames_i,), default=None
        The log energy of each clip's speech, at ``frame_rate``.
    frame_rate : float, default=None
        Frames per second of both; required with ``y``.
    speakers : array-like of shape (n_clips,), default=None
        The speaker of each clip; None: every clip a speaker of its own.
    source : str, default=None
        What the clips are, for reports.

    Returns
    -------
    Bunch
        ``source``, ``n_clips``, ``frame_rate``, ``spectrum`` (pooled velocity power,
        per angle and frequency), ``frequencies``, ``speed_edges`` and
        ``speed_histogram`` (the pooled speed histogram); ``figures``: the
        population's own :data:`FIGURES` (the distances and the take diversity left
        out); ``speakers``: one dict per speaker (``speaker``, ``n_clips`` and each of
        :data:`RANGED_FIGURES`); ``range``: figure -> :func:`real_range` of the
        speakers' values.

    Examples
    --------
    >>> population = reference_population()
    >>> population.n_clips > 10, len(population.speakers) > 10
    (True, True)
    >>> sorted(population.range["amplitude"])
    ['high', 'kind', 'low', 'median']
    """
    if y is None:
        text = resources.files("sklearn_headmotion.metrics").joinpath(
            "data/reference_population.json"
        )
        stored = json.loads(text.read_text())
        population = Bunch(**{k: np.asarray(v) if _is_array(k) else v for k, v in stored.items()})
        population.speed_edges = np.append(population.speed_edges, np.inf)  # JSON has no inf
        return population
    if frame_rate is None:
        raise ValueError("reference_population needs the frame_rate of y.")
    y = [np.asarray(x, dtype=np.float64) for x in check_sequences(y, input_name="y")]
    speakers = [str(i) for i in range(len(y))] if speakers is None else [str(s) for s in speakers]
    if len(speakers) != len(y):
        raise ValueError(f"speakers has {len(speakers)} entries but y has {len(y)} clips.")
    speeds = [_speed(x, frame_rate, SPEED_SMOOTHING) for x in y]
    edges = _speed_edges(speeds)
    energy = None if energy is None else _checked_energy(y, energy)
    statistics = clip_statistics(y, energy, frame_rate=frame_rate, speed_edges=edges)
    totals = truth_free_figures(statistics, np.ones((1, len(y))))
    names, counts, per_speaker = _speaker_figures(statistics, speakers)
    return Bunch(
        source=source or f"{len(y)} clips of {len(names)} speakers",
        n_clips=len(y),
        frame_rate=float(frame_rate),
        spectrum=statistics.spectrum.sum(axis=0),
        frequencies=statistics.frequencies,
        speed_edges=edges,
        speed_histogram=statistics.speed_counts.sum(axis=0),
        # Its distances to itself are 0, and a corpus has one take of each clip.
        figures={
            k: float(v[0])
            for k, v in totals.items()
            if not k.endswith("distance") and k != "diversity"
        },
        speakers=[
            {
                "speaker": name,
                "n_clips": int(count),
                **{f: float(per_speaker[f][i]) for f in RANGED_FIGURES},
            }
            for i, (name, count) in enumerate(zip(names, counts))
        ],
        range={f: real_range(per_speaker[f]) for f in RANGED_FIGURES},
    )


def _is_array(key):
    return key in ("spectrum", "frequencies", "speed_edges", "speed_histogram")
