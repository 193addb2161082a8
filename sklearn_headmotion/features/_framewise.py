"""Frame-level scikit-learn transformers applied to sequence collections."""

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin, clone
from sklearn.utils.validation import check_is_fitted

from .._compat import HasMethods, _fit_context, available_if
from .._sequences import (
    SequenceEstimatorMixin,
    check_sequences,
    concat_sequences,
    split_sequences,
    validate_sequences,
)


def _estimator_has(attr):
    def check(self):
        # Fitted: ask the fitted clone; unfitted: ask the template.
        return hasattr(getattr(self, "estimator_", self.estimator), attr)

    return check


class FrameWise(
    SequenceEstimatorMixin, TransformerMixin, BaseEstimator, auto_wrap_output_keys=None
):
    """Apply a frame-level transformer to every sequence of a collection.

    The wrapped transformer is fitted once on all frames of all sequences (each frame is
    one row), then applied to each sequence; the frame structure is kept. This is how a
    :class:`~sklearn.preprocessing.StandardScaler` or :class:`~sklearn.decomposition.PCA`
    enters a sequence pipeline, with its parameters searchable as
    ``framewise__estimator__<name>``.

    Parameters
    ----------
    estimator : transformer
        Any scikit-learn transformer working on 2-D arrays; it is cloned in ``fit``.

    Attributes
    ----------
    estimator_ : transformer
        The fitted clone.
    n_features_in_ : int
        Number of features per frame.
    n_features_out_ : int
        Number of features per transformed frame.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.preprocessing import StandardScaler
    >>> from sklearn_headmotion import FrameWise
    >>> X = [np.array([[0.0], [2.0]]), np.array([[4.0], [6.0], [8.0]])]
    >>> [x.ravel().round(2) for x in FrameWise(StandardScaler()).fit_transform(X)]
    [array([-1.41, -0.71]), array([0.  , 0.71, 1.41])]
    """

    _parameter_constraints = {"estimator": [HasMethods(["fit", "transform"])]}

    def __init__(self, estimator):
        self.estimator = estimator

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y=None):
        """Fit the wrapped transformer on all frames.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Sequences.
        y : None
            Ignored.

        Returns
        -------
        self : FrameWise
            The fitted wrapper.
        """
        frames, _ = concat_sequences(validate_sequences(self, X, reset=True))
        self.estimator_ = clone(self.estimator).fit(frames)
        self.n_features_out_ = np.asarray(self.estimator_.transform(frames[:1])).shape[1]
        return self

    def transform(self, X):
        """Transform every frame of every sequence.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Sequences.

        Returns
        -------
        list of ndarray of shape (n_frames_i, n_features_out)
            Transformed sequences.
        """
        return self._apply("transform", X)

    @available_if(_estimator_has("inverse_transform"))
    def inverse_transform(self, X):
        """Undo the transformation of every sequence (where the transformer can).

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features_out)
            Transformed sequences.

        Returns
        -------
        list of ndarray of shape (n_frames_i, n_features)
            Sequences in the original feature space.
        """
        check_is_fitted(self)
        X = check_sequences(
            X, n_features=self.n_features_out_, reference="the output of transform"
        )
        return self._apply("inverse_transform", X)

    def _apply(self, method, X):
        check_is_fitted(self)
        if method == "transform":
            X = validate_sequences(self, X, reset=False)
        frames, lengths = concat_sequences(X)
        return split_sequences(getattr(self.estimator_, method)(frames), lengths)

    @available_if(_estimator_has("get_feature_names_out"))
    def get_feature_names_out(self, input_features=None):
        """Get the output feature names of the wrapped transformer.

        Parameters
        ----------
        input_features : array-like of str, default=None
            Input feature names.

        Returns
        -------
        ndarray of str
            Output feature names.
        """
        check_is_fitted(self)
        return self.estimator_.get_feature_names_out(input_features)
