"""Speech-driven head motion synthesis as scikit-learn estimators.

Sequence collections are lists with one array per utterance; see the user guide for
the data model. The public API is re-exported here from private modules.
"""

from ._version import __version__
from .datasets import load_corpus, make_talking_head_corpus
from .features import AudioFeatures, ContextWindow, DeltaStacker, FrameWise, Resampler
from .labelling import HeadMotionLabeller
from .metrics import (
    acceleration_distance_scorer,
    acceleration_histogram_distance,
    amplitude_ratio,
    amplitude_scorer,
    angle_correlation,
    bootstrap_interval,
    canonical_correlation,
    cca_chance_level,
    cca_scorer,
    cross_val_predict,
    global_canonical_correlation,
    global_cca_scorer,
    jerk_ratio,
    jerk_scorer,
    mse_scorer,
    recognition_rate,
    recognition_scorer,
    sequence_mse,
    speed_distance_scorer,
    speed_histogram_distance,
    synchrony_above_chance,
    synchrony_scorer,
)
from .models import MLPHeadRegressor, RandomHeadRegressor, TrajectoryHMMRegressor, mlpg
from .systems import (
    SYSTEMS,
    make_features,
    make_system,
    paper_stream_weights,
    paper_voicing_columns,
)

__all__ = [
    "AudioFeatures",
    "ContextWindow",
    "DeltaStacker",
    "FrameWise",
    "HeadMotionLabeller",
    "MLPHeadRegressor",
    "RandomHeadRegressor",
    "Resampler",
    "SYSTEMS",
    "TrajectoryHMMRegressor",
    "__version__",
    "acceleration_distance_scorer",
    "acceleration_histogram_distance",
    "amplitude_ratio",
    "amplitude_scorer",
    "angle_correlation",
    "bootstrap_interval",
    "canonical_correlation",
    "cca_chance_level",
    "cca_scorer",
    "cross_val_predict",
    "global_canonical_correlation",
    "global_cca_scorer",
    "jerk_ratio",
    "jerk_scorer",
    "load_corpus",
    "make_features",
    "make_system",
    "make_talking_head_corpus",
    "mlpg",
    "mse_scorer",
    "paper_stream_weights",
    "paper_voicing_columns",
    "recognition_rate",
    "recognition_scorer",
    "sequence_mse",
    "speed_distance_scorer",
    "speed_histogram_distance",
    "synchrony_above_chance",
    "synchrony_scorer",
]
