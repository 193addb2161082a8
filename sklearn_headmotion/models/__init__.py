"""Head-motion regressors: trajectory HMMs, the BP network and the baselines."""

from ._hmm import TrajectoryHMMRegressor
from ._mlp import MLPHeadRegressor
from ._mlpg import mlpg
from ._random import RandomHeadRegressor
from ._sampling import sample_trajectory
from ._scg import SCGResult, scg_minimize

__all__ = [
    "sample_trajectory",
    "MLPHeadRegressor",
    "RandomHeadRegressor",
    "SCGResult",
    "TrajectoryHMMRegressor",
    "mlpg",
    "scg_minimize",
]
