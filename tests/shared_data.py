"""The project's shared data beside the repository (absent on a user's machine).

Tests that read it are marked ``needs_real_dev`` (or check ``REAL_DEV`` themselves) and
skip cleanly where it is not there.
"""

from pathlib import Path

import pytest

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
#: Real speech with head pose: ``hdtf_clips/`` and ``cnn_anchor/``.
REAL_DEV = SHARED_DATA / "real_dev"
#: Real talking videos with their sound (some are the sources of ``REAL_DEV``'s clips).
REAL_DEV_VIDEOS = SHARED_DATA / "real_dev_videos"

needs_real_dev = pytest.mark.skipif(
    not REAL_DEV.is_dir(), reason="the real development clips are not here"
)


def assert_rebuilt_as_shipped(shipped, rebuilt, where="file"):
    """A document rebuilt from the shared data is the shipped one: equal, floats aside,
    which may differ in the last bits (other releases sum in other orders)."""
    if isinstance(shipped, dict):
        assert set(shipped) == set(rebuilt), where
        for key in shipped:
            assert_rebuilt_as_shipped(shipped[key], rebuilt[key], f"{where}.{key}")
    elif isinstance(shipped, list):
        assert len(shipped) == len(rebuilt), where
        for k, (a, b) in enumerate(zip(shipped, rebuilt)):
            assert_rebuilt_as_shipped(a, b, f"{where}[{k}]")
    elif isinstance(shipped, float):
        assert rebuilt == pytest.approx(shipped, rel=1e-6, abs=1e-9), where
    else:
        assert shipped == rebuilt, where
