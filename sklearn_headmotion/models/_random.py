"""Baselines that ignore the speech: random head motion and the mean pose."""

import zlib
from numbers import Integral

import numpy as np
from scipy.signal import lfilter
from sklearn.base import BaseEstimator
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted

from .._compat import StrOptions, _fit_context
from .._docstrings import Substitution
from .._sequences import (
    SequenceEstimatorMixin,
    SequenceRegressorMixin,
    concat_sequences,
    validate_fit_sequences,
    validate_sequences,
)


def learn_motion_statistics(estimator, y):
    """Set the training-motion statistics of a random baseline on ``estimator``.

    Sets ``n_outputs_``, ``mean_``, ``std_``, ``min_``, ``max_``, ``autocorrelation_``
    (per-angle lag-1 autocorrelation within utterances, in [0, 0.999]) and ``seed_``
    (drawn from ``estimator.random_state``).
    """
    frames, _ = concat_sequences(y)
    estimator.n_outputs_ = frames.shape[1]
    estimator.mean_ = frames.mean(axis=0)
    estimator.std_ = frames.std(axis=0)
    estimator.min_, estimator.max_ = frames.min(axis=0), frames.max(axis=0)
    centred = [seq - estimator.mean_ for seq in y]
    lagged = sum(np.sum(c[1:] * c[:-1], axis=0) for c in centred)
    power = sum(np.sum(c[:-1] ** 2, axis=0) for c in centred)
    with np.errstate(invalid="ignore", divide="ignore"):
        rho = np.where(power > 0, lagged / np.where(power > 0, power, 1.0), 0.0)
    estimator.autocorrelation_ = np.clip(rho, 0.0, 0.999)
    estimator.seed_ = int(check_random_state(estimator.random_state).randint(2**31 - 1))


def ar1_motion(noise, rho):
    """Unit-variance AR(1) motion per column, driven by ``noise``.

    ``x[t] = rho x[t-1] + sqrt(1 - rho^2) e[t]`` has unit variance and lag-1
    autocorrelation ``rho`` when ``e`` is standard normal; the first frame is ``e[0]``
    (the stationary distribution).

    Parameters
    ----------
    noise : ndarray of shape (n_frames, n_dims)
        Innovations ``e``.
    rho : ndarray of shape (n_dims,)
        Autocorrelation per column, in [0, 1).

    Returns
    -------
    ndarray of shape (n_frames, n_dims)
    """
    innovation = np.sqrt(1.0 - rho**2) * noise
    innovation[:1] = noise[:1]
    return np.column_stack(
        [lfilter([1.0], [1.0, -r], innovation[:, d]) for d, r in enumerate(rho)]
    ).reshape(noise.shape)


#: The parameters and returns of every ``sample`` method, for their docstrings.
SAMPLE_SECTIONS = """Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Inputs, one per utterance.
        n_samples : int, default=1
            Takes per utterance.
        random_state : int, RandomState instance or None, default=None
            Seeds the takes: the same seed gives the same takes, None new ones.

        Returns
        -------
        takes : list of ndarray of shape (n_samples, n_frames_i, n_outputs)
            The takes of every utterance."""


def check_n_samples(n_samples):
    """``n_samples`` of a ``sample`` method, checked: a positive integer."""
    if isinstance(n_samples, bool) or not isinstance(n_samples, Integral) or n_samples < 1:
        raise ValueError(f"n_samples must be a positive integer, got {n_samples!r}.")
    return int(n_samples)


class TakesMixin:
    """``predict`` as one reproducible take per utterance, ``sample`` as many.

    The class defines ``_take(x, rng)`` (one take of one validated utterance, drawn
    with the NumPy generator ``rng``) and sets ``seed_`` in ``fit``.
    """

    def predict(self, X):
        """One take per utterance, the same on every call.

        The take of an utterance depends on the fitted seed (drawn from
        ``random_state`` in ``fit``) and on its content only, so it is the same whether
        the utterance is predicted alone or in a batch. :meth:`sample` draws others.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Inputs, one per utterance.

        Returns
        -------
        list of ndarray of shape (n_frames_i, n_outputs)
            Head motion.
        """
        check_is_fitted(self)
        self._validate_params()  # a setting changed after fit (motion_scale) is checked
        sequences = validate_sequences(self, X, reset=False)
        return [
            self._take(x, np.random.default_rng([self.seed_, zlib.crc32(x.tobytes())]))
            for x in sequences
        ]

    @Substitution(sections=SAMPLE_SECTIONS)
    def sample(self, X, *, n_samples=1, random_state=None):  # noqa: D417 (shared doc)
        """Several takes of head motion for every utterance.

        {sections}
        """
        check_is_fitted(self)
        self._validate_params()
        n_samples = check_n_samples(n_samples)
        sequences = validate_sequences(self, X, reset=False)
        rng = check_random_state(random_state)
        out = []
        for x in sequences:
            seeds = rng.randint(2**31 - 1, size=n_samples)
            out.append(np.stack([self._take(x, np.random.default_rng(s)) for s in seeds]))
        return out


class MotionStatisticsMixin(TakesMixin):
    """``fit`` that learns the training motion's statistics, and takes drawn from them.

    For models whose motion is drawn from the training motion's mean, spread, range and
    lag-1 autocorrelation (:func:`learn_motion_statistics`); ``_check_features(n)``
    checks the count of input features where the model reads one of them.
    """

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y):
        """Learn the statistics of the training head motion: mean, spread, range, speed.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Inputs, one per utterance: their lengths are checked against ``y`` (and
            their count of features where the model reads one).
        y : list of array-like of shape (n_frames_i, n_outputs)
            Training head motion.

        Returns
        -------
        self : object
            The fitted model.
        """
        _, y = validate_fit_sequences(self, X, y)
        self._check_features(self.n_features_in_)
        learn_motion_statistics(self, y)
        return self

    def _check_features(self, n_features):
        """Check the count of input features (any count, unless the model reads one)."""


class RandomHeadRegressor(
    MotionStatisticsMixin, SequenceEstimatorMixin, SequenceRegressorMixin, BaseEstimator
):
    """Head motion that does not depend on the speech: the paper's random baseline.

    ``predict`` returns, for every utterance, a trajectory of ``len(X[i])`` frames; the
    content of ``X[i]`` only seeds the take (its length sets the number of frames), so
    ``X`` may be feature sequences or anything with a length per utterance. ``sample``
    draws several different takes.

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

    def _take(self, x, rng):
        if self.strategy == "mean":
            return np.tile(self.mean_, (len(x), 1))
        if self.strategy == "uniform":
            return rng.uniform(self.min_, self.max_, size=(len(x), self.n_outputs_))
        noise = rng.standard_normal((len(x), self.n_outputs_))
        return np.clip(
            self.mean_ + self.std_ * ar1_motion(noise, self.autocorrelation_), self.min_, self.max_
        )
