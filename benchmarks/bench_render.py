"""Rendering speed of the animated head against the clip's own duration.

Renders 10 s of head motion at 25 frames/s and 320x320 pixels per panel to MP4 with a
soundtrack, with the process pinned to one core: one panel (the target) and three side
by side (true, MLP, HMM, as a comparison clip shows). Prints the seconds taken and the
ratio of the clip's duration to them (above 1 is faster than real time).

Each time is the median of 3 renders. Target: one panel at least 3 times faster than
real time on one core.

Run: python benchmarks/bench_render.py   (needs the 'video' extra; ``--quick``: a 1 s clip)
"""

import os
import sys
import tempfile
from pathlib import Path

import numpy as np
from _bench import benchmark_parser, median_seconds, quick_note, verdict

from sklearn_headmotion.visualization import render_head_motion

DURATION, FRAME_RATE, SIZE, SR = 10.0, 25, 320, 16000


#: One panel must render this many times faster than real time.
TARGET = 3.0


def motion(seed, duration):
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FRAME_RATE)) / FRAME_RATE
    freqs = rng.uniform(0.1, 0.8, size=3)
    return np.column_stack([a * np.sin(2 * np.pi * f * t) for a, f in zip([8, 15, 5], freqs)])


def main():
    quick = benchmark_parser(__doc__).parse_args().quick
    quick_note(quick)
    duration = 1.0 if quick else DURATION
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    samples = np.arange(int(duration * SR)) / SR
    audio = (0.1 * np.sin(2 * np.pi * 200 * samples)).astype(np.float32)
    met = True
    with tempfile.TemporaryDirectory() as folder:
        for name, tracks in (
            ("one panel", {"true": motion(0, duration)}),
            ("three panels", {f"head {k}": motion(k, duration) for k in range(3)}),
        ):
            path = Path(folder) / "clip.mp4"

            def render(tracks=tracks, path=path):
                render_head_motion(
                    tracks, path, FRAME_RATE, audio=audio, sr=SR, size=SIZE, overwrite=True
                )

            seconds, _ = median_seconds(render)
            ratio = duration / seconds
            note = ""
            if name == "one panel":
                met = ratio >= TARGET
                note = f" (target >= {TARGET:g}): {verdict(met)}"
            print(
                f"{name:12s}: {duration:.0f} s clip rendered in {seconds:.2f} s (median of 3), "
                f"{ratio:.2f}x real time, {path.stat().st_size / 1e6:.2f} MB{note}"
            )
    return 0 if met or quick else 1


if __name__ == "__main__":
    sys.exit(main())
