"""Maximum-likelihood parameter generation (Tokuda et al. 2000) with a banded solver.

Given, for every frame ``t`` and window ``k`` (static, delta, delta-delta, ...), a mean
``mu_k[t]`` and a variance ``var_k[t]`` of the dynamic feature ``(W_k c)[t]``, the most
likely static trajectory ``c`` maximizes

    sum_k sum_t log N((W_k c)[t]; mu_k[t], var_k[t]),

i.e. solves the normal equations ``(sum_k W_k' P_k W_k) c = sum_k W_k' P_k mu_k`` with
``P_k = diag(1 / var_k)``. ``W_0`` is the identity and ``W_k`` the window matrices of
:func:`sklearn_headmotion.features.window_matrix` (edge frames repeated, as
:class:`~sklearn_headmotion.DeltaStacker` computes the features). The matrix is
symmetric positive definite and banded (half-bandwidth ``2 L`` for windows of half-width
``L``), so a banded Cholesky solve takes O(T) time and memory.
"""

from numbers import Integral, Real

import numpy as np
from scipy.linalg import solveh_banded

from .._compat import Interval, validate_params
from ..features._windows import check_windows
from ._global_variance import generate_with_global_variance

__all__ = ["mlpg"]


def _rows_near_edges(n_frames, half):
    return sorted(set(range(min(half, n_frames))) | set(range(max(n_frames - half, 0), n_frames)))


def _add_window(bands, rhs, precision, weighted_mean, window):
    """Add ``W' P W`` (upper bands) and ``W' P mu`` of one window, for all dimensions.

    Interior frames (whose window lies inside the sequence) are added with slice
    operations; the few frames near the edges, where taps are clipped to the first or
    last frame, with an explicit loop.
    """
    n_frames = precision.shape[0]
    half = len(window) // 2
    upper = bands.shape[0] - 1
    taps = [(a, w) for a, w in enumerate(window) if w != 0.0]
    n_interior = max(n_frames - 2 * half, 0)
    if n_interior:
        p = precision[half : n_frames - half]
        pm = weighted_mean[half : n_frames - half]
        scratch = np.empty(n_interior)
        for a, wa in taps:
            target = rhs[a : a + n_interior]
            target += np.multiply(pm, wa, out=scratch)
            for b, wb in taps:
                if b < a:
                    continue
                # Row t adds p[t] w_a w_b to A[t + a - L, t + b - L], stored in
                # bands[upper - (b - a), t + b - L] (scipy's upper banded layout).
                target = bands[upper - (b - a), b : b + n_interior]
                target += np.multiply(p, wa * wb, out=scratch)
    for t in _rows_near_edges(n_frames, half):
        row = {}
        for a, wa in taps:
            column = min(max(t + a - half, 0), n_frames - 1)
            row[column] = row.get(column, 0.0) + wa
        for i, vi in row.items():
            rhs[i] += vi * weighted_mean[t]
            for j, vj in row.items():
                if j >= i:
                    bands[upper - (j - i), j] += vi * vj * precision[t]


def _normal_equations(means, variances, windows, variance_floor):
    """Banded ``W' P W`` (scipy's upper layout) and ``W' P mu`` of every dimension."""
    means = np.asarray(means, dtype=np.float64)
    variances = np.asarray(variances, dtype=np.float64)
    if means.ndim != 2 or means.shape != variances.shape:
        raise ValueError(
            f"means and variances must be 2-D arrays of one shape, got {means.shape} and "
            f"{variances.shape}."
        )
    if not (np.all(np.isfinite(means)) and np.all(np.isfinite(variances))):
        raise ValueError("means and variances must be finite.")
    if np.any(variances < 0):
        raise ValueError("variances must be non-negative.")
    n_frames, n_columns = means.shape
    if windows is None:
        if n_columns % 3:
            raise ValueError(
                f"With the default static, delta and delta-delta windows the number of "
                f"columns must be a multiple of 3, got {n_columns}."
            )
        dynamic = check_windows(None, 2)
    else:
        dynamic = check_windows(windows, len(windows))
    n_windows = len(dynamic) + 1
    if n_columns % n_windows:
        raise ValueError(
            f"{n_columns} columns do not split into {n_windows} blocks (static and "
            f"{len(dynamic)} dynamic windows)."
        )
    n_dims = n_columns // n_windows
    all_windows = (np.array([1.0]),) + dynamic
    upper = 2 * max(len(w) // 2 for w in all_windows)
    # One contiguous row per column: the loops below stream through memory.
    precision = np.ascontiguousarray((1.0 / np.maximum(variances, variance_floor)).T)
    weighted_mean = precision * means.T
    bands = np.zeros((n_dims, upper + 1, n_frames))
    rhs = np.zeros((n_dims, n_frames))
    for d in range(n_dims):
        for k, window in enumerate(all_windows):
            column = k * n_dims + d
            _add_window(bands[d], rhs[d], precision[column], weighted_mean[column], window)
    return bands, rhs, n_windows


def _solve(bands, rhs):
    return solveh_banded(bands, rhs, lower=False, check_finite=False)


@validate_params(
    {
        "means": ["array-like"],
        "variances": ["array-like"],
        "windows": [list, tuple, None],
        "variance_floor": [Interval(Real, 0, None, closed="neither")],
        "gv_mean": ["array-like", None],
        "gv_variance": ["array-like", None],
        "gv_weight": [Interval(Real, 0, None, closed="left")],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "tol": [Interval(Real, 0, None, closed="left")],
    },
    prefer_skip_nested_validation=True,
)
def mlpg(
    means,
    variances,
    windows=None,
    *,
    variance_floor=1e-8,
    gv_mean=None,
    gv_variance=None,
    gv_weight=1.0,
    max_iter=100,
    tol=1e-7,
):
    """Most likely smooth trajectory given per-frame statistics of its dynamic features.

    Without ``gv_mean`` this is plain maximum-likelihood parameter generation: the
    trajectory ``c`` that maximizes ``sum_k log N(W_k c; mu_k, var_k)`` (see the module
    docstring), one banded solve. Its variance within the utterance is too small, since
    the means average over everything the statistics could not tell apart.

    With ``gv_mean`` (and ``gv_variance``), parameter generation considering the global
    variance (Toda & Tokuda 2007), as HTS does: for every dimension it maximizes::

        w * sum_k log N(W_k c; mu_k, var_k) + gv_weight * log N(v(c); gv_mean, gv_variance)

    where ``v(c) = mean_t (c_t - mean(c))^2`` is the variance of the trajectory within
    the utterance, ``gv_mean`` and ``gv_variance`` are the mean and variance of that
    within-utterance variance over the training utterances, and ``w = 1 / (n_windows *
    n_frames)`` (HTS's normalization, which makes the two terms comparable whatever the
    length). The maximum is found exactly, not by ascent steps: at a stationary point
    ``(W'PW - lam J) c = W'P mu`` for one scalar ``lam`` per dimension (``J`` centres),
    and the unique ``lam`` that also matches the variance is found by Lanczos in the
    Krylov space of the plain trajectory, then ``c`` by one banded solve; O(T) time (see
    ``models/_global_variance.py``; HTS instead takes a fixed number of gradient steps,
    which stops short of the maximum). A trajectory that MLPG returns constant stays
    constant (the GV term has no direction to push it in).

    Parameters
    ----------
    means : array-like of shape (n_frames, (n_windows + 1) * n_dims)
        Means of the static features followed by those of each dynamic window, in the
        column layout of :class:`~sklearn_headmotion.DeltaStacker` (all static
        dimensions, then all first-order deltas, ...).
    variances : array-like of the shape of ``means``
        Variances; values below ``variance_floor`` are raised to it.
    windows : sequence of array-like, default=None
        Dynamic windows; None uses the HTS delta and delta-delta windows. Their number
        is deduced from the number of columns.
    variance_floor : float, default=1e-8
        Smallest variance used (keeps the precisions finite); also floors
        ``gv_variance``.
    gv_mean : array-like of shape (n_dims,), default=None
        Mean within-utterance variance of each static dimension; None generates without
        global variance.
    gv_variance : array-like of shape (n_dims,), default=None
        Variance of the within-utterance variance; None uses ``gv_mean ** 2`` (a
        coefficient of variation of 1).
    gv_weight : float, default=1.0
        Weight of the global-variance log-likelihood; 0 gives plain MLPG.
    max_iter : int, default=100
        Largest number of Lanczos steps of the global-variance search (about 30 on the
        HMMs' statistics); a dimension that has not converged keeps its plain trajectory,
        with a ``ConvergenceWarning``.
    tol : float, default=1e-7
        Stop when the multiplier changes by at most ``tol`` (relative) between two
        solutions of the reduced problem; the trajectory is then within about 1e-8 of
        the exact maximum.

    Returns
    -------
    ndarray of shape (n_frames, n_dims)
        The static trajectory.

    Notes
    -----
    Edge frames: the windows repeat the first and last frames, exactly as the dynamic
    features were computed, so the solution at the ends is the maximum-likelihood one
    under that model (no zero padding pulling the trajectory towards 0).

    References
    ----------
    .. [1] K. Tokuda, T. Yoshimura, T. Masuko, T. Kobayashi and T. Kitamura, "Speech
           parameter generation algorithms for HMM-based speech synthesis", ICASSP 2000.

    Examples
    --------
    >>> import numpy as np
    >>> means = np.zeros((5, 3))
    >>> means[:, 0] = 2.0  # static mean 2, deltas 0
    >>> mlpg(means, np.ones((5, 3))).ravel()
    array([2., 2., 2., 2., 2.])
    >>> rng = np.random.default_rng(0)
    >>> means = np.column_stack([rng.normal(size=200), np.zeros(200), np.zeros(200)])
    >>> plain = mlpg(means, np.ones((200, 3)))
    >>> gv = mlpg(means, np.ones((200, 3)), gv_mean=[2.0], gv_weight=100.0)
    >>> bool(plain.var() < 1.0), round(float(gv.var()), 1)
    (True, 2.0)
    """
    bands, rhs, n_windows = _normal_equations(means, variances, windows, variance_floor)
    n_dims, _, n_frames = bands.shape
    if gv_mean is None or gv_weight == 0 or n_frames < 2:
        out = np.empty((n_dims, n_frames))
        for d in range(n_dims):
            out[d] = _solve(bands[d], rhs[d])
        return out.T
    gv_mean = np.broadcast_to(np.asarray(gv_mean, dtype=np.float64), (n_dims,))
    if gv_variance is None:
        gv_variance = gv_mean**2
    gv_variance = np.broadcast_to(np.asarray(gv_variance, dtype=np.float64), (n_dims,))
    if not (np.all(np.isfinite(gv_mean)) and np.all(np.isfinite(gv_variance))):
        raise ValueError("gv_mean and gv_variance must be finite.")
    if np.any(gv_mean < 0) or np.any(gv_variance < 0):
        raise ValueError("gv_mean and gv_variance must be non-negative.")
    weight = 1.0 / (n_windows * n_frames)
    out, kept = generate_with_global_variance(
        bands * weight,
        rhs * weight,
        gv_mean,
        gv_weight / np.maximum(gv_variance, variance_floor),
        max_iter=max_iter,
        tol=tol,
    )
    for d in np.flatnonzero(kept):  # the plain trajectory, as without global variance
        out[d] = _solve(bands[d], rhs[d])
    return out.T


def global_variance_statistics(sequences):
    """Mean and variance over utterances of each dimension's within-utterance variance.

    The Gaussian model of the global variance that :func:`mlpg` uses: ``gv_mean`` and
    ``gv_variance`` from the training trajectories.

    Parameters
    ----------
    sequences : list of ndarray of shape (n_frames_i, n_dims)
        Training trajectories (utterances of fewer than two frames are left out).

    Returns
    -------
    gv_mean, gv_variance : ndarray of shape (n_dims,)
        With a single usable utterance the variance is ``gv_mean ** 2``.
    """
    variances = np.array([s.var(axis=0) for s in sequences if len(s) >= 2])
    if len(variances) == 0:
        raise ValueError("Global-variance statistics need an utterance of at least 2 frames.")
    gv_mean = variances.mean(axis=0)
    gv_variance = variances.var(axis=0) if len(variances) > 1 else gv_mean**2
    return gv_mean, gv_variance


#: The ways a generated trajectory can be given the training utterances' variance.
GLOBAL_VARIANCE_METHODS = ("generation", "scaling")

#: Shared docstring of the ``global_variance`` and ``gv_weight`` parameters.
GLOBAL_VARIANCE_DOC = """global_variance : {None, "generation", "scaling"}, default=None
        How the generated trajectory gets the within-utterance variance of the training
        utterances, which plain parameter generation loses (its means average over
        everything the model cannot tell apart). ``"generation"``: parameter generation
        considering the global variance (Toda & Tokuda 2007, as HTS;
        :func:`~sklearn_headmotion.mlpg` with ``gv_mean``), which adds variance where
        the trajectory model's statistics cost least. ``"scaling"``: the plain
        trajectory is scaled about its mean to the global-variance mean, per angle
        (variance scaling, Silén et al. 2012), which keeps its shape. None: neither.
    gv_weight : float, default=1.0
        Weight of the global-variance term with ``global_variance="generation"``."""


def generate_trajectory(
    means, variances, *, global_variance=None, gv_mean=None, gv_variance=None, gv_weight=1.0
):
    """Parameter generation with the global-variance treatment of an estimator.

    Parameters
    ----------
    means, variances : ndarray of shape (n_frames, 3 * n_dims)
        Statistics of the static, delta and delta-delta features (see :func:`mlpg`).
    global_variance : {None, "generation", "scaling"}, default=None
        See the estimators' parameter of that name.
    gv_mean, gv_variance : ndarray of shape (n_dims,), default=None
        From :func:`global_variance_statistics`.
    gv_weight : float, default=1.0
        Weight of the global-variance term (``"generation"``).

    Returns
    -------
    ndarray of shape (n_frames, n_dims)
        The trajectory.

    References
    ----------
    .. [1] K. Tokuda, T. Yoshimura, T. Masuko, T. Kobayashi and T. Kitamura, "Speech
           parameter generation algorithms for HMM-based speech synthesis", ICASSP 2000.
    .. [2] T. Toda and K. Tokuda, "A speech parameter generation algorithm considering
           global variance for HMM-based speech synthesis", IEICE Trans. Inf. & Syst.
           E90-D(5), 2007.

    """
    if global_variance == "generation":
        return mlpg(
            means, variances, gv_mean=gv_mean, gv_variance=gv_variance, gv_weight=gv_weight
        )
    trajectory = mlpg(means, variances)
    if global_variance == "scaling":
        centre = trajectory.mean(axis=0)
        spread = trajectory.var(axis=0)
        moving = spread > 1e-20 * np.maximum(1.0, centre**2)
        gain = np.sqrt(gv_mean / np.where(moving, spread, 1.0))
        trajectory = centre + (trajectory - centre) * np.where(moving, gain, 1.0)
    return trajectory
