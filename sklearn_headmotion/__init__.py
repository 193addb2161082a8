"""Speech-driven head motion synthesis as scikit-learn estimators.

Sequence collections are lists with one array per utterance; see the user guide for
the data model. The public API is re-exported here from private modules.
"""

from ._lazy import attach
from ._version import __version__

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        ".datasets": [
            "load_corpus",
            "make_talking_head_corpus",
        ],
        ".features": [
            "AudioFeatures",
            "ContextWindow",
            "DeltaStacker",
            "FrameWise",
            "Resampler",
        ],
        ".labelling": [
            "HeadMotionLabeller",
        ],
        ".metrics": [
            "acceleration_distance_scorer",
            "acceleration_histogram_distance",
            "amplitude_ratio",
            "amplitude_scorer",
            "angle_correlation",
            "angle_coupling_distance",
            "angle_coupling_scorer",
            "beat_alignment",
            "bootstrap_interval",
            "canonical_correlation",
            "cca_chance_level",
            "cca_scorer",
            "cross_val_predict",
            "global_canonical_correlation",
            "global_cca_scorer",
            "head_speed",
            "jerk_ratio",
            "jerk_scorer",
            "motion_diversity",
            "mse_scorer",
            "recognition_rate",
            "recognition_scorer",
            "sequence_mse",
            "speech_motion_lag",
            "speech_onsets",
            "speed_distance_scorer",
            "speed_histogram_distance",
            "speed_synchrony",
            "speed_synchrony_scorer",
            "split_half_distance",
            "standardized_mse_scorer",
            "synchrony_above_chance",
            "synchrony_scorer",
            "velocity_spectrum_distance",
            "velocity_spectrum_scorer",
        ],
        ".models": [
            "EnergyTimedRegressor",
            "MLPHeadRegressor",
            "RandomHeadRegressor",
            "TimedMotionRegressor",
            "TrajectoryHMMRegressor",
            "mlpg",
            "sample_trajectory",
        ],
        ".streaming": [
            "HeadMotionStream",
        ],
        ".utils": [
            "show_versions",
        ],
        ".systems": [
            "PRETRAINED",
            "SYSTEMS",
            "TrainedSystem",
            "load_model",
            "load_pretrained",
            "make_features",
            "make_system",
            "paper_stream_weights",
            "paper_voicing_columns",
            "train_system",
            "train_systems",
        ],
    },
    submodules=(
        "cli",
        "comparison",
        "datasets",
        "exceptions",
        "features",
        "metrics",
        "models",
        "streaming",
        "systems",
        "utils",
        "visualization",
        "labelling",
    ),
)
__all__ = [*__all__, "__version__"]
