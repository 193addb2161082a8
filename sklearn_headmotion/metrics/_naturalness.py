"""Does the motion move like a person? Amplitude, speed, acceleration and jerk.

These compare the distribution of the predicted motion with that of the true motion,
pooled over utterances, without asking whether it moves at the right moments (that is
:func:`~sklearn_headmotion.synchrony_above_chance`'s question). They follow the GENEA
challenge's numerical evaluations: histograms of speed and acceleration compared by
the Hellinger distance, and average jerk.
"""

from numbers import Integral

import numpy as np
from sklearn.utils._param_validation import Interval, StrOptions, validate_params

from ._sequence_metrics import _paired_sequences

__all__ = [
    "acceleration_histogram_distance",
    "amplitude_ratio",
    "jerk_ratio",
    "speed_histogram_distance",
]


def _within_utterance_power(sequences):
    """Sum over utterances of the squared deviations from each utterance's mean."""
    return sum(np.sum((s - s.mean(axis=0)) ** 2, axis=0) for s in sequences)


@validate_params(
    {
        "y_true": ["array-like"],
        "y_pred": ["array-like"],
        "multioutput": [StrOptions({"raw_values", "uniform_average"})],
    },
    prefer_skip_nested_validation=True,
)
def amplitude_ratio(y_true, y_pred, *, multioutput="uniform_average"):
    """Within-utterance standard deviation of the prediction over that of the truth.

    Per angle, ``sqrt(sum_i sum_t (p_it - mean_t p_i)^2 / sum_i sum_t (y_it - mean_t
    y_i)^2)``: deviations from each utterance's own mean, pooled over utterances (so a
    nearly still utterance does not blow up a ratio). The constant mean pose scores 0,
    the truth 1, a system that moves twice as much 2. It rewards the right size of
    movement and misses its timing and its speed.

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, n_dims)
        True and predicted trajectories, one per utterance.
    multioutput : {"uniform_average", "raw_values"}, default="uniform_average"
        Mean over angles, or one ratio per angle.

    Returns
    -------
    float or ndarray of shape (n_dims,)
        Amplitude ratio.

    Examples
    --------
    >>> import numpy as np
    >>> y = [np.array([[0.0], [2.0], [0.0], [2.0]])]
    >>> amplitude_ratio(y, [0.5 * y[0] + 3.0])
    0.5
    """
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    truth = _within_utterance_power(y_true)
    if np.any(truth <= 0):
        dims = np.flatnonzero(truth <= 0).tolist()
        raise ValueError(
            f"The true motion is constant within every utterance in dimension(s) {dims}: "
            "the amplitude ratio is undefined."
        )
    ratio = np.sqrt(_within_utterance_power(y_pred) / truth)
    return float(ratio.mean()) if multioutput == "uniform_average" else ratio


def _difference_magnitudes(sequences, order):
    """Norm over angles of the ``order``-th frame difference, pooled over utterances."""
    pieces = [np.linalg.norm(np.diff(s, n=order, axis=0), axis=1) for s in sequences]
    pieces = [p for p in pieces if len(p)]
    if not pieces:
        raise ValueError(f"No utterance has more than {order} frames.")
    return np.concatenate(pieces)


def _hellinger(true_values, pred_values, n_bins):
    """Hellinger distance of two histograms with bins set from the true values.

    ``n_bins`` equal bins span 0 to the true values' 99th percentile; one more bin
    takes everything above, so a prediction faster than anything true is not lost.
    """
    top = np.percentile(true_values, 99)
    if top <= 0:
        top = max(float(true_values.max()), np.finfo(float).tiny)
    edges = np.append(np.linspace(0.0, top, n_bins + 1), np.inf)
    p = np.histogram(true_values, bins=edges)[0] / len(true_values)
    q = np.histogram(pred_values, bins=edges)[0] / len(pred_values)
    return float(np.sqrt(max(0.0, 1.0 - np.sum(np.sqrt(p * q)))))


_HISTOGRAM_CONSTRAINTS = {
    "y_true": ["array-like"],
    "y_pred": ["array-like"],
    "n_bins": [Interval(Integral, 2, None, closed="left")],
}


@validate_params(_HISTOGRAM_CONSTRAINTS, prefer_skip_nested_validation=True)
def speed_histogram_distance(y_true, y_pred, *, n_bins=30):
    """Hellinger distance between the histograms of true and predicted speed.

    Speed is the norm over the angles of the frame-to-frame difference (degrees per
    frame), pooled over the frames of all utterances; the bins are set from the true
    speeds (``n_bins`` equal bins up to their 99th percentile, plus one above). 0 for
    identical distributions, 1 for disjoint ones. It rewards moving at human speeds as
    often as a human does, and misses where and in which direction.

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, n_dims)
        True and predicted trajectories at the same frame rate.
    n_bins : int, default=30
        Number of bins below the 99th percentile of the true speeds.

    Returns
    -------
    float
        Distance in ``[0, 1]``.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> y = [np.cumsum(rng.normal(size=(500, 3)), axis=0)]
    >>> speed_histogram_distance(y, y)
    0.0
    >>> speed_histogram_distance(y, [np.zeros((500, 3))]) > 0.9
    True
    """
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    return _hellinger(_difference_magnitudes(y_true, 1), _difference_magnitudes(y_pred, 1), n_bins)


@validate_params(_HISTOGRAM_CONSTRAINTS, prefer_skip_nested_validation=True)
def acceleration_histogram_distance(y_true, y_pred, *, n_bins=30):
    """Hellinger distance between the histograms of true and predicted acceleration.

    As :func:`speed_histogram_distance`, with the norm of the second frame difference
    (degrees per frame squared). It penalises jitter (too many large accelerations)
    and over-smoothing (too few).

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, n_dims)
        True and predicted trajectories at the same frame rate.
    n_bins : int, default=30
        Number of bins below the 99th percentile of the true accelerations.

    Returns
    -------
    float
        Distance in ``[0, 1]``.

    Examples
    --------
    >>> import numpy as np
    >>> y = [np.sin(np.linspace(0, 20, 300))[:, None]]
    >>> acceleration_histogram_distance(y, y)
    0.0
    """
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    return _hellinger(_difference_magnitudes(y_true, 2), _difference_magnitudes(y_pred, 2), n_bins)


@validate_params(
    {"y_true": ["array-like"], "y_pred": ["array-like"]}, prefer_skip_nested_validation=True
)
def jerk_ratio(y_true, y_pred):
    """Mean jerk of the prediction over the mean jerk of the truth.

    Jerk is the norm over the angles of the third frame difference, averaged over the
    frames of all utterances. 1 matches the truth; below 1 the prediction is smoother
    than a person (over-smoothed), above 1 it is jerkier (frame-to-frame jitter). It
    misses everything about the size and timing of the movements.

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, n_dims)
        True and predicted trajectories at the same frame rate.

    Returns
    -------
    float
        Non-negative ratio.

    Examples
    --------
    >>> import numpy as np
    >>> y = [np.sin(np.linspace(0, 20, 300))[:, None]]
    >>> round(jerk_ratio(y, [2 * y[0]]), 6)
    2.0
    """
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    truth = _difference_magnitudes(y_true, 3).mean()
    if truth <= 0:
        raise ValueError("The true motion has no jerk (it is constant or linear): undefined.")
    return float(_difference_magnitudes(y_pred, 3).mean() / truth)
