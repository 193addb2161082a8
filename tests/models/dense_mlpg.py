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
