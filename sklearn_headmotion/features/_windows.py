"""Delta windows shared by :class:`DeltaStacker` and maximum-likelihood parameter generation.

A window ``w`` of odd length ``2L + 1`` defines the dynamic feature

    delta[t] = sum_{k=-L}^{L} w[k + L] * x[t + k],

with the sequence's edge frames repeated outside it (``x[t] = x[0]`` for ``t < 0`` and
``x[t] = x[T - 1]`` for ``t >= T``). The same convention defines the sparse matrix ``W``
with ``delta = W @ x`` that parameter generation inverts, so features computed for
training and the trajectory generated from them agree at the edges too.
"""

from numbers import Integral

import numpy as np
from scipy import sparse

from .._compat import Interval, validate_params

__all__ = ["HTS_WINDOWS", "apply_window", "check_windows", "window_matrix"]

#: The HTS delta and delta-delta windows: delta = (x[t+1] - x[t-1]) / 2,
#: delta-delta = x[t+1] - 2 x[t] + x[t-1].
HTS_WINDOWS = (
    np.array([-0.5, 0.0, 0.5]),
    np.array([1.0, -2.0, 1.0]),
)


@validate_params(
    {"windows": [list, tuple, None], "order": [Interval(Integral, 0, None, closed="left")]},
    prefer_skip_nested_validation=True,
)
def check_windows(windows, order):
    """Validate dynamic windows and return the first ``order`` of them.

    Parameters
    ----------
    windows : sequence of array-like or None
        Windows for the dynamic features of order 1, 2, ...; each 1-D, of odd length and
        finite. None means :data:`HTS_WINDOWS`.
    order : int
        Number of dynamic windows to use.

    Returns
    -------
    windows : tuple of ndarray
        ``order`` float windows.

    Examples
    --------
    >>> from sklearn_headmotion.features import HTS_WINDOWS, check_windows
    >>> check_windows(HTS_WINDOWS, 1)  # the delta window alone
    (array([-0.5,  0. ,  0.5]),)
    """
    if windows is None:
        windows = HTS_WINDOWS
    if isinstance(windows, np.ndarray) and windows.ndim == 1 and windows.dtype != object:
        windows = [windows]
    windows = list(windows)
    if order > len(windows):
        raise ValueError(
            f"order={order} needs {order} dynamic windows but {len(windows)} were given."
        )
    checked = []
    for k, w in enumerate(windows[:order]):
        w = np.asarray(w, dtype=np.float64)
        if w.ndim != 1 or len(w) % 2 != 1:
            raise ValueError(
                f"windows[{k}] must be a 1-D array of odd length (centered on the frame), "
                f"got shape {w.shape}."
            )
        if not np.all(np.isfinite(w)):
            raise ValueError(f"windows[{k}] contains NaN or infinite coefficients.")
        checked.append(w)
    return tuple(checked)


@validate_params(
    {"x": ["array-like"], "window": ["array-like"]},
    prefer_skip_nested_validation=True,
)
def apply_window(x, window):
    """Apply one window along the first axis of ``x``, repeating edge frames.

    Parameters
    ----------
    x : ndarray of shape (n_frames, ...)
        Sequence.
    window : ndarray of shape (2 * L + 1,)
        Window coefficients, centered on the current frame.

    Returns
    -------
    ndarray of the shape of ``x``
        The dynamic feature.

    Examples
    --------
    >>> import numpy as np
    >>> apply_window(np.array([0.0, 1.0, 2.0, 3.0]), np.array([-0.5, 0.0, 0.5]))
    array([0.5, 1. , 1. , 0.5])
    """
    half = len(window) // 2
    n = len(x)
    out = np.zeros(x.shape, dtype=np.result_type(x, window))
    for k, coef in enumerate(window):
        if coef == 0.0:
            continue
        index = np.clip(np.arange(n) + (k - half), 0, n - 1)
        out += coef * x[index]
    return out


@validate_params(
    {"n_frames": [Interval(Integral, 1, None, closed="left")], "window": ["array-like"]},
    prefer_skip_nested_validation=True,
)
def window_matrix(n_frames, window):
    """Sparse matrix ``W`` of shape (n_frames, n_frames) with ``W @ x == apply_window(x)``.

    Parameters
    ----------
    n_frames : int
        Sequence length.
    window : ndarray of shape (2 * L + 1,)
        Window coefficients.

    Returns
    -------
    scipy.sparse.csr_matrix
        Banded matrix (bandwidth ``L``); coefficients that fall outside the sequence are
        added to the first or last column, which repeats the edge frame.

    Examples
    --------
    >>> from sklearn_headmotion.features import HTS_WINDOWS, window_matrix
    >>> window_matrix(4, HTS_WINDOWS[1]).toarray()  # delta-delta, edges held
    array([[-1.,  1.,  0.,  0.],
           [ 1., -2.,  1.,  0.],
           [ 0.,  1., -2.,  1.],
           [ 0.,  0.,  1., -1.]])
    """
    half = len(window) // 2
    rows, cols, vals = [], [], []
    t = np.arange(n_frames)
    for k, coef in enumerate(window):
        if coef == 0.0:
            continue
        rows.append(t)
        cols.append(np.clip(t + (k - half), 0, n_frames - 1))
        vals.append(np.full(n_frames, coef))
    if not rows:
        return sparse.csr_matrix((n_frames, n_frames))
    # Duplicate (row, col) entries are summed by the constructor: that folds the edges.
    return sparse.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(n_frames, n_frames),
    )
