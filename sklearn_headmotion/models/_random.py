"""Baselines that ignore the speech: random head motion and the mean pose."""

import zlib

import numpy as np
from scipy.signal import lfilter
from sklearn.base import BaseEstimator
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted

from .._compat import StrOptions, _fit_context
from .._sequences import (
    SequenceEstimatorMixin,
    SequenceRegressorMixin,
    concat_sequences,
    validate_fit_sequences,
    validate_sequences,
)


class RandomHeadRegressor(SequenceEstimatorMixin, SequenceRegressorMixin, BaseEstimator):
    """Head motion that does not depend on the speech: the paper's random baseline.

    ``predict`` returns, for every utterance, a trajectory of ``len(X[i])`` frames; the
    content of ``X[i]`` is ignored (only its length is used), so ``X`` may be feature
    sequences or anything with a length per utterance.

    Parameters
    ----------
    strategy : {"smooth", "uniform", "mean"}, default="smooth"
        ``"uniform"``: every frame and angle drawn independently and uniformly within
        the angle's training range (the paper's "random head motion within the range
        seen in training"). ``"smooth"``: random trajectories with the statistics of
        the training data: each angle is a first-order autoregressive process (per-angle
        lag-1 autocorrelation, mean and standard deviation of the training frames),
        clipped to the training range, so its frame-to-frame speed distribution matches
        too. ``"mean"``: the constant mean pose of the training frames.
    random_state : int, RandomState instance or None, default=None
        Seeds the random trajectories. ``fit`` draws a seed from it; the trajectory of an
        utterance is then a function of that seed and the utterance's content, so it is
        the same whether the utterance is predicted alone or in a batch, and the same
        on every call.

    Attributes
    ----------
    mean_ : ndarray of shape (n_outputs,)
        Mean pose of the training frames.
    std_ : ndarray of shape (n_outputs,)
        Standard deviation per angle.
    min_, max_ : ndarray of shape (n_outputs,)
        Training range per angle.
    autocorrelation_ : ndarray of shape (n_outputs,)
        Lag-1 autocorrelation per angle, within utterances.
    n_outputs_ : int
        Number of angles.
    seed_ : int
        Seed of the trajectories, drawn from ``random_state`` in ``fit``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import RandomHeadRegressor
    >>> y = [np.cumsum(np.ones((50, 3)), axis=0)]
    >>> model = RandomHeadRegressor(strategy="mean").fit([np.zeros((50, 2))], y)
    >>> model.predict([np.zeros((4, 2))])[0][0]
    array([25.5, 25.5, 25.5])
    """

    _parameter_constraints = {
        "strategy": [StrOptions({"smooth", "uniform", "mean"})],
        "random_state": ["random_state"],
    }

    def __init__(self, *, strategy="smooth", random_state=None):
        self.strategy = strategy
        self.random_state = random_state

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y):
        """Learn the statistics of the training head motion.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Inputs; only their lengths are checked against ``y``.
        y : list of array-like of shape (n_frames_i, n_outputs)
            Training head motion.

        Returns
        -------
        self : RandomHeadRegressor
            The fitted baseline.
        """
        _, y = validate_fit_sequences(self, X, y)
        frames, _ = concat_sequences(y)
        self.n_outputs_ = frames.shape[1]
        self.mean_ = frames.mean(axis=0)
        self.std_ = frames.std(axis=0)
        self.min_, self.max_ = frames.min(axis=0), frames.max(axis=0)
        self.autocorrelation_ = self._lag1_autocorrelation(y)
        self.seed_ = int(check_random_state(self.random_state).randint(2**31 - 1))
        return self

    def _lag1_autocorrelation(self, y):
        centred = [seq - self.mean_ for seq in y]
        lagged = sum(np.sum(c[1:] * c[:-1], axis=0) for c in centred)
        power = sum(np.sum(c[:-1] ** 2, axis=0) for c in centred)
        with np.errstate(invalid="ignore", divide="ignore"):
            rho = np.where(power > 0, lagged / np.where(power > 0, power, 1.0), 0.0)
        return np.clip(rho, 0.0, 0.999)

    def predict(self, X):
        """Random (or constant) head motion of the length of every utterance.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Inputs; only their lengths are used.

        Returns
        -------
        list of ndarray of shape (n_frames_i, n_outputs)
            Trajectories.
        """
        check_is_fitted(self)
        sequences = validate_sequences(self, X, reset=False)
        if self.strategy == "mean":
            return [np.tile(self.mean_, (len(x), 1)) for x in sequences]
        out = []
        for x in sequences:
            rng = np.random.default_rng([self.seed_, zlib.crc32(x.tobytes())])
            if self.strategy == "uniform":
                out.append(rng.uniform(self.min_, self.max_, size=(len(x), self.n_outputs_)))
            else:
                out.append(self._smooth_trajectory(len(x), rng))
        return out

    def _smooth_trajectory(self, n_frames, rng):
        rho = self.autocorrelation_
        # AR(1): x[t] = rho x[t-1] + sqrt(1 - rho^2) e[t] has unit variance and lag-1
        # autocorrelation rho; the first frame is drawn from the stationary distribution.
        noise = rng.standard_normal((n_frames, self.n_outputs_))
        out = np.empty_like(noise)
        for d in range(self.n_outputs_):
            innovation = np.sqrt(1.0 - rho[d] ** 2) * noise[:, d]
            innovation[0] = noise[0, d]
            out[:, d] = lfilter([1.0], [1.0, -rho[d]], innovation)
        return np.clip(self.mean_ + self.std_ * out, self.min_, self.max_)
