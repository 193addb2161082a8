"""What the optional extras install: the ``render`` extra draws heads without a tracker."""

import importlib.metadata
import os

import numpy as np
import pytest

#: The distributions of the face tracker, which only the ``video`` extra brings.
TRACKER_DISTRIBUTIONS = ("mediapipe", "opencv-python", "opencv-contrib-python", "jax", "jaxlib")


def _installed(name):
    try:
        importlib.metadata.distribution(name)
    except importlib.metadata.PackageNotFoundError:
        return False
    return True


@pytest.mark.skipif(
    not os.environ.get("HEADMOTION_RENDER_EXTRA_ONLY"),
    reason="CI runs it right after pip install -e '.[render]', before the video extra",
)
def test_the_render_extra_renders_and_installs_no_tracker(tmp_path):
    from sklearn_headmotion.visualization import render_head_motion

    assert _installed("av") and _installed("pillow")
    assert [name for name in TRACKER_DISTRIBUTIONS if _installed(name)] == []
    t = np.arange(25) / 25
    motion = np.column_stack([10 * np.sin(2 * np.pi * t), np.zeros(25), np.zeros(25)])
    n = render_head_motion({"nod": motion}, tmp_path / "nod.mp4", 25.0, size=64)
    assert n == 25 and (tmp_path / "nod.mp4").stat().st_size > 0
