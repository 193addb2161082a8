"""Sequence feature transformers: speech front end, deltas, context, frame rates, wrappers."""

from ._audio import AudioFeatures, n_feature_frames
from ._audio_files import read_audio
from ._cache import cached_features
from ._context import ContextWindow
from ._deltas import DeltaStacker
from ._framewise import FrameWise
from ._resample import Resampler, resampled_length
from ._windows import HTS_WINDOWS, apply_window, check_windows, window_matrix

__all__ = [
    "HTS_WINDOWS",
    "AudioFeatures",
    "ContextWindow",
    "DeltaStacker",
    "FrameWise",
    "Resampler",
    "apply_window",
    "cached_features",
    "check_windows",
    "n_feature_frames",
    "read_audio",
    "resampled_length",
    "window_matrix",
]
