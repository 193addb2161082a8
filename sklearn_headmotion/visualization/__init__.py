"""Seeing the motion: video files of an animated head with its speech."""

from ._writer import write_video

__all__ = ["write_video"]
