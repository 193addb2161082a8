"""Rendering speed of the animated head against the clip's own duration.

Renders 10 s of head motion at 25 frames/s and 320x320 pixels per panel to MP4 with a
soundtrack, with the process pinned to one core: one panel (the target) and three side
by side (true, MLP, HMM, as a comparison clip shows). Prints the seconds taken and the
ratio of the clip's duration to them (above 1 is faster than real time).

Target: one panel at least as fast as real time (ratio >= 1).

Run: python benchmarks/bench_render.py   (needs the 'video' extra)
"""

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from sklearn_headmotion.visualization import render_head_motion

DURATION, FRAME_RATE, SIZE, SR = 10.0, 25, 320, 16000


def motion(seed):
    rng = np.random.default_rng(seed)
    t = np.arange(int(DURATION * FRAME_RATE)) / FRAME_RATE
    freqs = rng.uniform(0.1, 0.8, size=3)
    return np.column_stack([a * np.sin(2 * np.pi * f * t) for a, f in zip([8, 15, 5], freqs)])


def main():
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    audio = (0.1 * np.sin(2 * np.pi * 200 * np.arange(int(DURATION * SR)) / SR)).astype(np.float32)
    met = True
    with tempfile.TemporaryDirectory() as folder:
        for name, tracks in (
            ("one panel", {"true": motion(0)}),
            ("three panels", {"true": motion(0), "MLP": motion(1), "HMM": motion(2)}),
        ):
            path = Path(folder) / "clip.mp4"
            start = time.perf_counter()
            render_head_motion(tracks, path, FRAME_RATE, audio=audio, sr=SR, size=SIZE)
            seconds = time.perf_counter() - start
            ratio = DURATION / seconds
            verdict = ""
            if name == "one panel":
                met = ratio >= 1.0
                verdict = f" (target >= 1): {'met' if met else 'NOT met'}"
            print(
                f"{name:12s}: {DURATION:.0f} s clip rendered in {seconds:.2f} s, "
                f"{ratio:.2f}x real time, {path.stat().st_size / 1e6:.2f} MB{verdict}"
            )
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
