"""The energy-timed rule: smooth random motion whose speed follows the log energy ahead.

The bar a learned system has to clear (``make_system("energy-timed")``): nothing is
learned from the speech, the loudness scales the innovations of smooth random motion.
"""

from numbers import Integral, Real

import numpy as np
from sklearn.base import BaseEstimator

from .._compat import Interval
from .._sequences import SequenceEstimatorMixin, SequenceRegressorMixin
from ._loudness import PAPER_ENERGY_COLUMN, _check_energy_column, loudness
from ._random import MotionStatisticsMixin, ar1_motion

__all__ = ["EnergyTimedRegressor"]


class EnergyTimedRegressor(
    MotionStatisticsMixin, SequenceEstimatorMixin, SequenceRegressorMixin, BaseEstimator
):
    """Smooth random motion whose speed follows the log energy 200 ms ahead: a rule.

    The bar a learned system has to clear. Each angle is the smooth random motion of
    :class:`RandomHeadRegressor` (``strategy="smooth"``: a first-order autoregressive
    process with the training mean, standard deviation and lag-1 autocorrelation),
    except that the innovation of frame ``t`` is scaled by ``exp(z[t + lead])``,
    normalised to unit mean square over the utterance, where ``z`` is the utterance's
    standardized log energy smoothed by a 50 ms Gaussian (:func:`loudness`). So the head
    moves fastest just before the voice is loudest; which way is random. Nothing is
    learned from the speech.

    Parameters
    ----------
    energy_column : int, default=12
        Column of ``X`` holding the log energy (12 for
        :func:`~sklearn_headmotion.make_features` output).
    lead : float, default=0.2
        Seconds by which the head leads the loudness.
    frame_rate : float, default=100.0
        Frames per second of ``X`` and ``y``.
    random_state : int, RandomState instance or None, default=None
        Seeds the takes (see :meth:`predict`).

    Attributes
    ----------
    mean_, std_, min_, max_, autocorrelation_ : ndarray of shape (n_outputs,)
        Statistics of the training motion, as in :class:`RandomHeadRegressor`.
    n_outputs_ : int
        Number of angles.
    seed_ : int
        Seed of the takes, drawn from ``random_state`` in ``fit``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import EnergyTimedRegressor
    >>> rng = np.random.default_rng(0)
    >>> X = [np.column_stack([rng.normal(size=300)]) for _ in range(3)]
    >>> y = [np.cumsum(rng.normal(size=(300, 3)), axis=0) for _ in range(3)]
    >>> model = EnergyTimedRegressor(energy_column=0, random_state=0).fit(X, y)
    >>> model.sample(X[:1], n_samples=2, random_state=0)[0].shape
    (2, 300, 3)
    """

    _parameter_constraints = {
        "energy_column": [Integral],
        "lead": [Interval(Real, None, None, closed="neither")],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "random_state": ["random_state"],
    }

    def __init__(
        self, *, energy_column=PAPER_ENERGY_COLUMN, lead=0.2, frame_rate=100.0, random_state=None
    ):
        self.energy_column = energy_column
        self.lead = lead
        self.frame_rate = frame_rate
        self.random_state = random_state

    def _check_features(self, n_features):
        _check_energy_column(self, n_features)

    def _take(self, x, rng):
        gain = np.exp(
            loudness(x, column=self.energy_column, frame_rate=self.frame_rate, lead=self.lead)
        )
        gain /= np.sqrt(np.mean(gain**2))
        noise = rng.standard_normal((len(x), self.n_outputs_)) * gain[:, None]
        motion = ar1_motion(noise, self.autocorrelation_)
        return np.clip(self.mean_ + self.std_ * motion, self.min_, self.max_)
