"""Type paths of model files written before the timing models had modules of their own.

Model files (``.skops`` and pickles) written by version 0.1.0.dev0 name
``sklearn_headmotion.models._timed.EnergyTimedRegressor`` and ``...TimedMotionRegressor``;
this module keeps those names importable (the trust lists accept them as aliases, see
``systems/_model_files.py``). Nothing in the package imports it.
"""

from ._energy_timed import EnergyTimedRegressor
from ._timed_motion import TimedMotionRegressor

__all__ = ["EnergyTimedRegressor", "TimedMotionRegressor"]
