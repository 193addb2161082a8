"""Neighboring frames stacked beside each frame: context for frame-wise models."""

from numbers import Integral

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted

from .._compat import Interval, _fit_context
from .._sequences import (
    SequenceEstimatorMixin,
    check_output_size,
    feature_names_out,
    validate_sequences,
)


class ContextWindow(
    SequenceEstimatorMixin, TransformerMixin, BaseEstimator, auto_wrap_output_keys=None
):
    """Stack the features of neighboring frames beside every frame.

    Frame ``t`` of the output holds the input frames ``t + k * step`` for ``k = -width
    .. width``, earliest first: ``(2 * width + 1) * n_features`` columns. A frame-wise
    model (such as :class:`~sklearn_headmotion.MLPHeadRegressor`) then sees the speech
    around each frame, e.g. the accent that a nod anticipates. Outside the sequence its
    first and last frames are repeated, as :class:`DeltaStacker` does.

    Parameters
    ----------
    width : int, default=5
        Number of context frames on each side.
    step : int, default=5
        Distance in frames between stacked frames; at 100 frames/s the defaults see
        250 ms either side.

    Attributes
    ----------
    n_features_in_ : int
        Number of features per input frame.
    offsets_ : ndarray of int
        Frame offsets of the stacked blocks, in column order.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import ContextWindow
    >>> X = [np.arange(4.0)[:, None]]
    >>> ContextWindow(width=1, step=1).fit_transform(X)[0]
    array([[0., 0., 1.],
           [0., 1., 2.],
           [1., 2., 3.],
           [2., 3., 3.]])
    """

    _parameter_constraints = {
        "width": [Interval(Integral, 0, None, closed="left")],
        "step": [Interval(Integral, 1, None, closed="left")],
    }

    def __init__(self, *, width=5, step=5):
        self.width = width
        self.step = step

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y=None):
        """Record the number of features.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Feature sequences.
        y : None
            Ignored.

        Returns
        -------
        self : ContextWindow
            The fitted transformer.
        """
        validate_sequences(self, X, reset=True)
        self.offsets_ = np.arange(-self.width, self.width + 1) * self.step
        return self

    def transform(self, X):
        """Stack every frame with its neighbors.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Feature sequences.

        Returns
        -------
        list of ndarray of shape (n_frames_i, (2 * width + 1) * n_features)
            Stacked features.
        """
        check_is_fitted(self)
        out = []
        for i, x in enumerate(validate_sequences(self, X, reset=False)):
            n_out = x.size * len(self.offsets_)
            check_output_size(x.size, n_out, f"X[{i}]", f"width={self.width}, step={self.step}")
            out.append(self._stack(x))
        return out

    def _stack(self, x):
        """One validated sequence with its neighbors stacked beside each frame."""
        frames = np.arange(len(x))
        index = np.clip(frames[:, None] + self.offsets_[None, :], 0, len(x) - 1)
        return x[index].reshape(len(x), -1)

    def get_feature_names_out(self, input_features=None):
        """Get the names of the output columns: ``name@-10``, ..., ``name@+0``, ..., ``name@+10``.

        Parameters
        ----------
        input_features : array-like of str, default=None
            Names of the input features; ``x0``, ``x1``, ... by default.

        Returns
        -------
        ndarray of str
            ``(2 * width + 1) * n_features_in_`` names.
        """
        check_is_fitted(self)
        names = feature_names_out(self, input_features)
        return np.array([f"{n}@{o:+d}" for o in self.offsets_ for n in names], dtype=object)
