"""Head-motion regressors: the BP network and the baselines."""

from ._mlp import MLPHeadRegressor
from ._random import RandomHeadRegressor
from ._scg import SCGResult, scg_minimize

__all__ = ["MLPHeadRegressor", "RandomHeadRegressor", "SCGResult", "scg_minimize"]
