"""Does the head move when the speech says so? Timing, apart from direction.

Speech tells when a head moves (its speed follows the voice's loudness, leading it by
150-300 ms in real recordings), not which way it turns. These metrics look at the
speed of the motion only:

- :func:`speed_synchrony`: the correlation of the predicted and the true head speed,
  minus its chance level;
- :func:`beat_alignment`: how close motion beats (pauses of the head) come to the
  speech's onsets, as in AIST++, EMAGE and KDTalker;
- :func:`speech_motion_lag`: the cross-correlation of head speed with the speech's log
  energy over lags, and the lag of its peak;
- :func:`motion_diversity`: how much several sampled takes for one speech differ.
"""

import warnings
from numbers import Integral, Real

import numpy as np
from scipy.ndimage import gaussian_filter1d
from sklearn.utils import Bunch, check_random_state

from .._compat import Interval, validate_params
from .._sequences import check_sequences
from ._sequence_metrics import _paired_sequences
from ._synchrony import _warn_undefined

__all__ = [
    "beat_alignment",
    "head_speed",
    "motion_diversity",
    "speech_motion_lag",
    "speech_onsets",
    "speed_synchrony",
]

#: Standard deviation (s) of the Gaussian that smooths the head speed: tracker jitter
#: (frame to frame) goes, a nod (a few hundred ms) stays.
SPEED_SMOOTHING = 0.1
#: Most other utterances whose true speeds make one utterance's chance level of speed
#: synchrony: beyond that many, a fixed seeded sample of them (the cost stays linear in
#: the corpus; corpora of up to MAX_PARTNERS + 1 utterances use every other one).
MAX_PARTNERS = 200


def _speed(y, frame_rate, smoothing):
    """Gaussian-smoothed angular speed (degrees/s) of one trajectory, one per frame."""
    if len(y) < 2:
        return np.zeros(len(y))
    step = np.linalg.norm(np.diff(y, axis=0), axis=1) * frame_rate
    speed = np.concatenate([step[:1], step])
    sigma = smoothing * frame_rate
    return gaussian_filter1d(speed, sigma, mode="nearest") if sigma > 0 else speed


#: The frame rate and the speed's smoothing of every figure of head speed, checked.
SPEED_CONSTRAINTS = {
    "frame_rate": [Interval(Real, 0, None, closed="neither")],
    "smoothing": [Interval(Real, 0, None, closed="left")],
}
#: The options of every figure whose chance level comes from the other clips, checked.
CHANCE_CONSTRAINTS = {
    "average": ["boolean"],
    "max_partners": [Interval(Integral, 1, None, closed="left")],
    "random_state": ["random_state"],
}


@validate_params(
    {
        "y": ["array-like"],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "smoothing": [Interval(Real, 0, None, closed="left")],
    },
    prefer_skip_nested_validation=True,
)
def head_speed(y, *, frame_rate=100.0, smoothing=SPEED_SMOOTHING):
    """Smoothed angular speed of every utterance's head motion.

    The speed of frame ``t`` is ``|y[t] - y[t - 1]| * frame_rate`` (the Euclidean norm
    over the three angles, degrees per second; the first frame repeats the second's),
    smoothed by a Gaussian of standard deviation ``smoothing`` seconds.

    Parameters
    ----------
    y : list of array-like of shape (n_frames_i, n_angles)
        Head motion in degrees.
    frame_rate : float, default=100.0
        Frames per second of ``y``.
    smoothing : float, default=0.1
        Standard deviation of the smoothing Gaussian in seconds (0: none).

    Returns
    -------
    list of ndarray of shape (n_frames_i,)
        Speed in degrees per second.

    Examples
    --------
    >>> import numpy as np
    >>> y = [np.outer(np.arange(200), [0.1, 0.0, 0.0])]  # 0.1 degree per frame
    >>> round(float(head_speed(y, frame_rate=100)[0].mean()), 6)
    10.0
    """
    return [_speed(x, frame_rate, smoothing) for x in check_sequences(y, input_name="y")]


def _pearson(a, b):
    a, b = a - a.mean(), b - b.mean()
    denominator = np.sqrt(np.sum(a * a) * np.sum(b * b))
    return None if denominator <= 1e-12 * max(len(a), 1) else float(np.sum(a * b) / denominator)


def _lagged_correlations(speed, energy, shifts):
    """Pearson's r of ``speed[t]`` with ``energy[t + k]`` over the frames both cover, for
    every shift ``k`` (NaN where fewer than 3 frames overlap or either part is constant).

    From running sums, each shift's overlap in O(1) after one cross-correlation: the same
    values as a Pearson correlation per shift to rounding (both series centred first, so
    that the sums of squares lose no digits to their means).
    """
    n = len(speed)
    if n < 3:
        return np.full(len(shifts), np.nan)
    a, b = speed - speed.mean(), energy - energy.mean()
    # k >= 0 pairs a[:n-k] with b[k:]; k < 0 pairs a[-k:] with b[:n+k].
    cross = np.correlate(b, a, mode="full")  # cross[n - 1 + k] = sum_t a[t] b[t + k]
    zero = np.zeros(1)
    a_prefix, a2_prefix = (np.concatenate([zero, np.cumsum(v)]) for v in (a, a * a))
    b_prefix, b2_prefix = (np.concatenate([zero, np.cumsum(v)]) for v in (b, b * b))
    shifts = np.asarray(shifts)
    m = np.maximum(n - np.abs(shifts), 0)
    a_lo, b_lo = np.maximum(-shifts, 0), np.maximum(shifts, 0)
    a_hi, b_hi = np.minimum(a_lo + m, n), np.minimum(b_lo + m, n)
    a_lo, b_lo = np.minimum(a_lo, n), np.minimum(b_lo, n)
    count = np.maximum(m, 1)
    sa, sb = a_prefix[a_hi] - a_prefix[a_lo], b_prefix[b_hi] - b_prefix[b_lo]
    saa = np.maximum(a2_prefix[a_hi] - a2_prefix[a_lo] - sa * sa / count, 0.0)
    sbb = np.maximum(b2_prefix[b_hi] - b2_prefix[b_lo] - sb * sb / count, 0.0)
    denominator = np.sqrt(saa * sbb)
    defined = (m >= 3) & (denominator > 1e-12 * m)
    lag_index = np.clip(n - 1 + shifts, 0, len(cross) - 1)
    out = np.full(len(shifts), np.nan)
    out[defined] = (cross[lag_index] - sa * sb / count)[defined] / denominator[defined]
    return out


def _stretched(x, n):
    """``x`` resampled linearly to ``n`` points (its start and end kept in place)."""
    if len(x) == n:
        return x
    return np.interp(np.linspace(0, len(x) - 1, n), np.arange(len(x)), x)


@validate_params(
    {
        "y_true": ["array-like"],
        "y_pred": ["array-like"],
        **SPEED_CONSTRAINTS,
        **CHANCE_CONSTRAINTS,
    },
    prefer_skip_nested_validation=True,
)
def speed_synchrony(
    y_true,
    y_pred,
    *,
    frame_rate=100.0,
    smoothing=SPEED_SMOOTHING,
    average=True,
    max_partners=MAX_PARTNERS,
    random_state=0,
):
    """Correlation of predicted and true head speed, minus its chance level.

    Speech predicts when the head moves, not which way: this score ignores direction.
    Both trajectories become smoothed angular speeds (:func:`head_speed`). For each
    utterance, the Pearson correlation of the predicted speed with its own true speed
    is compared with its mean correlation with the true speeds of the other utterances,
    each stretched in time to the utterance's length: a null of real head speeds of the
    same recordings and the same length, whose start and end line up with the
    utterance's. The score is the correlation minus that chance level.

    Why other utterances and not lagged windows of the same one (as
    :func:`~sklearn_headmotion.synchrony_above_chance` does for angles): the speed of a
    head is low in the silences at both ends of every utterance and high in between.
    Any motion with that envelope, the time-reversed truth for one, correlates with a
    lagged window less than with the aligned one, and would score above zero; the
    other utterances share the envelope, so it cancels. What remains is the timing
    within the utterance: for motion unrelated to the speech (smooth random motion)
    the score is zero in expectation, and the truth with noise added scores clearly
    above zero. The time-reversed truth scores a little below zero (-0.05 [-0.15,
    +0.06] on the real development clips): reversed, the head moves after the voice at
    the ends of each utterance instead of before it.

    With more than ``max_partners + 1`` utterances, each utterance's chance level comes
    from ``max_partners`` of the others drawn without replacement (seeded by
    ``random_state``, the same draw for every prediction of the same truth), so that
    scoring a corpus of hours costs time linear in its length.

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, n_angles)
        True and predicted head motion in degrees, one per utterance; at least two
        utterances.
    frame_rate : float, default=100.0
        Frames per second of both.
    smoothing : float, default=0.1
        Standard deviation (s) of the Gaussian smoothing the speeds.
    average : bool, default=True
        Return the mean over utterances; False returns one value per utterance.
    max_partners : int, default=200
        Most other utterances behind one utterance's chance level.
    random_state : int, RandomState instance or None, default=0
        Seeds the draw of partners (used only beyond ``max_partners + 1`` utterances).

    Returns
    -------
    float or ndarray of shape (n_utterances,)
        In ``[-2, 2]``, 0 for motion unrelated to the speech; 0 for an utterance whose
        truth or prediction does not move (with an
        :class:`~sklearn.exceptions.UndefinedMetricWarning`).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> y = [np.cumsum(rng.normal(size=(600, 3)), axis=0) for _ in range(4)]
    >>> speed_synchrony(y, [t + rng.normal(scale=0.3, size=t.shape) for t in y]) > 0.3
    True
    """
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    if len(y_true) < 2:
        raise ValueError(
            "speed_synchrony needs at least two utterances: the others' true speeds are "
            "the chance level of each."
        )
    true = [_speed(a, frame_rate, smoothing) for a in y_true]
    pred = [_speed(b, frame_rate, smoothing) for b in y_pred]
    scores = np.zeros(len(true))
    undefined = []
    for i, (p, partners) in enumerate(zip(pred, _partners(len(true), max_partners, random_state))):
        own = _pearson(true[i], p)
        null = [_pearson(_stretched(true[j], len(p)), p) for j in partners]
        null = [r for r in null if r is not None]
        if own is None or not null:
            undefined.append(i)
            continue
        scores[i] = own - float(np.mean(null))
    _warn_undefined(undefined, "Speed synchrony")
    return float(scores.mean()) if average else scores


def _partners(n, max_partners, random_state):
    """For each of ``n`` utterances, the others behind its chance level, in order."""
    if n - 1 <= max_partners:
        for i in range(n):
            yield [j for j in range(n) if j != i]
        return
    rng = check_random_state(random_state)
    for i in range(n):
        draw = rng.choice(n - 1, size=max_partners, replace=False)
        yield sorted(int(j) + (j >= i) for j in draw)


def _local_minima(x):
    """Frames where ``x`` has a strict local minimum (plateaus count once)."""
    if len(x) < 3:
        return np.array([], dtype=np.int64)
    keep = np.concatenate([[True], np.diff(x) != 0])
    index = np.flatnonzero(keep)
    v = x[index]
    minima = (v[1:-1] < v[:-2]) & (v[1:-1] < v[2:])
    return index[1:-1][minima]


@validate_params(
    {
        "onsets": ["array-like"],
        "y": ["array-like"],
        **SPEED_CONSTRAINTS,
        "sigma": [Interval(Real, 0, None, closed="neither")],
        "average": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def beat_alignment(onsets, y, *, frame_rate=100.0, sigma=0.1, smoothing=0.05, average=True):
    """How close the head's beats come to the speech's onsets.

    As used for speech- and music-driven motion (AIST++, EMAGE, KDTalker): motion beats
    are the local minima of the head's speed (Gaussian-smoothed, ``smoothing`` seconds:
    the moments the head stops or turns back), speech beats are onsets (e.g.
    :func:`speech_onsets`, as ``librosa.onset``), and the score of an utterance is the mean
    over its speech beats of ``exp(-d**2 / (2 sigma**2))``, ``d`` the time to the
    nearest motion beat. Compute it for the true motion too: its own score is the
    reference, not 1.

    Parameters
    ----------
    onsets : list of array-like of shape (n_onsets_i,)
        Speech onset times in seconds, one array per utterance.
    y : list of array-like of shape (n_frames_i, n_angles)
        Head motion in degrees.
    frame_rate : float, default=100.0
        Frames per second of ``y``.
    sigma : float, default=0.1
        Tolerance (s) of the Gaussian kernel.
    smoothing : float, default=0.05
        Standard deviation (s) of the Gaussian smoothing the speed before its minima
        are found.
    average : bool, default=True
        The mean over utterances (those without any onset or motion beat are left
        out); False returns one value per utterance (NaN for those).

    Returns
    -------
    float or ndarray of shape (n_utterances,)
        In ``[0, 1]``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(500) / 100
    >>> nods = [np.column_stack([np.sin(np.pi * t), 0 * t, 0 * t])]  # still at 0.5, 1.5 s
    >>> round(beat_alignment([[0.5, 1.5, 2.5]], nods), 2)
    1.0
    """
    y = check_sequences(y, input_name="y")
    onsets = [np.asarray(o, dtype=np.float64).ravel() for o in onsets]
    if len(onsets) != len(y):
        raise ValueError(f"onsets has {len(onsets)} utterances but y has {len(y)}.")
    scores = np.full(len(y), np.nan)
    for i, (times, motion) in enumerate(zip(onsets, y)):
        beats = _local_minima(_speed(motion, frame_rate, smoothing)) / frame_rate
        if len(times) and len(beats):
            distance = np.min(np.abs(times[:, None] - beats[None, :]), axis=1)
            scores[i] = float(np.mean(np.exp(-(distance**2) / (2 * sigma**2))))
    if not average:
        return scores
    defined = scores[np.isfinite(scores)]
    if not len(defined):
        raise ValueError("No utterance has both a speech onset and a motion beat.")
    return float(defined.mean())


@validate_params(
    {
        "audio": ["array-like"],
        "sr": [Interval(Integral, 1, None, closed="left")],
    },
    prefer_skip_nested_validation=True,
)
def speech_onsets(audio, *, sr=16000):
    """Onset times (s) of every utterance's speech, as ``librosa.onset.onset_detect``.

    librosa's defaults (spectral flux of a 128-band mel spectrogram in dB, 2048-sample
    FFT, 512-sample hop, its peak picking, no backtracking), computed with NumPy and
    SciPy so that no numba-compiled code runs (equal to librosa's onsets on the real
    development clips; ``tests/features/test_spectral.py``).

    Parameters
    ----------
    audio : list of array-like of shape (n_samples_i,)
        Waveforms at ``sr``.
    sr : int, default=16000
        Sampling rate.

    Returns
    -------
    list of ndarray
        Onset times in seconds, for :func:`beat_alignment`.

    Examples
    --------
    >>> from sklearn_headmotion import make_talking_head_corpus as make_corpus
    >>> corpus = make_corpus(n_utterances=6, n_speakers=3, duration=(2, 3), random_state=0)
    >>> from sklearn_headmotion import speech_onsets
    >>> onsets = speech_onsets(corpus.audio[:2], sr=corpus.sr)
    >>> len(onsets), bool((onsets[0] >= 0).all())
    (2, True)
    """
    from ..features._spectral import onset_times

    return [onset_times(np.asarray(y, dtype=np.float32), sr) for y in audio]


@validate_params(
    {
        "y": ["array-like"],
        "energy": ["array-like"],
        **SPEED_CONSTRAINTS,
        "max_lag": [Interval(Real, 0, None, closed="neither")],
    },
    prefer_skip_nested_validation=True,
)
def speech_motion_lag(y, energy, *, frame_rate=100.0, max_lag=1.0, smoothing=SPEED_SMOOTHING):
    """Cross-correlation of head speed with the speech's log energy, over lags.

    For each lag ``L`` (seconds, from ``-max_lag`` to ``max_lag``), the Pearson
    correlation of the head speed at ``t`` (:func:`head_speed`) with the log energy at
    ``t + L``, per utterance over the frames both cover, then averaged over utterances.
    A positive lag means the head moves before the voice: a person's head leads by
    150-300 ms, and a system that follows the speech should show a similar peak.

    Parameters
    ----------
    y : list of array-like of shape (n_frames_i, n_angles)
        Head motion in degrees.
    energy : list of array-like of shape (n_frames_i,)
        Log energy per frame (e.g. column ``log_energy`` of
        :class:`~sklearn_headmotion.AudioFeatures`), at the same frame rate.
    frame_rate : float, default=100.0
        Frames per second of both.
    max_lag : float, default=1.0
        Largest lag in seconds, each way.
    smoothing : float, default=0.1
        Standard deviation (s) of the Gaussian smoothing the speed.

    Returns
    -------
    Bunch
        ``lags`` (s), ``correlation`` (mean over utterances at each lag) and
        ``peak_lag`` (the lag of the largest correlation).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> loudness = np.convolve(rng.normal(size=1200), np.ones(30) / 30, mode="same")
    >>> speed = np.roll(loudness, -20) + 1.0  # the head moves 200 ms before the voice
    >>> y = [np.column_stack([np.cumsum(speed) / 100, 0 * speed, 0 * speed])]
    >>> float(speech_motion_lag(y, [loudness], smoothing=0).peak_lag)
    0.2
    """
    y = check_sequences(y, input_name="y")
    energy = [np.asarray(e, dtype=np.float64).ravel() for e in energy]
    if len(energy) != len(y):
        raise ValueError(f"energy has {len(energy)} utterances but y has {len(y)}.")
    shifts = np.arange(-int(round(max_lag * frame_rate)), int(round(max_lag * frame_rate)) + 1)
    profiles = []
    for i, (motion, e) in enumerate(zip(y, energy)):
        n = min(len(motion), len(e))
        if abs(len(motion) - len(e)) > 2:
            raise ValueError(
                f"y[{i}] has {len(motion)} frames but energy[{i}] has {len(e)}; give both "
                "at the same frame rate."
            )
        profiles.append(
            _lagged_correlations(_speed(motion[:n], frame_rate, smoothing), e[:n], shifts)
        )
    with warnings.catch_warnings():
        # A lag where no utterance moves is NaN, said below if it is every lag.
        warnings.simplefilter("ignore", RuntimeWarning)
        correlation = np.nanmean(np.array(profiles, dtype=np.float64), axis=0)
    if not np.any(np.isfinite(correlation)):
        raise ValueError("The head does not move (or the energy is constant) in any utterance.")
    return Bunch(
        lags=shifts / frame_rate,
        correlation=correlation,
        peak_lag=float(shifts[int(np.nanargmax(correlation))] / frame_rate),
    )


@validate_params({"takes": ["array-like"]}, prefer_skip_nested_validation=True)
def motion_diversity(takes):
    """How much sampled takes of the same speech differ, and how much each one moves.

    Parameters
    ----------
    takes : list of array-like of shape (n_takes, n_frames_i, n_angles)
        For every utterance, several takes generated for its speech (e.g. from
        ``sample(X, n_samples=...)``); at least two takes.

    Returns
    -------
    Bunch
        ``spread``: the standard deviation across takes, per frame and angle, averaged
        (0 when every take is the same); ``l1``: the L1 diversity of EMAGE and
        KDTalker, the mean over takes, frames and angles of ``|x_t - mean_t x|`` (how far
        a take moves from its own mean pose).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> same = np.repeat(rng.normal(size=(1, 50, 3)), 4, axis=0)
    >>> float(motion_diversity([same]).spread)
    0.0
    """
    spreads, l1 = [], []
    for i, utterance in enumerate(takes):
        utterance = np.asarray(utterance, dtype=np.float64)
        if utterance.ndim != 3 or utterance.shape[0] < 2:
            raise ValueError(
                f"takes[{i}] must have shape (n_takes >= 2, n_frames, n_angles), got "
                f"{utterance.shape}."
            )
        if not np.all(np.isfinite(utterance)):
            raise ValueError(f"takes[{i}] contains NaN or infinite values.")
        spreads.append(utterance.std(axis=0).mean())
        l1.append(np.abs(utterance - utterance.mean(axis=1, keepdims=True)).mean())
    if not spreads:
        raise ValueError("takes is empty; give the takes of at least one utterance.")
    return Bunch(spread=float(np.mean(spreads)), l1=float(np.mean(l1)))
