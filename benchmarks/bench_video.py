"""Head angles from video against a 3D morphable-model fit, and the tracker's speed.

For each clip of ../shared/data/video_pose_ref (24 MEAD clips, 256x256, 25 fps, with the
per-frame rotation a 3D morphable-model fit found; see its README), read_video's angles
and the reference are centered on their clip means, and the Pearson correlation is taken
per angle; the mean over clips is printed with a bootstrap interval over clips. The time
base is checked by the lag (frames) that maximizes the cross-correlation of each clip's
centered yaw+pitch+roll, within +-3 frames. Speed: frames tracked per second with the
process pinned to one core (decoding, face mesh, rigid fit), against the videos' own 25
frames per second; each clip is read 3 times and its median time counted.

Targets: mean correlation >= 0.8 for yaw and roll, >= 0.7 for pitch; best lag within +-1
frame on every clip; extraction >= 2x real time on one core.

Run: python benchmarks/bench_video.py   (needs the 'video' extra and ../shared;
``--quick``: 2 clips)
"""

import os
import sys
from pathlib import Path

import numpy as np
from _bench import benchmark_parser, median_seconds, quick_note, verdict
from scipy.stats import bootstrap

from sklearn_headmotion.datasets import read_video

REFERENCE = Path(__file__).resolve().parents[2] / "shared" / "data" / "video_pose_ref"
TARGETS = {"pitch": 0.7, "yaw": 0.8, "roll": 0.8}
MAX_LAG = 3


def best_lag(ours, reference):
    """Lag (frames, ours behind the reference when positive) of the best correlation."""
    scores = {}
    for lag in range(-MAX_LAG, MAX_LAG + 1):
        a = ours[max(lag, 0) : len(ours) + min(lag, 0)]
        b = reference[max(-lag, 0) : len(reference) + min(-lag, 0)]
        scores[lag] = np.mean([np.corrcoef(a[:, d], b[:, d])[0, 1] for d in range(3)])
    return max(scores, key=scores.get)


def main():
    quick = benchmark_parser(__doc__).parse_args().quick
    quick_note(quick)
    if not REFERENCE.is_dir():
        print(f"{REFERENCE} not found: nothing to measure.")
        return 0
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    clips = sorted(REFERENCE.glob("*.mp4"))[: 2 if quick else None]
    correlations, lags, n_frames, seconds = [], [], 0, 0.0
    print(f"{'clip':34s} {'pitch':>6s} {'yaw':>6s} {'roll':>6s} {'lag':>4s}")
    for clip in clips:
        clip_seconds, video = median_seconds(lambda c=clip: read_video(c, with_audio=False))
        seconds += clip_seconds
        ours = video.head
        reference = np.loadtxt(clip.with_suffix(".csv"), delimiter=",", skiprows=1)[:, 1:]
        if len(reference) != len(ours):
            print(f"{clip.name}: {len(ours)} frames, the reference has {len(reference)}")
            return 1
        n_frames += len(ours)
        ours, reference = ours - ours.mean(0), reference - reference.mean(0)
        r = [np.corrcoef(ours[:, d], reference[:, d])[0, 1] for d in range(3)]
        correlations.append(r)
        lags.append(best_lag(ours, reference))
        print(f"{clip.stem:34s} {r[0]:6.3f} {r[1]:6.3f} {r[2]:6.3f} {lags[-1]:4d}")
    correlations = np.array(correlations)
    print(f"\n{len(clips)} clips, {n_frames} frames")
    met_all = True
    for d, (angle, target) in enumerate(TARGETS.items()):
        mean = correlations[:, d].mean()
        interval = bootstrap(
            (correlations[:, d],), np.mean, method="percentile", random_state=0
        ).confidence_interval
        low, high = interval.low, interval.high
        met = mean >= target
        met_all &= met
        print(
            f"{angle:5s}: mean per-clip r = {mean:.3f} [{low:.3f}, {high:.3f}] "
            f"(target >= {target}): {verdict(met)}"
        )
    in_step = all(abs(lag) <= 1 for lag in lags)
    print(
        f"time base: best lag per clip {sorted(set(lags))} frames (target within +-1): "
        f"{verdict(in_step)}"
    )
    speed = n_frames / seconds
    ratio = speed / 25.0
    print(
        f"speed on one core: {speed:.0f} frames/s, {ratio:.1f}x the videos' 25 fps "
        f"(target >= 2x real time): {verdict(ratio >= 2)}"
    )
    return 0 if (met_all and in_step and ratio >= 2) or quick else 1


if __name__ == "__main__":
    sys.exit(main())
