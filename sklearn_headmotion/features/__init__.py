"""Sequence feature transformers: dynamic features, frame-rate conversion, frame-wise wrappers."""

from ._deltas import DeltaStacker
from ._framewise import FrameWise
from ._resample import Resampler, resampled_length
from ._windows import HTS_WINDOWS, apply_window, check_windows, window_matrix

__all__ = [
    "HTS_WINDOWS",
    "DeltaStacker",
    "FrameWise",
    "Resampler",
    "apply_window",
    "check_windows",
    "resampled_length",
    "window_matrix",
]
