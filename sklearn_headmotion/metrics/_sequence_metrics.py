"""Evaluation of predicted head motion: CCA, MSE, class recognition rate.

All metrics take collections (one sequence per utterance), compute a value per
utterance and average over utterances, as the paper reports its results; pairs whose
lengths differ by at most two frames are trimmed to the shorter one (see
:func:`sklearn_headmotion._sequences.align_lengths`).
"""

import warnings
from numbers import Real

import numpy as np
from joblib import delayed
from sklearn.base import clone
from sklearn.exceptions import UndefinedMetricWarning
from sklearn.metrics import balanced_accuracy_score, cohen_kappa_score, make_scorer
from sklearn.model_selection import check_cv

from .._compat import (
    HasMethods,
    Interval,
    StrOptions,
    _num_samples,
    _safe_indexing,
    validate_params,
)
from .._sequences import align_lengths, check_label_sequences, check_sequences
from ..utils._parallel import N_JOBS, run_parallel

__all__ = [
    "canonical_correlation",
    "cca_scorer",
    "cross_val_predict",
    "mse_scorer",
    "standardized_mse_scorer",
    "recognition_rate",
    "sequence_mse",
]

# Centered values within this fraction of a sequence's magnitude of zero count as constant.
_CONSTANT_RTOL = 1e-10


def _paired_sequences(y_true, y_pred):
    y_true = check_sequences(y_true, input_name="y_true")
    y_pred = check_sequences(
        y_pred, input_name="y_pred", n_features=y_true[0].shape[1], reference="y_true"
    )
    return align_lengths(y_true, y_pred, x_name="y_true", y_name="y_pred")


def _column_space(a):
    """Orthonormal basis of the column space of the centered ``a`` (empty if constant)."""
    centred = a - a.mean(axis=0)
    magnitude = max(np.abs(a).max(), np.finfo(float).tiny)
    u, s, _ = np.linalg.svd(centred, full_matrices=False)
    if s.size == 0 or s[0] <= _CONSTANT_RTOL * magnitude * np.sqrt(len(a)):
        return u[:, :0]
    # Drop directions that are numerically zero next to the largest one.
    rank = int(np.sum(s > s[0] * max(a.shape) * np.finfo(float).eps))
    return u[:, :rank]


def _first_canonical_correlation(a, b):
    """First canonical correlation of two paired frame matrices, or None if undefined."""
    qa, qb = _column_space(a), _column_space(b)
    if qa.shape[1] == 0 or qb.shape[1] == 0:
        return None
    # The singular values of Qa^T Qb are the cosines of the principal angles between the
    # two centered column spaces, i.e. the canonical correlations (Bjorck & Golub 1973).
    return float(min(np.linalg.svd(qa.T @ qb, compute_uv=False)[0], 1.0))


@validate_params(
    {
        "y_true": ["array-like"],
        "y_pred": ["array-like"],
        "average": ["boolean"],
        "zero_variance": [StrOptions({"warn"}), Interval(Real, 0, 1, closed="both"), "nan"],
    },
    prefer_skip_nested_validation=True,
)
def canonical_correlation(y_true, y_pred, *, average=True, zero_variance="warn"):
    """First canonical correlation between true and predicted trajectories.

    For each utterance, the first canonical correlation is the largest Pearson
    correlation between a linear combination of the true angles and a linear combination
    of the predicted ones. It is computed exactly from orthonormal bases of the two
    centered frame matrices (the largest singular value of ``Qa^T Qb``), so it is
    invariant to any invertible affine transform of either side, symmetric, and in
    ``[0, 1]``. Directions of numerically zero variance are dropped.

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, n_dims)
        True and predicted trajectories, one per utterance.
    average : bool, default=True
        Return the mean over utterances; False returns one value per utterance.
    zero_variance : "warn", float in [0, 1] or nan, default="warn"
        Value for an utterance where either trajectory is constant (or has fewer than two
        frames), where the correlation is undefined: ``"warn"`` uses 0.0 and emits an
        :class:`~sklearn.exceptions.UndefinedMetricWarning` naming the utterances; a
        number (e.g. ``0.0`` or ``np.nan``) is used silently. A sequence counts as
        constant when its centered values are within ``1e-10`` times its largest absolute
        value of zero.

    Returns
    -------
    float or ndarray of shape (n_utterances,)
        Mean or per-utterance first canonical correlation.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> y = [rng.normal(size=(50, 3))]
    >>> A = np.array([[2.0, 1.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 3.0]])
    >>> round(canonical_correlation(y, [y[0] @ A + 5.0]), 6)
    1.0
    """
    if isinstance(zero_variance, bool):
        raise ValueError(
            f"zero_variance must be 'warn', a number in [0, 1] or nan, got {zero_variance!r}; "
            "a boolean would score undefined utterances as 0 or 1 by accident."
        )
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    scores = np.empty(len(y_true))
    undefined = []
    for i, (a, b) in enumerate(zip(y_true, y_pred)):
        rho = _first_canonical_correlation(a, b) if len(a) >= 2 else None
        if rho is None:
            undefined.append(i)
            rho = 0.0 if zero_variance == "warn" else float(zero_variance)
        scores[i] = rho
    if undefined and zero_variance == "warn":
        shown = ", ".join(map(str, undefined[:10])) + (", ..." if len(undefined) > 10 else "")
        warnings.warn(
            f"Canonical correlation is undefined for {len(undefined)} utterance(s) with a "
            f"constant true or predicted trajectory (utterances {shown}); 0.0 was used. "
            "Set zero_variance to choose another value.",
            UndefinedMetricWarning,
            stacklevel=2,
        )
    return float(scores.mean()) if average else scores


@validate_params(
    {
        "y_true": ["array-like"],
        "y_pred": ["array-like"],
        "scale": ["array-like", None],
        "multioutput": [StrOptions({"uniform_average", "raw_values"})],
        "average": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def sequence_mse(y_true, y_pred, *, scale=None, multioutput="uniform_average", average=True):
    """Mean squared error per utterance, averaged over utterances.

    For utterance ``i`` and dimension ``d`` the error is
    ``mean_t ((y_true[i][t, d] - y_pred[i][t, d]) / scale[d]) ** 2``.

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, n_dims)
        True and predicted trajectories, one per utterance.
    scale : array-like of shape (n_dims,), default=None
        Per-dimension scale that standardizes the errors, e.g. the standard deviation of
        each angle in the training data; must be positive. None leaves the errors in the
        data's units (degrees squared for head angles).
    multioutput : {"uniform_average", "raw_values"}, default="uniform_average"
        Average the dimensions, or return one value per dimension.
    average : bool, default=True
        Average over utterances; False returns one row per utterance.

    Returns
    -------
    float or ndarray
        Shape ``()`` / ``(n_dims,)`` with ``average=True``, ``(n_utterances,)`` /
        ``(n_utterances, n_dims)`` without.

    Examples
    --------
    >>> import numpy as np
    >>> y = [np.zeros((4, 3)), np.ones((2, 3))]
    >>> sequence_mse(y, y)
    0.0
    >>> sequence_mse([np.zeros((2, 1))], [np.full((2, 1), 2.0)], scale=[2.0])
    1.0
    """
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    n_dims = y_true[0].shape[1]
    if scale is None:
        scale = np.ones(n_dims)
    else:
        scale = np.asarray(scale, dtype=np.float64).reshape(-1)
        if scale.shape != (n_dims,):
            raise ValueError(f"scale has {scale.size} values for {n_dims} dimensions.")
        if not np.all(np.isfinite(scale)) or np.any(scale <= 0):
            raise ValueError(f"scale must be positive and finite, got {scale}.")
    per_utterance = np.array(
        [np.mean(((a - b) / scale) ** 2, axis=0) for a, b in zip(y_true, y_pred)]
    )
    if multioutput == "uniform_average":
        per_utterance = per_utterance.mean(axis=1)
    if not average:
        return per_utterance
    result = per_utterance.mean(axis=0)
    return float(result) if np.ndim(result) == 0 else result


@validate_params(
    {
        "labels_true": ["array-like"],
        "labels_pred": ["array-like"],
        "score": [StrOptions({"accuracy", "kappa", "balanced_accuracy"})],
    },
    prefer_skip_nested_validation=True,
)
def recognition_rate(labels_true, labels_pred, *, score="accuracy"):
    """How well per-frame classes are recognized, over the frames of all utterances.

    Frames are pooled, so a long utterance weighs more than a short one. Frame accuracy
    alone flatters a recognizer when one class dominates (always answering the commonest
    class scores its share); Cohen's kappa (0 for chance agreement given both sides'
    class frequencies, 1 for perfect) and balanced accuracy (the mean recall over the
    true classes; ``1 / n_classes`` for a constant answer) do not.

    Parameters
    ----------
    labels_true, labels_pred : list of array-like of shape (n_frames_i,)
        True and recognized per-frame class labels, one sequence per utterance.
    score : {"accuracy", "kappa", "balanced_accuracy"}, default="accuracy"
        Frame accuracy, Cohen's kappa
        (:func:`sklearn.metrics.cohen_kappa_score`) or balanced accuracy
        (:func:`sklearn.metrics.balanced_accuracy_score`).

    Returns
    -------
    float
        Accuracy and balanced accuracy in ``[0, 1]``; kappa in ``[-1, 1]`` (0.0 where
        both sides use one and the same class only).

    Examples
    --------
    >>> recognition_rate([[0, 0, 1, 1]], [[0, 1, 1, 1]])
    0.75
    >>> recognition_rate([[0, 0, 0, 1]], [[0, 0, 0, 0]], score="balanced_accuracy")
    0.5
    """
    labels_true = check_label_sequences(labels_true, input_name="labels_true")
    labels_pred = check_label_sequences(labels_pred, input_name="labels_pred")
    labels_true, labels_pred = align_lengths(
        labels_true, labels_pred, x_name="labels_true", y_name="labels_pred"
    )
    true, pred = np.concatenate(labels_true), np.concatenate(labels_pred)
    if score == "accuracy":
        return float(np.mean(true == pred))
    if score == "balanced_accuracy":
        with warnings.catch_warnings():
            # Recognized classes absent from the truth carry no recall: not a problem.
            warnings.simplefilter("ignore", UserWarning)
            return float(balanced_accuracy_score(true, pred))
    if np.unique(np.concatenate([true, pred])).size < 2:
        return 0.0
    return float(cohen_kappa_score(true, pred))


#: Scorer for ``scoring=``: mean first canonical correlation (greater is better).
cca_scorer = make_scorer(canonical_correlation)

#: Scorer for ``scoring=``: negated mean MSE in the data's units, squared degrees (greater
#: is better). For the scale of ``headmotion compare``'s "MSE (standardized)" use
#: :data:`standardized_mse_scorer`.
mse_scorer = make_scorer(sequence_mse, greater_is_better=False)


def _standardized_mse(y_true, y_pred):
    """MSE with each angle's errors divided by the scored truth's standard deviation."""
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    scale = np.concatenate(y_true).std(axis=0)
    return sequence_mse(y_true, y_pred, scale=np.where(scale > 0, scale, 1.0))


#: Scorer for ``scoring=``: negated mean MSE with each angle standardized by the standard
#: deviation of the scored utterances' true motion (greater is better): 1 is about the
#: still mean pose's, the scale of ``headmotion compare``'s "MSE (standardized)" (which
#: divides by the training utterances' deviation instead). Unitless, unlike
#: :data:`mse_scorer`.
standardized_mse_scorer = make_scorer(_standardized_mse, greater_is_better=False)


def _index_params(params, indices, n_samples):
    """Select the entries of per-utterance fit parameters; pass the others unchanged."""
    out = {}
    for key, value in params.items():
        try:
            per_sample = _num_samples(value) == n_samples
        except TypeError:
            per_sample = False
        out[key] = _safe_indexing(value, indices) if per_sample else value
    return out


def _fit_and_predict(estimator, X, y, train, test, params, method):
    X_train = _safe_indexing(X, train)
    y_train = None if y is None else _safe_indexing(y, train)
    estimator.fit(X_train, y_train, **_index_params(params, train, _num_samples(X)))
    return list(getattr(estimator, method)(_safe_indexing(X, test)))


@validate_params(
    {
        "estimator": [HasMethods(["fit"])],
        "X": ["array-like"],
        "y": ["array-like", None],
        "groups": ["array-like", None],
        "cv": ["cv_object"],
        "n_jobs": N_JOBS,
        "verbose": ["verbose"],
        "params": [dict, None],
        "method": [str],
    },
    prefer_skip_nested_validation=True,
)
def cross_val_predict(
    estimator,
    X,
    y=None,
    *,
    groups=None,
    cv=None,
    n_jobs=None,
    verbose=0,
    params=None,
    method="predict",
):
    """Out-of-fold predictions for every utterance of a sequence collection.

    The sequence counterpart of :func:`sklearn.model_selection.cross_val_predict`, which
    cannot concatenate ragged predictions. Each utterance is predicted by the model
    fitted on the folds it is not in.

    Parameters
    ----------
    estimator : estimator
        Sequence estimator; cloned for every fold.
    X : list of array-like
        One input sequence (or waveform) per utterance.
    y : list of array-like, default=None
        One target sequence per utterance.
    groups : array-like of shape (n_utterances,), default=None
        Group of every utterance (e.g. its speaker), for group-aware splitters.
    cv : int, cross-validation generator or iterable, default=None
        As in scikit-learn; the test folds must partition the utterances. None is 5-fold.
    n_jobs : int, default=None
        Number of folds fitted in parallel (joblib).
    verbose : int, default=0
        Verbosity of joblib.
    params : dict, default=None
        Fit parameters; those with one entry per utterance (e.g. ``labels``) are split
        with the data.
    method : str, default="predict"
        Method that produces the output, e.g. ``"predict"``, ``"recognize"``,
        ``"transform"``.

    Returns
    -------
    list
        One prediction per utterance, in the order of ``X``.

    Examples
    --------
    >>> from sklearn_headmotion import make_talking_head_corpus as make_corpus
    >>> corpus = make_corpus(n_utterances=6, n_speakers=3, duration=(2, 3), random_state=0)
    >>> from sklearn.model_selection import GroupKFold
    >>> from sklearn_headmotion import (
    ...     RandomHeadRegressor, Resampler, cross_val_predict, make_features
    ... )
    >>> X = make_features(sr=corpus.sr).fit_transform(corpus.audio)
    >>> y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    >>> predicted = cross_val_predict(
    ...     RandomHeadRegressor(random_state=0), X, y, groups=corpus.speakers, cv=GroupKFold(3)
    ... )
    >>> len(predicted), all(len(p) == len(t) for p, t in zip(predicted, y))
    (6, True)
    """
    params = {} if params is None else dict(params)
    n_samples = _num_samples(X)
    if y is not None and _num_samples(y) != n_samples:
        raise ValueError(f"X has {n_samples} utterances but y has {_num_samples(y)}.")
    if not hasattr(estimator, method):
        raise AttributeError(f"{type(estimator).__name__} has no method {method!r}.")
    cv = check_cv(cv, classifier=False)
    splits = list(cv.split(np.zeros(n_samples), None, groups))
    test_indices = np.concatenate([test for _, test in splits])
    if not np.array_equal(np.sort(test_indices), np.arange(n_samples)):
        raise ValueError(
            "cross_val_predict needs test folds that contain every utterance exactly once."
        )
    fold_predictions = run_parallel(
        (
            delayed(_fit_and_predict)(clone(estimator), X, y, train, test, params, method)
            for train, test in splits
        ),
        n_jobs=n_jobs,
        verbose=verbose,
    )
    predictions = [None] * n_samples
    for (_, test), fold in zip(splits, fold_predictions):
        for index, prediction in zip(test, fold):
            predictions[index] = prediction
    return predictions
