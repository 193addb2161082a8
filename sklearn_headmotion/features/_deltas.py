"""Dynamic (delta) features appended to each sequence."""

from numbers import Integral

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted

from .._compat import Interval, _fit_context
from .._sequences import SequenceEstimatorMixin, feature_names_out, validate_sequences
from ._windows import apply_window, check_windows


class DeltaStacker(
    SequenceEstimatorMixin, TransformerMixin, BaseEstimator, auto_wrap_output_keys=None
):
    """Append delta and delta-delta features to every sequence.

    For static features ``x`` of shape (n_frames, n_features) the output is
    ``[x, W_1 x, ..., W_order x]`` of shape (n_frames, (order + 1) * n_features): all
    static columns first, then all first-order deltas, then all second-order ones, as the
    streams of an HTS observation vector. The windows are the ones maximum-likelihood
    parameter generation uses (:data:`~sklearn_headmotion.features.HTS_WINDOWS` by
    default: ``delta[t] = (x[t+1] - x[t-1]) / 2`` and
    ``delta2[t] = x[t+1] - 2 x[t] + x[t-1]``).

    Edge handling: outside the sequence its first and last frames are repeated, so the
    deltas of a constant sequence are zero everywhere, and at the first frame
    ``delta[0] = (x[1] - x[0]) / 2``.

    Parameters
    ----------
    order : int, default=2
        Number of dynamic feature blocks; 0 returns the input unchanged.
    windows : sequence of array-like, default=None
        Windows of the dynamic features of order 1, 2, ...; each of odd length, centered
        on the current frame. At least ``order`` are needed; only the first ``order`` are
        used. None uses the HTS windows, which support ``order <= 2``.

    Attributes
    ----------
    n_features_in_ : int
        Number of static features per frame.
    windows_ : tuple of ndarray
        The windows used, one per order.

    See Also
    --------
    sklearn_headmotion.features.apply_window : The window operator, edge rule included.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import DeltaStacker
    >>> X = [np.array([[0.0], [1.0], [2.0], [3.0]])]
    >>> DeltaStacker(order=2).fit_transform(X)[0]
    array([[ 0. ,  0.5,  1. ],
           [ 1. ,  1. ,  0. ],
           [ 2. ,  1. ,  0. ],
           [ 3. ,  0.5, -1. ]])
    >>> DeltaStacker().fit(X).get_feature_names_out().tolist()
    ['x0', 'x0_d1', 'x0_d2']
    """

    _parameter_constraints = {
        "order": [Interval(Integral, 0, None, closed="left")],
        "windows": ["array-like", list, tuple, None],
    }

    def __init__(self, *, order=2, windows=None):
        self.order = order
        self.windows = windows

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y=None):
        """Check the windows and record the number of static features.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Static feature sequences.
        y : None
            Ignored.

        Returns
        -------
        self : DeltaStacker
            The fitted transformer.
        """
        validate_sequences(self, X, reset=True)
        self.windows_ = check_windows(self.windows, self.order)
        return self

    def transform(self, X):
        """Append the dynamic features.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Static feature sequences.

        Returns
        -------
        list of ndarray of shape (n_frames_i, (order + 1) * n_features)
            Static and dynamic features.
        """
        check_is_fitted(self)
        return [self._stack(x) for x in validate_sequences(self, X, reset=False)]

    def _stack(self, x):
        """One validated sequence with its dynamic features appended."""
        return np.hstack([x] + [apply_window(x, w) for w in self.windows_])

    def get_feature_names_out(self, input_features=None):
        """Get the names of the output columns: ``name``, ``name_d1``, ``name_d2``, ...

        Parameters
        ----------
        input_features : array-like of str, default=None
            Names of the static features; ``x0``, ``x1``, ... by default.

        Returns
        -------
        ndarray of str
            ``(order + 1) * n_features_in_`` names.
        """
        check_is_fitted(self)
        names = feature_names_out(self, input_features)
        blocks = [names] + [
            np.array([f"{n}_d{k}" for n in names], dtype=object)
            for k in range(1, len(self.windows_) + 1)
        ]
        return np.concatenate(blocks)
