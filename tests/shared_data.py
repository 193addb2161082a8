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
