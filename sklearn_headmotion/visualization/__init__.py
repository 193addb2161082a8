"""Seeing the motion: animated heads with their speech, as MP4 or GIF."""

from ._render import head_motion_frames, render_head_motion
from ._writer import write_video

__all__ = ["head_motion_frames", "render_head_motion", "write_video"]
