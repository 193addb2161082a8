"""Head-motion regressors: trajectory HMMs, the BP network, speech-timed motion, baselines."""

from ._energy_timed import EnergyTimedRegressor
from ._hmm import TrajectoryHMMRegressor
from ._loudness import loudness
from ._mlp import MLPHeadRegressor
from ._mlpg import mlpg
from ._random import RandomHeadRegressor
from ._sampling import sample_trajectory
from ._scg import SCGResult, scg_minimize
from ._timed_motion import TimedMotionRegressor

__all__ = [
    "EnergyTimedRegressor",
    "MLPHeadRegressor",
    "RandomHeadRegressor",
    "SCGResult",
    "TimedMotionRegressor",
    "TrajectoryHMMRegressor",
    "loudness",
    "mlpg",
    "sample_trajectory",
    "scg_minimize",
]
