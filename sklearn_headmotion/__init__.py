"""Speech-driven head motion synthesis as scikit-learn estimators.

Sequence collections are lists with one array per utterance; see the user guide for
the data model. The public API is re-exported here from private modules.
"""

from ._version import __version__
from .datasets import load_corpus, make_talking_head_corpus
from .features import AudioFeatures, DeltaStacker, FrameWise, Resampler
from .labelling import HeadMotionLabeller
from .metrics import (
    canonical_correlation,
    cca_scorer,
    cross_val_predict,
    mse_scorer,
    recognition_rate,
    sequence_mse,
)
from .models import MLPHeadRegressor, RandomHeadRegressor, TrajectoryHMMRegressor, mlpg
from .systems import SYSTEMS, make_features, make_system

__all__ = [
    "AudioFeatures",
    "DeltaStacker",
    "FrameWise",
    "HeadMotionLabeller",
    "MLPHeadRegressor",
    "RandomHeadRegressor",
    "SYSTEMS",
    "Resampler",
    "TrajectoryHMMRegressor",
    "__version__",
    "canonical_correlation",
    "load_corpus",
    "make_features",
    "make_system",
    "make_talking_head_corpus",
    "mlpg",
    "cca_scorer",
    "cross_val_predict",
    "mse_scorer",
    "recognition_rate",
    "sequence_mse",
]
