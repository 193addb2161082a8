"""Seeing and rating the motion: figures of the results as displays, animated heads with
their speech, and a blind rating test."""

from ._displays import (
    CouplingAmplitudeDisplay,
    GroupSynchronyDisplay,
    PitchCurvesDisplay,
    ScoresDisplay,
)
from ._rating import format_rating_results, make_rating_kit, mean_opinion_scores
from ._render import head_motion_frames, mouth_opening, render_head_motion
from ._writer import write_video

__all__ = [
    "CouplingAmplitudeDisplay",
    "GroupSynchronyDisplay",
    "PitchCurvesDisplay",
    "ScoresDisplay",
    "format_rating_results",
    "head_motion_frames",
    "make_rating_kit",
    "mean_opinion_scores",
    "mouth_opening",
    "render_head_motion",
    "write_video",
]
