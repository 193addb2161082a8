"""A dense solve of MLPG's normal equations: the test oracle for the banded ``mlpg``."""

import numpy as np
import scipy.linalg
from scipy import sparse

from sklearn_headmotion.features import check_windows, window_matrix


def dense_mlpg(means, variances, windows=None):
    """The same normal equations solved as a dense matrix: the reference for tests and
    bench_mlpg.py (O(T^3); assembled sparsely, then ``scipy.linalg.solve``)."""
    means = np.asarray(means, dtype=np.float64)
    variances = np.asarray(variances, dtype=np.float64)
    dynamic = check_windows(windows, 2 if windows is None else len(windows))
    n_frames = len(means)
    n_dims = means.shape[1] // (len(dynamic) + 1)
    matrices = [sparse.identity(n_frames, format="csr")] + [
        window_matrix(n_frames, w) for w in dynamic
    ]
    out = np.empty((n_frames, n_dims))
    for d in range(n_dims):
        A = sparse.csr_matrix((n_frames, n_frames))
        b = np.zeros(n_frames)
        for k, W in enumerate(matrices):
            p = 1.0 / variances[:, k * n_dims + d]
            A = A + W.T @ sparse.diags(p) @ W
            b += W.T @ (p * means[:, k * n_dims + d])
        out[:, d] = scipy.linalg.solve(A.toarray(), b, assume_a="pos")
    return out


def dense_gv_mlpg(means, variances, gv_mean, gv_variance=None, gv_weight=1.0):
    """The maximum of the global-variance criterion by dense linear algebra.

    The reference for the banded solver of ``models/_global_variance.py``, by another
    route: the pencil's smallest eigenvalue ``lam_1`` from a dense eigendecomposition,
    and the secular equation ``v(c(lam)) = gv_mean - lam T / (2 kappa)`` solved by
    Brent's method on ``(-inf, lam_1)`` with dense solves (O(T^3) per evaluation).
    """
    from scipy.optimize import brentq

    means = np.asarray(means, dtype=np.float64)
    variances = np.maximum(np.asarray(variances, dtype=np.float64), 1e-8)
    n_frames, n_columns = means.shape
    n_dims = n_columns // 3
    gv_mean = np.broadcast_to(np.asarray(gv_mean, dtype=np.float64), (n_dims,))
    if gv_variance is None:
        gv_variance = gv_mean**2
    gv_variance = np.broadcast_to(np.asarray(gv_variance, dtype=np.float64), (n_dims,))
    centring = np.eye(n_frames) - 1.0 / n_frames
    out = np.empty((n_frames, n_dims))
    for d, (A, b) in enumerate(_weighted_systems(means, variances)):
        kappa = gv_weight / max(gv_variance[d], 1e-8)
        factor = np.linalg.cholesky(A)
        inverse = scipy.linalg.solve_triangular(factor, np.eye(n_frames), lower=True)
        lam_1 = 1.0 / np.linalg.eigvalsh(inverse @ centring @ inverse.T)[-1]

        def trajectory(lam, A=A, b=b):
            return np.linalg.solve(A - lam * centring, b)

        def secular(lam, kappa=kappa, mu=gv_mean[d]):
            return np.var(trajectory(lam)) - (mu - lam * n_frames / (2 * kappa))

        high = lam_1 * (1 - 1e-13)
        low = -1.0
        while secular(low) > 0:
            low *= 2
        root = brentq(secular, low, high, xtol=1e-300, rtol=1e-15, maxiter=500)
        out[:, d] = trajectory(root)
    return out


def _weighted_systems(means, variances):
    """Dense ``A`` and ``b`` of every dimension, times HTS's weight ``1 / (3 T)``."""
    means = np.asarray(means, dtype=np.float64)
    variances = np.maximum(np.asarray(variances, dtype=np.float64), 1e-8)
    n_frames, n_columns = means.shape
    n_dims = n_columns // 3
    matrices = [np.eye(n_frames)] + [
        window_matrix(n_frames, w).toarray() for w in check_windows(None, 2)
    ]
    weight = 1.0 / (3 * n_frames)
    for d in range(n_dims):
        A = np.zeros((n_frames, n_frames))
        b = np.zeros(n_frames)
        for k, W in enumerate(matrices):
            p = 1.0 / variances[:, k * n_dims + d]
            A += W.T @ (p[:, None] * W) * weight
            b += W.T @ (p * means[:, k * n_dims + d]) * weight
        yield A, b


def gv_criterion(means, variances, trajectory, gv_mean, gv_variance, gv_weight=1.0):
    """Toda and Tokuda's criterion of every dimension of ``trajectory`` (to maximize)."""
    out = []
    for d, (A, b) in enumerate(_weighted_systems(means, variances)):
        c = trajectory[:, d]
        mu = np.broadcast_to(gv_mean, (trajectory.shape[1],))[d]
        var = np.broadcast_to(gv_variance, (trajectory.shape[1],))[d]
        out.append(-0.5 * c @ A @ c + b @ c - gv_weight * (np.var(c) - mu) ** 2 / (2 * var))
    return np.array(out)
