"""Does the motion follow this speech? Chance-corrected and pooled correlations.

The per-utterance first canonical correlation (CCA) of two smooth trajectories is large
even when they are unrelated: a few slow movements in each leave few effective degrees
of freedom. :func:`synchrony_above_chance` subtracts what the same prediction reaches
against a stretch of the same true motion that is out of step with the speech.
"""

import warnings
from numbers import Integral

import numpy as np
from sklearn.exceptions import UndefinedMetricWarning

from .._compat import Interval, StrOptions, validate_params
from .._sequences import check_sequences, concat_sequences
from ._naturalness import _Pooled
from ._sequence_metrics import _first_canonical_correlation, _paired_sequences

__all__ = [
    "angle_correlation",
    "cca_chance_level",
    "global_canonical_correlation",
    "synchrony_above_chance",
]


def _warn_undefined(undefined, what):
    if undefined:
        shown = ", ".join(map(str, undefined[:10])) + (", ..." if len(undefined) > 10 else "")
        warnings.warn(
            f"{what} is undefined for {len(undefined)} utterance(s) with a constant true "
            f"or predicted trajectory (utterances {shown}); 0.0 was used.",
            UndefinedMetricWarning,
            stacklevel=3,
        )


def _cca_or_zero(a, b):
    rho = _first_canonical_correlation(a, b) if len(a) >= 2 else None
    return (0.0, True) if rho is None else (rho, False)


def _windowed_synchrony(a, b, lags):
    """In-step minus out-of-step windowed CCA of one utterance, and whether defined."""
    n_frames = len(a)
    own, null = [], []
    for lag in lags:
        s = int(round(lag * n_frames))
        n = n_frames - s
        if s < 1 or n < 2:
            continue
        # The prediction's first and last n frames, each against the truth's same
        # window (in step) and against the truth's other window, s frames away.
        for pred, same, other in [(b[:n], a[:n], a[s:]), (b[s:], a[s:], a[:n])]:
            rho_own, missing_own = _cca_or_zero(same, pred)
            rho_null, missing_null = _cca_or_zero(other, pred)
            if not (missing_own or missing_null):
                own.append(rho_own)
                null.append(rho_null)
    if not own:
        return 0.0, False
    return float(np.mean(own) - np.mean(null)), True


@validate_params(
    {
        "y_true": ["array-like"],
        "y_pred": ["array-like"],
        "lags": ["array-like"],
        "average": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def synchrony_above_chance(y_true, y_pred, *, lags=(0.25, 0.5, 0.75), average=True):
    """Canonical correlation with the speech's own motion, minus its chance level.

    For utterance ``i`` with ``T`` frames and each lag ``s = l T`` (``l`` in ``lags``),
    the prediction's first ``T - s`` frames are correlated (first canonical
    correlation) with the true motion of the same frames (in step) and with the true
    motion ``s`` frames later (out of step); likewise its last ``T - s`` frames with the
    truth of the same frames and ``s`` frames earlier. The score is the mean in-step
    CCA minus the mean out-of-step CCA over lags and windows::

        mean CCA(p[w], y[w]) - mean CCA(p[w], y[w shifted by s])

    The out-of-step window is a null of the same length, amplitude and smoothness,
    from the same utterance (so the same speaker and recording), compared with the same
    stretch of prediction, but out of step with the speech. Both terms use windows of
    one length, so for any prediction unrelated to the speech (random motion, smooth or
    not, the time-reversed truth, another utterance's motion) the score is zero in
    expectation, whatever the smoothness and the slow trends of either side; a
    prediction that moves when the true head moves scores above zero. It is smaller
    than the full-length :func:`~sklearn_headmotion.canonical_correlation` minus its
    chance level would suggest, since the windows are shorter than the utterance.

    Why not a circular shift of the truth: its wrap-around joins the end of the
    utterance to its start, a jump that real recordings with a slow drift of posture
    make large; a smooth prediction then correlates less with the shifted truth than
    with any real stretch of it, which biases the score upwards (by +0.03 for smooth
    random motion and +0.07 for the time-reversed truth on real talking-head clips,
    against -0.006 and -0.005 with lagged windows).

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, n_dims)
        True and predicted trajectories, one per utterance.
    lags : array-like of float in (0, 1), default=(0.25, 0.5, 0.75)
        Lags as fractions of each utterance's length. Lags far from 0 keep the null out
        of step (a head-motion trajectory stays correlated with itself for about a
        second); lags near 1 leave short windows.
    average : bool, default=True
        Return the mean over utterances; False returns one value per utterance.

    Returns
    -------
    float or ndarray of shape (n_utterances,)
        Chance-corrected correlation, in ``[-1, 1]``; 0 for an utterance where the
        prediction or the truth is constant in every window (with an
        :class:`~sklearn.exceptions.UndefinedMetricWarning`).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> y = [rng.normal(size=(400, 3))]
    >>> synchrony_above_chance(y, y) > 0.5
    True
    >>> abs(synchrony_above_chance(y, [rng.normal(size=(400, 3))])) < 0.1
    True
    """
    lags = np.asarray(lags, dtype=np.float64).ravel()
    if lags.size == 0 or np.any((lags <= 0) | (lags >= 1)):
        raise ValueError(f"lags must be fractions strictly between 0 and 1, got {lags}.")
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    scores = np.empty(len(y_true))
    undefined = []
    for i, (a, b) in enumerate(zip(y_true, y_pred)):
        scores[i], defined = _windowed_synchrony(a, b, lags)
        if not defined:
            undefined.append(i)
    _warn_undefined(undefined, "Synchrony above chance")
    return float(scores.mean()) if average else scores


@validate_params(
    {"y_true": ["array-like"], "average": ["boolean"]}, prefer_skip_nested_validation=True
)
def cca_chance_level(y_true, *, average=True):
    """Mean CCA between each utterance's true motion and that of the next utterance.

    The level that per-utterance CCA reaches between unrelated trajectories of a corpus
    (utterance ``i`` against utterance ``i + 1``, cyclically, both cut to the shorter
    length): what :func:`~sklearn_headmotion.canonical_correlation` gives without any
    link to the speech. :func:`synchrony_above_chance` corrects each utterance for its
    own chance level instead.

    Parameters
    ----------
    y_true : list of array-like of shape (n_frames_i, n_dims)
        True trajectories; at least two utterances.
    average : bool, default=True
        Return the mean over pairs; False returns one value per pair.

    Returns
    -------
    float or ndarray of shape (n_utterances,)
        CCA of the mismatched pairs (pairs with a constant trajectory are left out of
        the mean, with a warning).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> y = [np.cumsum(rng.normal(size=(300, 3)), axis=0) for _ in range(10)]
    >>> 0.2 < cca_chance_level(y) < 0.9
    True
    """
    y_true = check_sequences(y_true, input_name="y_true")
    if len(y_true) < 2:
        raise ValueError(
            f"cca_chance_level needs at least two utterances to pair, got {len(y_true)}."
        )
    values, undefined = np.empty(len(y_true)), []
    for i, a in enumerate(y_true):
        b = y_true[(i + 1) % len(y_true)]
        n = min(len(a), len(b))
        rho = _first_canonical_correlation(a[:n], b[:n]) if n >= 2 else None
        values[i] = np.nan if rho is None else rho
        if rho is None:
            undefined.append(i)
    _warn_undefined(undefined, "The chance-level CCA")
    if not average:
        return values
    if len(undefined) == len(values):
        return 0.0
    return float(np.nanmean(values))


@validate_params(
    {"y_true": ["array-like"], "y_pred": ["array-like"]}, prefer_skip_nested_validation=True
)
def global_canonical_correlation(y_true, y_pred):
    """First canonical correlation of the frames of all utterances pooled together.

    Unlike the per-utterance mean (:func:`~sklearn_headmotion.canonical_correlation`),
    one linear combination of the angles must fit every utterance, and the slow
    within-utterance trends that make unrelated sentences correlate count for much
    less against the pooled variance, so the chance level is near zero.

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, n_dims)
        True and predicted trajectories, one per utterance.

    Returns
    -------
    float
        In ``[0, 1]``; 0.0 with a warning if either side is constant overall.

    Examples
    --------
    >>> import numpy as np
    >>> y = [np.arange(10.0).reshape(5, 2), np.ones((4, 2))]
    >>> global_canonical_correlation(y, y)
    1.0
    """
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    rho, missing = _cca_or_zero(concat_sequences(y_true)[0], concat_sequences(y_pred)[0])
    _warn_undefined([0] if missing else [], "The global CCA")
    return float(rho)


def _moment_statistics(a, b, context):
    """Frame count, sums and cross-products of one utterance: additive over utterances."""
    return np.concatenate(
        [[len(a)], a.sum(0), b.sum(0), (a.T @ a).ravel(), (b.T @ b).ravel(), (a.T @ b).ravel()]
    )


def _whitener(cov):
    """``cov^(-1/2)`` on the directions of non-negligible variance."""
    values, vectors = np.linalg.eigh(cov)
    keep = values > max(values.max(), 0.0) * 1e-10
    return vectors[:, keep] / np.sqrt(values[keep])


def _cca_from_moments(totals, context):
    """First canonical correlation of pooled frames from their moments, per row of sums
    (0 where undefined)."""
    d = context
    n = totals[:, :1, None]
    sum_a, sum_b = totals[:, 1 : 1 + d], totals[:, 1 + d : 1 + 2 * d]
    aa, bb, ab = (m.reshape(-1, d, d) for m in np.split(totals[:, 1 + 2 * d :], 3, axis=1))
    cov_aa = aa / n - sum_a[:, :, None] * sum_a[:, None, :] / n**2
    cov_bb = bb / n - sum_b[:, :, None] * sum_b[:, None, :] / n**2
    cov_ab = ab / n - sum_a[:, :, None] * sum_b[:, None, :] / n**2
    values_a, vectors_a = np.linalg.eigh(cov_aa)
    values_b, vectors_b = np.linalg.eigh(cov_bb)
    rho = np.zeros(len(totals))
    # Where every direction has variance, all rows at once; the others one by one.
    full = _all_directions(values_a) & _all_directions(values_b)
    if full.any():
        wa = vectors_a[full] / np.sqrt(values_a[full])[:, None, :]
        wb = vectors_b[full] / np.sqrt(values_b[full])[:, None, :]
        whitened = np.swapaxes(wa, 1, 2) @ cov_ab[full] @ wb
        rho[full] = np.linalg.svd(whitened, compute_uv=False)[:, 0]
    for row in np.flatnonzero(~full):
        wa, wb = _whitener(cov_aa[row]), _whitener(cov_bb[row])
        if wa.shape[1] and wb.shape[1]:
            rho[row] = np.linalg.svd(wa.T @ cov_ab[row] @ wb, compute_uv=False)[0]
    # LAPACK's last bits depend on where its workspace lies in memory, which differs from
    # process to process: rounded, the figure is the same in a worker and in the parent.
    return np.round(np.minimum(rho, 1.0), 12)


def _all_directions(values):
    """Rows of eigenvalues (ascending) that :func:`_whitener` keeps whole."""
    return values[:, 0] > np.maximum(values[:, -1], 0.0) * 1e-10


# How the bootstrap evaluates the global CCA from per-utterance moments.
global_canonical_correlation._pooled = lambda: _Pooled(
    _moment_statistics, _cca_from_moments, lambda y_true: y_true[0].shape[1]
)


@validate_params(
    {
        "y_true": ["array-like"],
        "y_pred": ["array-like"],
        "multioutput": [StrOptions({"raw_values", "uniform_average"})],
        "min_frames": [Interval(Integral, 2, None, closed="left")],
    },
    prefer_skip_nested_validation=True,
)
def angle_correlation(y_true, y_pred, *, multioutput="raw_values", min_frames=2):
    """Pearson correlation of each angle within utterances, averaged over utterances.

    Parameters
    ----------
    y_true, y_pred : list of array-like of shape (n_frames_i, n_dims)
        True and predicted trajectories, one per utterance.
    multioutput : {"raw_values", "uniform_average"}, default="raw_values"
        One value per angle ([pitch, yaw, roll]) or their mean.
    min_frames : int, default=2
        Utterances shorter than this are left out.

    Returns
    -------
    ndarray of shape (n_dims,) or float
        Mean correlation per angle; an utterance where an angle is constant on either
        side counts as 0 for that angle (with a warning).

    Examples
    --------
    >>> import numpy as np
    >>> y = [np.column_stack([np.arange(5.0), np.arange(5.0) ** 2])]
    >>> angle_correlation(y, [-y[0]]).tolist()
    [-1.0, -1.0]
    """
    y_true, y_pred = _paired_sequences(y_true, y_pred)
    rows, undefined = [], []
    for i, (a, b) in enumerate(zip(y_true, y_pred)):
        if len(a) < min_frames:
            continue
        ac, bc = a - a.mean(axis=0), b - b.mean(axis=0)
        denominator = np.sqrt(np.sum(ac**2, axis=0) * np.sum(bc**2, axis=0))
        defined = denominator > np.finfo(float).tiny
        if not defined.all():
            undefined.append(i)
        safe = np.where(defined, denominator, 1.0)
        rows.append(np.where(defined, np.sum(ac * bc, axis=0) / safe, 0.0))
    if not rows:
        raise ValueError(f"No utterance has at least min_frames={min_frames} frames.")
    _warn_undefined(undefined, "The per-angle correlation")
    result = np.clip(np.mean(rows, axis=0), -1.0, 1.0)
    return float(result.mean()) if multioutput == "uniform_average" else result
