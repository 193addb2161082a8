"""Is a difference real? Paired bootstrap intervals over test utterances."""

import functools
import inspect
from numbers import Integral, Real

import numpy as np
from joblib import delayed
from sklearn.utils import Bunch, check_random_state

from .._compat import Interval, validate_params
from .._sequences import check_sequences
from ..utils._parallel import N_JOBS, run_parallel
from ._sequence_metrics import _paired_sequences

__all__ = ["bootstrap_interval"]


def _unwrap(metric):
    """The function and keyword arguments of a metric, through ``functools.partial``."""
    if isinstance(metric, functools.partial) and not metric.args:
        return metric.func, dict(metric.keywords)
    return metric, {}


def _per_utterance(metric):
    """True if ``metric(y_true, y_pred, average=False)`` gives per-utterance values."""
    func, _ = _unwrap(metric)
    try:
        return "average" in inspect.signature(func).parameters
    except (TypeError, ValueError):
        return False


def _resample_row(metric, y_true, predictions, idx):
    return [metric([y_true[i] for i in idx], [p[i] for i in idx]) for p in predictions]


def _weights(indices, n):
    """``weights[r, i]``: how often resample ``r`` draws utterance ``i``."""
    return np.stack([np.bincount(idx, minlength=n) for idx in indices]).astype(float)


def _resampled_means(per_utt, weights):
    """Means of per-utterance values (rows: predictions) on all and on every resample."""
    # A resample of whole speakers holds as many utterances as they have.
    counts = weights.sum(axis=1, keepdims=True)
    return per_utt.mean(axis=1), (weights @ per_utt.T) / counts


def _resampled_values(metric, y_true, predictions, indices, n_jobs=None):
    """Metric of every prediction on all utterances and on every resample (rows)."""
    n = len(y_true)
    weights = _weights(indices, n)
    func, keywords = _unwrap(metric)
    if _per_utterance(metric):
        # The mean of per-utterance values: compute them once, resample the means.
        per_utt = np.array(
            [np.asarray(metric(y_true, p, average=False), dtype=float) for p in predictions]
        )
        return _resampled_means(per_utt, weights)
    pooled = getattr(func, "_pooled", None)
    if pooled is not None:
        # A pooled metric of the package: per-utterance sums, resampled by weights.
        spec = pooled(**keywords)
        full, rows = [], []
        for p in predictions:
            stats, context = spec.per_utterance(*_paired_sequences(y_true, p))
            full.append(spec.combine(stats.sum(axis=0), context))
            rows.append(spec.combine_rows(weights @ stats, context))
        return np.array(full, dtype=float), np.array(rows, dtype=float).T
    full = np.array([metric(y_true, p) for p in predictions], dtype=float)
    # Any other metric is recomputed on every resample: the one place worth workers.
    rows = run_parallel(
        (delayed(_resample_row)(metric, y_true, predictions, idx) for idx in indices),
        n_jobs=n_jobs,
    )
    return full, np.array(rows, dtype=float)


@validate_params(
    {
        "metric": [callable],
        "y_true": ["array-like"],
        "y_pred": ["array-like"],
        "y_pred_reference": ["array-like", None],
        "n_resamples": [Interval(Integral, 1, None, closed="left")],
        "confidence_level": [Interval(Real, 0, 1, closed="neither")],
        "random_state": ["random_state"],
        "n_jobs": N_JOBS,
        "groups": ["array-like", None],
    },
    prefer_skip_nested_validation=True,
)
def bootstrap_interval(
    metric,
    y_true,
    y_pred,
    *,
    y_pred_reference=None,
    n_resamples=1000,
    confidence_level=0.95,
    random_state=None,
    n_jobs=None,
    groups=None,
):
    """Percentile bootstrap interval of a metric over test utterances, paired.

    Each resample draws as many utterances as there are, with replacement, and
    recomputes the metric on them. With ``y_pred_reference`` (another system's
    predictions of the same utterances) the same resamples give the interval of the
    difference ``metric(y_pred) - metric(y_pred_reference)``: the pairing removes the
    variation that comes from which utterances happen to be in the test set, so a
    difference whose interval excludes 0 is beyond that noise.

    A metric with an ``average`` parameter (such as
    :func:`~sklearn_headmotion.canonical_correlation`) is computed once per utterance
    and its resampled means are taken. The package's pooled metrics (such as
    :func:`~sklearn_headmotion.speed_histogram_distance`) are computed from per-utterance
    sums (histogram counts with the bins of all test utterances, squared deviations,
    moments), so a resample costs one addition; any other metric is recomputed on every
    resample.

    With ``groups`` (the speaker of each utterance) the bootstrap resamples speakers,
    with replacement, and each drawn speaker brings all of their utterances (a cluster
    bootstrap): utterances of one speaker are not independent, and an interval over
    them alone is too narrow for a claim about other speakers.

    Parameters
    ----------
    metric : callable
        ``metric(y_true, y_pred) -> float``.
    y_true, y_pred : list of array-like of shape (n_frames_i, n_dims)
        True and predicted trajectories; at least two utterances.
    y_pred_reference : list of array-like, default=None
        Predictions of a second system for the same utterances.
    n_resamples : int, default=1000
        Number of bootstrap resamples.
    confidence_level : float, default=0.95
        Coverage of the intervals.
    random_state : int, RandomState instance or None, default=None
        Seeds the resampling.
    n_jobs : int, default=None
        Resamples computed in parallel, for metrics that are recomputed on every
        resample (per-utterance and pooled metrics need no workers).
    groups : array-like of shape (n_utterances,), default=None
        The cluster (speaker) of every utterance: resample clusters instead of
        utterances. At least two clusters.

    Returns
    -------
    result : Bunch
        ``estimate``, ``low``, ``high`` (the metric on all utterances and its interval);
        with a reference also ``difference``, ``difference_low``, ``difference_high``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import sequence_mse
    >>> rng = np.random.default_rng(0)
    >>> y = [rng.normal(size=(50, 3)) for _ in range(20)]
    >>> noisy = [t + rng.normal(size=t.shape) for t in y]
    >>> r = bootstrap_interval(sequence_mse, y, noisy, y_pred_reference=y, random_state=0)
    >>> bool(r.low < r.estimate < r.high), bool(r.difference_low > 0)
    (True, True)
    """
    y_true = check_sequences(y_true, input_name="y_true")
    if len(y_true) < 2:
        raise ValueError(
            f"A bootstrap over utterances needs at least two utterances, got {len(y_true)}."
        )
    predictions = [check_sequences(y_pred, input_name="y_pred")]
    if y_pred_reference is not None:
        predictions.append(check_sequences(y_pred_reference, input_name="y_pred_reference"))
    for name, p in zip(("y_pred", "y_pred_reference"), predictions):
        if len(p) != len(y_true):
            raise ValueError(f"{name} has {len(p)} utterances but y_true has {len(y_true)}.")
    if groups is not None:
        groups = np.asarray(groups)
        if groups.shape != (len(y_true),):
            raise ValueError(
                f"groups has shape {groups.shape} but there are {len(y_true)} utterances."
            )
        if len(np.unique(groups)) < 2:
            raise ValueError("A bootstrap over groups needs at least two groups.")
    indices = resampling_indices(len(y_true), n_resamples, random_state, groups=groups)
    full, resampled = _resampled_values(metric, y_true, predictions, indices, n_jobs)
    low, high = percentile_interval(resampled[:, 0], confidence_level)
    result = Bunch(estimate=float(full[0]), low=low, high=high)
    if y_pred_reference is not None:
        d_low, d_high = percentile_interval(resampled[:, 0] - resampled[:, 1], confidence_level)
        result.update(
            difference=float(full[0] - full[1]), difference_low=d_low, difference_high=d_high
        )
    return result


def resampling_indices(n_utterances, n_resamples, random_state, *, groups=None):
    """The utterances every bootstrap resample draws (row r: resample r).

    Drawn as :func:`bootstrap_interval` draws them, so that figures resampled apart
    with the same seed pair up with its intervals. With ``groups`` (one label per
    utterance), each resample draws as many groups as there are, with replacement, and
    holds every utterance of each group drawn: a list of index arrays of different
    lengths (groups in sorted order, utterances in their order).
    """
    rng = check_random_state(random_state)
    if groups is None:
        return rng.randint(0, n_utterances, size=(n_resamples, n_utterances))
    labels, members = np.unique(np.asarray(groups), return_inverse=True)
    clusters = [np.flatnonzero(members == k) for k in range(len(labels))]
    drawn = rng.randint(0, len(clusters), size=(n_resamples, len(clusters)))
    return [np.concatenate([clusters[k] for k in row]) for row in drawn]


def resampled_metric(metric, y_true, y_pred, indices):
    """A metric on all utterances and on each resample of ``indices``.

    For a figure reused in several intervals and paired differences (the comparison's),
    computed once: the interval is :func:`percentile_interval` of the resampled values,
    and a paired difference that of the difference of two systems' values on the same
    ``indices``.

    Returns
    -------
    estimate : float
    resampled : ndarray of shape (n_resamples,)
    """
    y_true = check_sequences(y_true, input_name="y_true")
    full, resampled = _resampled_values(
        metric, y_true, [check_sequences(y_pred, input_name="y_pred")], indices
    )
    return float(full[0]), resampled[:, 0]


def resampled_mean(values, indices):
    """The mean of per-utterance values on all utterances and on each resample of ``indices``.

    What :func:`resampled_metric` gives for a metric with ``average=False``, from values
    already computed.

    Returns
    -------
    estimate : float
    resampled : ndarray of shape (n_resamples,)
    """
    per_utt = np.asarray(values, dtype=float)[None, :]
    full, resampled = _resampled_means(per_utt, _weights(indices, per_utt.shape[1]))
    return float(full[0]), resampled[:, 0]


def percentile_interval(values, confidence_level=0.95):
    """The central ``confidence_level`` percentile interval of resampled values."""
    tail = 100 * (1 - confidence_level) / 2
    low, high = np.percentile(values, [tail, 100 - tail])
    return float(low), float(high)
