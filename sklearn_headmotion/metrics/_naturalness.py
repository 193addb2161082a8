"""Does the motion move like a person? Amplitude, speed, acceleration and jerk.

These compare the distribution of the predicted motion with that of the true motion,
pooled over utterances, without asking whether it moves at the right moments (that is
:func:`~sklearn_headmotion.synchrony_above_chance`'s question). They follow the GENEA
challenge's numerical evaluations: histograms of speed and acceleration compared by
the Hellinger distance, and average jerk.
"""

from numbers import Integral

import numpy as np

from .._compat import Interval, StrOptions, validate_params
from ._sequence_metrics import _paired_sequences

__all__ = [
    "acceleration_histogram_distance",
    "amplitude_ratio",
    "jerk_ratio",
    "speed_histogram_distance",
]


class _Pooled:
    """A metric computed from per-utterance statistics that add up over utterances.

    ``prepare(y_true)`` fixes what depends on the whole truth (histogram bins);
    ``statistics(a, b, context)`` gives one utterance's vector of additive statistics;
    ``combine_rows(totals, context)`` the metric from each row of a matrix of their sums
    (one row per subset of utterances). The metric on any subset of utterances is then a
    sum and a combination, and the bootstrap combines all its resamples at once, which is
    what makes the bootstrap of a pooled metric cheap (see
    :func:`~sklearn_headmotion.bootstrap_interval`).
    """

    def __init__(self, statistics, combine_rows, prepare=None):
        self.statistics, self.combine_rows = statistics, combine_rows
        self.prepare = prepare or (lambda y_true: None)

    def per_utterance(self, y_true, y_pred):
        context = self.prepare(y_true)
        rows = np.array([self.statistics(a, b, context) for a, b in zip(y_true, y_pred)])
        return rows, context

    def combine(self, total, context):
        """The metric from the sums of one set of utterances."""
        value = self.combine_rows(np.asarray(total)[None], context)[0]
        return float(value) if np.ndim(value) == 0 else value

    def __call__(self, y_true, y_pred):
        rows, context = self.per_utterance(y_true, y_pred)
        return self.combine(rows.sum(axis=0), context)


def _power_statistics(a, b, context):
    """Squared deviations from the utterance's mean, per angle: prediction, truth."""
    return np.concatenate(
        [np.sum((b - b.mean(axis=0)) ** 2, axis=0), np.sum((a - a.mean(axis=0)) ** 2, axis=0)]
    )


def _amplitude(multioutput):
    def combine_rows(totals, context):
        pred, truth = np.split(totals, 2, axis=1)
        if np.any(truth <= 0):
            dims = np.flatnonzero(np.any(truth <= 0, axis=0)).tolist()
            raise ValueError(
                f"The true motion is constant within every utterance in dimension(s) "
                f"{dims}: the amplitude ratio is undefined."
            )
        ratio = np.sqrt(pred / truth)
        return ratio.mean(axis=1) if multioutput == "uniform_average" else ratio

    return _Pooled(_power_statistics, combine_rows)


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
    return _amplitude(multioutput)(y_true, y_pred)


def _magnitudes(x, order):
    """Norm over the angles of the ``order``-th frame difference of one utterance."""
    return np.linalg.norm(np.diff(x, n=order, axis=0), axis=1)


def _pooled_magnitudes(sequences, order):
    pieces = [_magnitudes(s, order) for s in sequences]
    values = np.concatenate(pieces)
    if not len(values):
        raise ValueError(f"No utterance has more than {order} frames.")
    return values


def _histogram(order, n_bins):
    """Hellinger distance of histograms of difference magnitudes, bins from the truth.

    ``n_bins`` equal bins span 0 to the true values' 99th percentile; one more bin
    takes everything above, so a prediction faster than anything true is not lost.
    """

    def prepare(y_true):
        values = _pooled_magnitudes(y_true, order)
        top = np.percentile(values, 99)
        if top <= 0:
            top = max(float(values.max()), np.finfo(float).tiny)
        return np.append(np.linspace(0.0, top, n_bins + 1), np.inf)

    def statistics(a, b, edges):
        return np.concatenate(
            [
                np.histogram(_magnitudes(a, order), edges)[0],
                np.histogram(_magnitudes(b, order), edges)[0],
            ]
        )

    def combine_rows(totals, edges):
        p, q = np.split(totals.astype(float), 2, axis=1)
        p, q = p / p.sum(axis=1, keepdims=True), q / q.sum(axis=1, keepdims=True)
        return np.sqrt(np.maximum(0.0, 1.0 - np.sum(np.sqrt(p * q), axis=1)))

    return _Pooled(statistics, combine_rows, prepare)


_HISTOGRAM_CONSTRAINTS = {
    "y_true": ["array-like"],
    "y_pred": ["array-like"],
    "n_bins": [Interval(Integral, 2, None, closed="left")],
}


_HISTOGRAM_DOC = """Hellinger distance between the histograms of true and predicted {what}.

    {definition} pooled over the frames of all utterances; the bins are set from the
    true values (``n_bins`` equal bins up to their 99th percentile, plus one above). 0
    for identical distributions, 1 for disjoint ones. {rewards}

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, n_dims)
        True and predicted trajectories at the same frame rate.
    n_bins : int, default=30
        Number of bins below the 99th percentile of the true values.

    Returns
    -------
    float
        Distance in ``[0, 1]``.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> y = [np.cumsum(rng.normal(size=(500, 3)), axis=0)]
    >>> {name}(y, y)
    0.0
    >>> {name}(y, [np.zeros((500, 3))]) > 0.9
    True
    """


@validate_params(_HISTOGRAM_CONSTRAINTS, prefer_skip_nested_validation=True)
def speed_histogram_distance(y_true, y_pred, *, n_bins=30):  # noqa: D103 (shared doc)
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    return _histogram(1, n_bins)(y_true, y_pred)


@validate_params(_HISTOGRAM_CONSTRAINTS, prefer_skip_nested_validation=True)
def acceleration_histogram_distance(y_true, y_pred, *, n_bins=30):  # noqa: D103
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    return _histogram(2, n_bins)(y_true, y_pred)


speed_histogram_distance.__doc__ = _HISTOGRAM_DOC.format(
    what="speed",
    name="speed_histogram_distance",
    definition="Speed is the norm over the angles of the frame-to-frame difference\n    "
    "(degrees per frame),",
    rewards="It rewards moving at human speeds as often as a human does,\n    and misses "
    "where and in which direction.",
)
acceleration_histogram_distance.__doc__ = _HISTOGRAM_DOC.format(
    what="acceleration",
    name="acceleration_histogram_distance",
    definition="Acceleration is the norm over the angles of the second frame\n    "
    "difference (degrees per frame squared),",
    rewards="It penalises jitter (too many large accelerations) and over-smoothing (too few).",
)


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
    return _JERK(y_true, y_pred)


def _jerk_statistics(a, b, context):
    return np.array([_magnitudes(b, 3).sum(), _magnitudes(a, 3).sum(), max(len(a) - 3, 0)])


def _jerk_combine_rows(totals, context):
    pred, truth, count = totals.T
    if np.any(count == 0):
        raise ValueError("No utterance has more than 3 frames.")
    if np.any(truth <= 0):
        raise ValueError("The true motion has no jerk (it is constant or linear): undefined.")
    return pred / truth


_JERK = _Pooled(_jerk_statistics, _jerk_combine_rows)

# How the bootstrap evaluates these metrics from per-utterance sums (keyword -> _Pooled).
amplitude_ratio._pooled = lambda multioutput="uniform_average": _amplitude(multioutput)
speed_histogram_distance._pooled = lambda n_bins=30: _histogram(1, n_bins)
acceleration_histogram_distance._pooled = lambda n_bins=30: _histogram(2, n_bins)
jerk_ratio._pooled = lambda: _JERK
