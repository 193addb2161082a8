"""A small sequence regressor used by the tests to exercise pipelines and searches."""

from numbers import Real

import numpy as np
from sklearn.base import BaseEstimator, _fit_context
from sklearn.linear_model import Ridge
from sklearn.utils._param_validation import Interval
from sklearn.utils.validation import check_is_fitted

from sklearn_headmotion._sequences import (
    SequenceEstimatorMixin,
    SequenceRegressorMixin,
    align_lengths,
    check_sequences,
    concat_sequences,
    split_sequences,
    validate_sequences,
)


class FrameRidgeRegressor(SequenceEstimatorMixin, SequenceRegressorMixin, BaseEstimator):
    """Ridge regression from each input frame to the target frame, over sequences."""

    _parameter_constraints = {"alpha": [Interval(Real, 0, None, closed="left")]}

    def __init__(self, alpha=1.0):
        self.alpha = alpha

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y):
        X = validate_sequences(self, X, reset=True)
        y = check_sequences(y, input_name="y")
        X, y = align_lengths(X, y)
        self.ridge_ = Ridge(alpha=self.alpha).fit(concat_sequences(X)[0], concat_sequences(y)[0])
        return self

    def predict(self, X):
        check_is_fitted(self)
        frames, lengths = concat_sequences(validate_sequences(self, X, reset=False))
        return split_sequences(np.atleast_2d(self.ridge_.predict(frames)), lengths)
