"""Does the motion have a person's rhythm? The velocity spectrum and the angles' coupling.

A person's head velocity has its power at 0.8-2.3 Hz (nods and turns that swing and
return) and its three angles move together in set ways; smooth noise spreads its power
evenly up to 6-10 Hz and looks like trembling. Both metrics pool over utterances (so
their bootstrap costs one sum per resample) and have a floor: the truth's own
split-half figure (:func:`split_half_distance`), what two halves of the same recordings
differ by.
"""

from numbers import Integral, Real

import numpy as np
from scipy.signal import welch
from sklearn.utils import check_random_state

from .._compat import Interval, StrOptions, validate_params
from .._sequences import check_sequences
from ._naturalness import _Pooled
from ._sequence_metrics import _paired_sequences

__all__ = ["angle_coupling_distance", "split_half_distance", "velocity_spectrum_distance"]

#: Length (s) of the Welch segments: 0.5 Hz resolution.
SPECTRUM_SEGMENT = 2.0


def _velocity(x, frame_rate):
    return np.diff(np.asarray(x, dtype=np.float64), axis=0) * frame_rate


def _segment(frame_rate):
    return max(int(round(SPECTRUM_SEGMENT * frame_rate)), 4)


def _spectrum_sums(x, frame_rate, max_frequency):
    """One utterance's Welch power of each angle's velocity, times its segment count.

    Summed over utterances and normalised, this is the Welch spectrum of all of them
    pooled (each weighted by its length). Utterances shorter than a segment give 0.
    """
    velocity = _velocity(x, frame_rate)
    n = _segment(frame_rate)
    frequencies = np.fft.rfftfreq(n, 1.0 / frame_rate)
    keep = frequencies <= max_frequency
    if len(velocity) < n:
        return np.zeros((velocity.shape[1], int(keep.sum())))
    _, power = welch(velocity, fs=frame_rate, nperseg=n, noverlap=n // 2, axis=0)
    n_segments = 1 + (len(velocity) - n) // (n - n // 2)
    return (power[keep] * n_segments).T  # (n_angles, n_frequencies)


def _spectrum_distance(total_true, total_pred):
    """Mean over angles of the L1 distance of the normalised spectra, per row.

    ``total_true`` and ``total_pred`` are of shape (n_rows, n_angles, n_frequencies).
    """
    true_sum = total_true.sum(axis=-1, keepdims=True)
    moves = true_sum[..., 0] > 0  # an angle still in the truth has no rhythm to compare
    if not np.all(moves.any(axis=1)):
        raise ValueError(
            "The true motion has no velocity power: every utterance is still, or shorter "
            f"than {SPECTRUM_SEGMENT} s."
        )
    pred_sum = total_pred.sum(axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        q = np.where(pred_sum > 0, total_pred / pred_sum, 1.0 / total_pred.shape[-1])
        distances = np.abs(total_true / true_sum - q).sum(axis=-1)
    return np.where(moves, distances, 0.0).sum(axis=1) / moves.sum(axis=1)


def _spectrum(frame_rate, max_frequency):
    def statistics(a, b, context):
        return np.stack(
            [
                _spectrum_sums(a, frame_rate, max_frequency),
                _spectrum_sums(b, frame_rate, max_frequency),
            ]
        ).ravel()

    def combine_rows(totals, context):
        true, pred = np.split(totals, 2, axis=1)
        shape = (len(totals), context, -1)  # context: the number of angles
        return _spectrum_distance(true.reshape(shape), pred.reshape(shape))

    return _Pooled(statistics, combine_rows, prepare=lambda y_true: y_true[0].shape[1])


_PAIRS = ((0, 1), (0, 2), (1, 2))


def _moment_sums(x, frame_rate):
    """Sums of each angle's velocity, its square and the pairs' products, and the count."""
    v = _velocity(x, frame_rate)
    return np.concatenate(
        [
            v.sum(axis=0),
            (v**2).sum(axis=0),
            [(v[:, i] * v[:, j]).sum() for i, j in _PAIRS],
            [len(v)],
        ]
    )


def _pair_correlations(sums):
    """Each pair of angles' velocity correlation (0 without variance), per row of sums."""
    first, second, products, n = sums[:, :3], sums[:, 3:6], sums[:, 6:9], sums[:, 9:]
    if np.any(n < 2):
        raise ValueError("The angle coupling needs utterances of at least 3 frames.")
    mean = first / n
    variance = np.maximum(second / n - mean**2, 0.0)
    i, j = np.array(_PAIRS).T
    scale = np.sqrt(variance[:, i] * variance[:, j])
    covariance = products / n - mean[:, i] * mean[:, j]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(scale > 1e-24, covariance / scale, 0.0)


def _coupling(frame_rate):
    def statistics(a, b, context):
        return np.concatenate([_moment_sums(a, frame_rate), _moment_sums(b, frame_rate)])

    def combine_rows(totals, context):
        true, pred = np.split(totals, 2, axis=1)
        return np.mean(np.abs(_pair_correlations(true) - _pair_correlations(pred)), axis=1)

    return _Pooled(statistics, combine_rows)


def _check_three_angles(y, name):
    if y[0].shape[1] != 3:
        raise ValueError(f"{name} needs three angles (pitch, yaw, roll); got {y[0].shape[1]}.")


_CONSTRAINTS = {
    "y_true": ["array-like"],
    "y_pred": ["array-like"],
    "frame_rate": [Interval(Real, 0, None, closed="neither")],
}


@validate_params(
    {**_CONSTRAINTS, "max_frequency": [Interval(Real, 0, None, closed="neither")]},
    prefer_skip_nested_validation=True,
)
def velocity_spectrum_distance(y_true, y_pred, *, frame_rate=100.0, max_frequency=10.0):
    """L1 distance between the rhythms of true and predicted motion.

    Each angle's angular velocity (frame differences times ``frame_rate``) is analysed
    by Welch's method (2 s Hann segments, half overlapping: 0.5 Hz resolution), pooled
    over utterances weighted by their length; the spectrum up to ``max_frequency`` is
    normalised to sum 1 and the L1 distance between the true and the predicted spectra
    is averaged over angles. 0 for the same rhythm, 2 for power in disjoint bands. A
    person's head velocity peaks at 0.8-2.3 Hz; smooth noise is flat to 6-10 Hz.
    Utterances shorter than 2 s add nothing. The floor to compare with is the truth's
    own :func:`split_half_distance`.

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, n_angles)
        True and predicted trajectories (degrees).
    frame_rate : float, default=100.0
        Frames per second.
    max_frequency : float, default=10.0
        Highest frequency (Hz) compared.

    Returns
    -------
    distance : float
        In ``[0, 2]``: 0 for the same velocity spectrum, 2 for disjoint ones.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(1000) / 100
    >>> nods = [np.column_stack([np.sin(2 * np.pi * 1.5 * t)] * 3)]
    >>> velocity_spectrum_distance(nods, nods)
    0.0
    >>> trembling = [np.column_stack([np.sin(2 * np.pi * 6.0 * t)] * 3)]
    >>> round(velocity_spectrum_distance(nods, trembling), 2)
    2.0
    """
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    return _spectrum(frame_rate, max_frequency)(y_true, y_pred)


@validate_params(_CONSTRAINTS, prefer_skip_nested_validation=True)
def angle_coupling_distance(y_true, y_pred, *, frame_rate=100.0):
    """How differently the three angles move together in true and predicted motion.

    The Pearson correlations of the angular velocities of pitch with yaw, pitch with
    roll and yaw with roll, each pooled over the frames of all utterances; the mean
    absolute difference of the three between truth and prediction. 0 for the same
    coupling, at most 2. Independent angles (most smooth noise) have correlations near
    0; a person's turns tilt the head with them. The floor to compare with is the
    truth's own :func:`split_half_distance`.

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, 3)
        True and predicted trajectories (degrees), [pitch, yaw, roll].
    frame_rate : float, default=100.0
        Frames per second (scales the velocities; the correlations do not depend on it).

    Returns
    -------
    distance : float
        In ``[0, 2]``: 0 when the angles are coupled alike.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> turn = np.cumsum(rng.normal(size=500))
    >>> coupled = [np.column_stack([0 * turn, turn, 0.5 * turn + rng.normal(size=500)])]
    >>> angle_coupling_distance(coupled, coupled)
    0.0
    >>> independent = [np.cumsum(rng.normal(size=(500, 3)), axis=0)]
    >>> angle_coupling_distance(coupled, independent) > 0.1
    True
    """
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    _check_three_angles(y_true, "angle_coupling_distance")
    _check_three_angles(y_pred, "angle_coupling_distance")
    return _coupling(frame_rate)(y_true, y_pred)


velocity_spectrum_distance._pooled = lambda frame_rate=100.0, max_frequency=10.0: _spectrum(
    frame_rate, max_frequency
)
angle_coupling_distance._pooled = lambda frame_rate=100.0: _coupling(frame_rate)

#: The metrics :func:`split_half_distance` compares halves with, by name.
_SIDES = {
    "velocity_spectrum_distance": lambda seq, rate: _spectrum_sums(seq, rate, 10.0),
    "angle_coupling_distance": _moment_sums,
}


@validate_params(
    {
        "y": ["array-like"],
        "metric": [StrOptions(set(_SIDES))],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "n_splits": [Interval(Integral, 1, None, closed="left")],
        "random_state": ["random_state"],
    },
    prefer_skip_nested_validation=True,
)
def split_half_distance(
    y, *, metric="velocity_spectrum_distance", frame_rate=100.0, n_splits=20, random_state=None
):
    """The truth against itself: one half of its utterances against the other half.

    The floor of a rhythm metric, as chance is the floor of synchrony: a system whose
    distance from the truth is near this figure moves with the recordings' rhythm as
    closely as the recordings agree among themselves. The utterances are split into two
    random halves ``n_splits`` times; the mean distance is returned.

    Parameters
    ----------
    y : list of array-like of shape (n_frames_i, n_angles)
        The true motion; at least two utterances.
    metric : {"velocity_spectrum_distance", "angle_coupling_distance"}, \
            default="velocity_spectrum_distance"
        Which distance (spectra up to 10 Hz).
    frame_rate : float, default=100.0
        Frames per second.
    n_splits : int, default=20
        Random halvings averaged.
    random_state : int, RandomState instance or None, default=None
        Seeds the halvings.

    Returns
    -------
    distance : float
        The mean distance between the two halves over the ``n_splits`` halvings.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> y = [np.cumsum(rng.normal(size=(400, 3)), axis=0) for _ in range(6)]
    >>> split_half_distance(y, random_state=0) < 0.5
    True
    """
    y = check_sequences(y, input_name="y")
    if len(y) < 2:
        raise ValueError(f"split_half_distance needs at least 2 utterances, got {len(y)}.")
    if metric == "angle_coupling_distance":
        _check_three_angles(y, metric)
    sums = np.array([np.ravel(_SIDES[metric](seq, frame_rate)) for seq in y])
    rng = check_random_state(random_state)
    orders = [rng.permutation(len(y)) for _ in range(n_splits)]
    first = np.array([sums[order[: len(y) // 2]].sum(0) for order in orders])
    second = np.array([sums[order[len(y) // 2 :]].sum(0) for order in orders])
    if metric == "angle_coupling_distance":
        values = np.mean(np.abs(_pair_correlations(first) - _pair_correlations(second)), axis=1)
    else:
        shape = (n_splits, y[0].shape[1], -1)
        values = _spectrum_distance(first.reshape(shape), second.reshape(shape))
    return float(np.mean(values))
