"""Systems scored on their own speech, with no true motion: the truth-free table.

:func:`truth_free_scores` takes each system's motion and the speech it was made for,
brings the motion to the reference population's frame rate, and reports the
truth-free figures of :mod:`sklearn_headmotion.metrics` with bootstrap intervals over
clips and a verdict against real people's range, the reference population's own figures
and range beside them, and paired differences between every two systems on the clips of
the same speech (matched by id).
"""

import warnings
from numbers import Integral, Real

import numpy as np
from sklearn.utils import Bunch, check_random_state

from .._compat import Interval, validate_params
from ..features import Resampler
from ..features._energy import ENERGY_RANGE_DB, speech_energy  # noqa: F401 (re-exported)
from ..metrics._truth_free import (
    FIGURES,
    RANGED_FIGURES,
    clip_statistics,
    range_verdict,
    reference_population,
    truth_free_figures,
)

__all__ = ["speech_energy", "truth_free_scores"]


def _at_rate(motion, source_rate, target_rate):
    motion = [np.asarray(m, dtype=np.float64) for m in motion]
    if abs(source_rate - target_rate) <= 1e-6 * target_rate:
        return motion
    return Resampler(source_rate=source_rate, target_rate=target_rate).fit_transform(motion)


def _interval(rows):
    finite = rows[np.isfinite(rows)]
    if len(finite) < 2:
        return [float("nan"), float("nan")]
    return [float(v) for v in np.percentile(finite, [2.5, 97.5])]


def _resample_weights(n, n_resamples, rng):
    draws = rng.randint(0, n, size=(n_resamples, n))
    return np.stack([np.bincount(d, minlength=n) for d in draws]).astype(float)


def _subset(statistics, rows):
    return Bunch(**{k: (v if k == "frequencies" else v[rows]) for k, v in statistics.items()})


def _row(name, statistics, reference, n_resamples, rng):
    n = len(statistics.amplitude)
    full = truth_free_figures(statistics, np.ones((1, n)), reference)
    rows = truth_free_figures(statistics, _resample_weights(n, n_resamples, rng), reference)
    row = {
        "system": name,
        "n_clips": n,
        **{f: float(full[f][0]) for f in FIGURES},
        **{f"{f}_ci": _interval(rows[f]) for f in FIGURES},
    }
    row["verdicts"] = {
        f: range_verdict(row[f], row[f"{f}_ci"], reference.range[f]) for f in RANGED_FIGURES
    }
    return row


def _reference_summary(reference):
    """The population as reports give it: its figures, range and speakers."""
    return {
        "source": str(reference.source),
        "n_clips": int(reference.n_clips),
        "n_speakers": len(reference.speakers),
        **{k: float(v) for k, v in dict(reference.figures).items()},
        "range": {f: dict(reference.range[f]) for f in RANGED_FIGURES},
        "speakers": [dict(s) for s in reference.speakers],
    }


def _difference(a, b, common, reference, n_resamples, rng):
    """Paired differences ``a - b`` of every figure on the clips ``common`` share."""
    first = _subset(a.statistics, [a.position[uid] for uid in common])
    second = _subset(b.statistics, [b.position[uid] for uid in common])
    ones = np.ones((1, len(common)))
    weights = _resample_weights(len(common), n_resamples, rng)
    full_a, full_b = (
        truth_free_figures(first, ones, reference),
        truth_free_figures(second, ones, reference),
    )
    rows_a = truth_free_figures(first, weights, reference)
    rows_b = truth_free_figures(second, weights, reference)
    return {
        "n_clips": len(common),
        **{
            f: [float(full_a[f][0] - full_b[f][0]), *_interval(rows_a[f] - rows_b[f])]
            for f in FIGURES
        },
    }


@validate_params(
    {
        "motion": [dict],
        "speech": [dict, None],
        "energy": [dict, None],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "sr": [Interval(Integral, 1, None, closed="left")],
        "ids": [dict, None],
        "diversity": [dict, None],
        "reference": [Bunch, None],
        "pairs": [list, None],
        "n_resamples": [Interval(Integral, 10, None, closed="left")],
        "random_state": ["random_state"],
    },
    prefer_skip_nested_validation=True,
)
def truth_free_scores(
    motion,
    speech=None,
    *,
    energy=None,
    frame_rate,
    sr=16000,
    ids=None,
    diversity=None,
    reference=None,
    pairs=None,
    n_resamples=1000,
    random_state=0,
):
    """Score systems' head motion on their own speech, without a true motion.

    Every system is scored on its clips with the truth-free figures (speech coupling
    above chance and its lag, amplitude, velocity mean frequency, stillness, and the
    distances of its velocity spectrum and speed histogram to a reference population
    of real people), each with a 95% bootstrap interval over the system's clips and a
    verdict: inside, below or above the real people's range (per speaker, see
    :func:`~sklearn_headmotion.metrics.reference_population`), and whether the
    system's whole interval is there too; the reference population's own figures and
    range sit beside them; and every two systems that
    share clips of the same speech (the same id) get paired differences of every
    figure on those clips, with intervals from resampling them together.

    Parameters
    ----------
    motion : dict of str to list of array-like of shape (n_frames_i, 3)
        System name -> its head motion (degrees) at ``frame_rate``, one per clip.
    speech : dict of str to list of array-like of shape (n_samples_i,), default=None
        System name -> the speech of each of its clips (at ``sr``), sample 0 at the
        motion's first frame.
    energy : dict of str to list of array-like of shape (n_frames_i,), default=None
        Instead of ``speech``: the log energy of each clip's speech per motion frame
        (:func:`speech_energy`), at ``frame_rate``; what a corpus too long to hold in
        memory gives.
    frame_rate : float
        Frames per second of the motion.
    sr : int, default=16000
        Sample rate of the speech.
    ids : dict of str to list of str, default=None
        System name -> the id of each clip (which speech it is), to pair systems;
        None: clip ``i`` of every system is the same speech.
    diversity : dict of str to list of float, default=None
        System name -> for each clip, how much the system's several takes of its speech
        differ (:func:`~sklearn_headmotion.motion_diversity`'s ``spread``, NaN for a
        clip with one take); None: one take of everything.
    reference : Bunch, default=None
        The population to compare with (:func:`~sklearn_headmotion.metrics.
        reference_population`); None: the one shipped with the package.
    pairs : list of (str, str), default=None
        The systems to take paired differences of, ``(a, b)`` for ``a - b``; None:
        every two systems, in the order given.
    n_resamples : int, default=1000
        Bootstrap resamples behind every interval.
    random_state : int, RandomState instance or None, default=0
        Seed of the resamples.

    Returns
    -------
    Bunch
        ``rows``: one dict per system (``system``, ``n_clips``, each figure of
        :data:`~sklearn_headmotion.metrics._truth_free.FIGURES` and its ``_ci``, and
        ``verdicts``: figure -> :func:`~sklearn_headmotion.metrics.range_verdict`
        against the real range, for every figure but the take diversity);
        ``reference``: the population's ``source``, ``n_clips``, ``n_speakers``,
        figures, ``range`` (figure -> :func:`~sklearn_headmotion.metrics.real_range`)
        and ``speakers`` (each speaker's figures);
        ``differences``: ``"A - B"`` -> ``n_clips`` and each figure's ``[difference,
        low, high]``; ``frame_rate``: the rate the figures were computed at.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> speech = [rng.normal(size=16000 * 4) * np.repeat(rng.random(40), 1600) for _ in range(4)]
    >>> still = [np.zeros((100, 3)) + rng.normal(scale=1e-3, size=(100, 3)) for _ in speech]
    >>> result = truth_free_scores({"still": still}, {"still": speech}, frame_rate=25,
    ...                            n_resamples=50)
    >>> result.rows[0]["stillness"]
    1.0
    """
    if not motion:
        raise ValueError("No system to score: give at least one name -> motion.")
    if (speech is None) == (energy is None):
        raise ValueError("Give the systems' speech, or the energy of their speech: one of them.")
    given = speech if energy is None else energy
    if set(given) != set(motion):
        raise ValueError(
            f"speech is given for {sorted(given)} but motion for {sorted(motion)}: give "
            "each system's speech."
        )
    reference = reference_population() if reference is None else reference
    rate = float(reference.frame_rate)
    rng = check_random_state(random_state)
    scored = {}
    for name, clips in motion.items():
        if len(given[name]) != len(clips):
            raise ValueError(
                f"{name!r}: {len(clips)} clips of motion but {len(given[name])} of speech."
            )
        clip_ids = [str(i) for i in (ids or {}).get(name, range(len(clips)))]
        if len(clip_ids) != len(clips) or len(set(clip_ids)) != len(clip_ids):
            raise ValueError(f"{name!r}: give one distinct id per clip.")
        at_rate = _at_rate(clips, frame_rate, rate)
        if energy is None:
            loudness = [speech_energy(a, sr, rate, len(m)) for a, m in zip(speech[name], at_rate)]
        else:
            columns = [np.asarray(e, dtype=np.float64)[:, None] for e in given[name]]
            loudness = [e.ravel() for e in _at_rate(columns, frame_rate, rate)]
        statistics = clip_statistics(
            at_rate,
            loudness,
            frame_rate=rate,
            speed_edges=reference.speed_edges,
            diversity=(diversity or {}).get(name),
        )
        scored[name] = Bunch(
            statistics=statistics, position={uid: i for i, uid in enumerate(clip_ids)}
        )
    rows = [_row(name, s.statistics, reference, n_resamples, rng) for name, s in scored.items()]
    differences, unpaired = {}, []
    names = list(scored)
    if pairs is None:
        pairs = [(a, b) for i, a in enumerate(names) for b in names[i + 1 :]]
    for a, b in pairs:
        if a not in scored or b not in scored:
            raise ValueError(f"pairs names {a!r} and {b!r}; the systems are {names}.")
        common = [uid for uid in scored[a].position if uid in scored[b].position]
        if len(common) >= 2:
            differences[f"{a} - {b}"] = _difference(
                scored[a], scored[b], common, reference, n_resamples, rng
            )
        else:
            unpaired.append(f"{a} and {b} ({len(common)} shared)")
    if unpaired:
        warnings.warn(
            f"No paired differences for {', '.join(unpaired)}: two systems are paired on "
            "the clips of the same speech (the same id), at least two of them.",
            UserWarning,
            stacklevel=2,
        )
    return Bunch(
        rows=rows,
        reference=_reference_summary(reference),
        differences=differences,
        frame_rate=rate,
    )
