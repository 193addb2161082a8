"""Measure what the video tracker does to head motion, and write the effect shipped.

Reads the face videos with reference head angles (``../shared/data/video_pose_ref``:
MEAD clips whose angles a 3D morphable-model fit found in every frame), tracks each with
the package's own tracker, and fits :func:`~sklearn_headmotion.metrics.fit_tracker_effect`
on the tracked angles against the reference ones; writes it, with every truth-free
figure through the tracker over the same from the reference angles, to
``sklearn_headmotion/metrics/data/tracker_effect.json``. Nothing per frame is written.

Needs the ``video`` extra. Run:
``python scripts/build_tracker_effect.py [VIDEO_POSE_REF_FOLDER]``
"""

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TARGET = ROOT / "sklearn_headmotion" / "metrics" / "data" / "tracker_effect.json"
SHARED = ROOT.parent / "shared" / "data"
FRAME_RATE = 25.0


def tracked_and_reference(folder):
    """Each clip's tracked angles, reference angles and speaker (the name's first part)."""
    from sklearn_headmotion.datasets import read_pose, read_video

    tracked, reference, speakers = [], [], []
    for video in sorted(Path(folder).glob("*.mp4")):
        found = read_video(video, with_audio=False)
        if abs(found.frame_rate - FRAME_RATE) > 1e-3:
            raise ValueError(f"{video}: {found.frame_rate} frames/s, not {FRAME_RATE}.")
        tracked.append(np.asarray(found.head))
        reference.append(read_pose(video.with_suffix(".csv")).angles)
        speakers.append(video.stem.split("_")[0])
    return tracked, reference, speakers


def build(folder):
    """The effect and the measured figures, as a JSON-ready dict."""
    from sklearn_headmotion.metrics import fit_tracker_effect
    from sklearn_headmotion.metrics._tracker_effect import figures_through_tracker

    tracked, reference, speakers = tracked_and_reference(folder)
    source = (
        f"{len(tracked)} front-facing MEAD clips of {len(set(speakers))} speakers (256x256, "
        "25 frames/s) tracked by the package's tracker, against the head angles a 3D "
        "morphable-model fit (Deep3DFaceRecon) found in every frame; "
        "scripts/build_tracker_effect.py"
    )
    effect = fit_tracker_effect(tracked, reference, frame_rate=FRAME_RATE, source=source)
    document = {k: (np.round(v, 10).tolist() if isinstance(v, np.ndarray) else v)
                for k, v in effect.items()}  # fmt: skip
    document["figures"] = {
        name: {k: round(v, 10) for k, v in values.items()}
        for name, values in figures_through_tracker(
            tracked, reference, frame_rate=FRAME_RATE
        ).items()
    }
    return document


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else SHARED / "video_pose_ref"
    document = build(folder)
    TARGET.write_text(json.dumps(document, indent=1) + "\n")
    print(f"wrote {TARGET}")
    for key in ("gain", "noise_std", "noise_correlation"):
        print(f"  {key}: {document[key]}")
    for name, values in document["figures"].items():
        print(f"  {name}: tracked / reference = {values['ratio']:.3f}")


if __name__ == "__main__":
    main()
