"""Sequence feature transformers: speech front end, deltas, context, frame rates, wrappers;
the speech's energy under motion frames."""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._audio": [
            "AudioFeatures",
            "n_feature_frames",
        ],
        "._audio_files": [
            "read_audio",
        ],
        "._cache": [
            "cached_features",
        ],
        "._context": [
            "ContextWindow",
        ],
        "._energy": [
            "frame_energy_db",
            "speech_energy",
        ],
        "._deltas": [
            "DeltaStacker",
        ],
        "._framewise": [
            "FrameWise",
        ],
        "._resample": [
            "Resampler",
            "resampled_length",
        ],
        "._windows": [
            "HTS_WINDOWS",
            "apply_window",
            "check_windows",
            "window_matrix",
        ],
    },
)
