"""Scoring a generator's videos without a truth: does the coupling tell speech from chance?

On the real talking videos in ``../shared/data/real_dev_videos`` (real people stand in
for a system's output), four targets:

1. scored as a system, their speech coupling has an interval above zero; the same
   tracked heads with their sound replaced by unrelated speech (real speech the heads
   never moved to: the development clips' recordings whose videos are not here, none
   of them the videos' own) have an interval that includes zero;
2. the same videos scored twice give identical figures, and are tracked once (the
   second run reads the cache);
3. pose files and videos rendered from them agree (amplitude within 15%, coupling within
   0.05), where the rendered head can be tracked; the benchmark says why not otherwise;
4. ``headmotion score`` on 10 videos of 15 s takes at most the tracker's own time on
   them plus 10% (the baseline: a process that tracks the same videos and does nothing
   else, its imports included, as the command's are; taken in turn with the command,
   medians of 3).

Needs the ``video`` extra and the shared data. With ``--quick``: two short videos, the
figures are not the targets'.

Run: ``python benchmarks/bench_truth_free.py`` (a few minutes on 2 cores).
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _bench import REPEATS, benchmark_parser, quick_note, record_data, verdict

from sklearn_headmotion.comparison import speech_energy, truth_free_scores
from sklearn_headmotion.comparison._system_outputs import read_system_clips
from sklearn_headmotion.datasets import load_corpus
from sklearn_headmotion.features import read_audio

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "data"
VIDEOS = SHARED / "real_dev_videos"
REAL_DEV = SHARED / "real_dev"
RATE = 25.0
SR = 16000


def _unrelated_speech(ids, lengths):
    """For each video, real speech its head never moved to, as long as its motion.

    The development clips' recordings whose videos are not among the videos (nor cut
    from them), laid end to end and cut to each video's length, each video getting a
    different stretch.
    """
    own = {uid for uid in ids}
    recordings = [
        read_audio(p, SR)
        for p in sorted((REAL_DEV / "hdtf_clips").glob("*.wav"))
        if p.stem not in own
    ]
    stream = np.concatenate(recordings)
    speech, start = [], 0
    for n_frames in lengths:
        n = int(n_frames / RATE * SR)
        if start + n > len(stream):
            start = 0
        speech.append(stream[start : start + n])
        start += n
    return speech


def _videos(work, quick):
    """The real videos' folder; for a quick run, one of links to its two shortest."""
    if not quick:
        return VIDEOS
    folder = work / "two-videos"
    folder.mkdir()
    for video in sorted(VIDEOS.glob("*.mp4"), key=lambda p: p.stat().st_size)[:2]:
        (folder / video.name).symlink_to(video)
    return folder


def _coupling_targets(videos, cache):
    clips = read_system_clips(videos, name="real", frame_rate=RATE, cache=cache)
    unrelated = _unrelated_speech(clips.ids, [len(m) for m in clips.motion])
    energy = [speech_energy(a, SR, RATE, len(m)) for a, m in zip(unrelated, clips.motion)]
    result = truth_free_scores(
        {"own speech": clips.motion, "unrelated speech": clips.motion},
        energy={"own speech": clips.energy, "unrelated speech": energy},
        frame_rate=RATE,
    )
    rows = {row["system"]: row for row in result.rows}
    own, other = rows["own speech"], rows["unrelated speech"]
    print(f"real videos: {len(clips.ids)} ({', '.join(clips.ids)})")
    low, high = own["coupling_ci"]
    print(
        f"coupling on their own speech: {own['coupling']:+.3f} [{low:+.3f}, {high:+.3f}] "
        f"(target: interval above zero) -> {verdict(low > 0)}"
    )
    low, high = other["coupling_ci"]
    print(
        f"coupling with unrelated speech: {other['coupling']:+.3f} [{low:+.3f}, {high:+.3f}] "
        f"(target: interval includes zero) -> {verdict(low <= 0 <= high)}"
    )


def _score(folder, out, cache, extra=()):
    command = [sys.executable, "-m", "sklearn_headmotion.cli", "score", "--quiet"]
    command += ["--predictions", f"system={folder}", "-o", str(out), "--cache", str(cache)]
    start = time.perf_counter()
    done = subprocess.run([*command, *extra], capture_output=True, text=True, check=True)
    return time.perf_counter() - start, done.stderr, done.stdout


def _twice_targets(videos, work):
    cache = work / "cache"  # the coupling's tracking is read from it too
    first, _, printed = _score(videos, work / "first", cache, ["--builtin"])
    # The documentation's worked run: what the command prints on these videos.
    record_data(
        "worked_run",
        {
            "command": "headmotion score --predictions system=../shared/data/real_dev_videos "
            "--builtin -o scores/",
            "output": printed,
        },
    )
    second, log, _ = _score(videos, work / "second", cache, ["--builtin"])
    figures = [
        json.loads((work / name / "results.json").read_text()) for name in ("first", "second")
    ]
    same = figures[0] == figures[1]
    print(f"scored twice: identical figures {same} -> {verdict(same)}")
    once = "0 tracked" in log
    print(
        f"second run: {log.strip().splitlines()[-1] if log.strip() else '?'} ({second:.1f} s "
        f"against {first:.1f} s) -> {verdict(once)}"
    )


def _rendered_targets(work, quick):
    """Pose files against videos of the package's rendered head moving by them."""
    from sklearn_headmotion.visualization import render_head_motion

    corpus = load_corpus(REAL_DEV / "hdtf_clips", frame_rate=RATE, center="utterance")
    n = 2 if quick else 6
    folder = work / "rendered"
    folder.mkdir()
    for uid, head, audio in list(zip(corpus.utterance_ids, corpus.head, corpus.audio))[:n]:
        render_head_motion(
            [head], folder / f"{uid}.mp4", RATE, audio=audio, sr=corpus.sr, size=256
        )
    motion = list(corpus.head[:n])
    energy = [speech_energy(a, corpus.sr, RATE, len(h)) for a, h in zip(corpus.audio[:n], motion)]
    try:
        clips = read_system_clips(folder, name="rendered", frame_rate=RATE)
    except ValueError as err:
        print(f"rendered videos: not tracked ({err}) -> {verdict(False)}")
        return
    if clips.omitted:
        print(f"rendered videos: {len(clips.omitted)} of {n} left out: {clips.omitted[0][1]}")
    keep = [list(corpus.utterance_ids[:n]).index(uid) for uid in clips.ids]
    result = truth_free_scores(
        {"pose files": [motion[i] for i in keep], "rendered": clips.motion},
        energy={"pose files": [energy[i] for i in keep], "rendered": clips.energy},
        frame_rate=RATE,
    )
    poses, rendered = result.rows
    ratio = rendered["amplitude"] / poses["amplitude"]
    gap = abs(rendered["coupling"] - poses["coupling"])
    print(
        f"rendered heads tracked: amplitude {rendered['amplitude']:.2f} against the pose "
        f"files' {poses['amplitude']:.2f} (ratio {ratio:.2f}, target within 15%) -> "
        f"{verdict(abs(ratio - 1) <= 0.15)}"
    )
    print(
        f"coupling {rendered['coupling']:+.3f} against {poses['coupling']:+.3f} (difference "
        f"{gap:.3f}, target <= 0.05) -> {verdict(gap <= 0.05)}"
    )


def _fifteen_second_videos(folder, count, seconds):
    """``count`` videos of ``seconds`` cut from the real videos (looped where short).

    The long video gives as many as it holds; the short ones one each, then, while
    more are needed, each again played from its end backwards.
    """
    import av

    from sklearn_headmotion.datasets._video import read_video_audio
    from sklearn_headmotion.visualization import write_video

    n = int(seconds * RATE)
    made, rounds = 0, 0
    while made < count:
        for source in sorted(VIDEOS.glob("*.mp4")):
            with av.open(str(source)) as container:
                frames = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
            audio = read_video_audio(source, sr=SR)
            if rounds:
                frames, audio = frames[::-1], audio[::-1].copy()
            pieces = max(1, len(frames) // n) if not rounds else 1
            for k in range(pieces):
                if made == count:
                    return made
                clip = frames[k * n : (k + 1) * n]
                while len(clip) < n:  # a short video plays forward and back
                    clip = clip + clip[::-1]
                sound = np.resize(audio[k * n * SR // 25 :], n * SR // 25)
                write_video(
                    folder / f"{source.stem}_{rounds}_{k}.mp4", clip[:n], RATE, audio=sound, sr=SR
                )
                made += 1
            del frames
        rounds += 1
    return made


#: The tracker alone, as a process of its own: what scoring is measured against.
_TRACK_ONLY = """
import sys
from sklearn_headmotion.datasets._video import track_head
for video in sys.argv[1:]:
    track_head(video, max_gap=None, min_confidence=0.9, with_audio=False, landmarker_model=None)
"""


def _time_target(work, quick):
    """Scoring against tracking, each a fresh process (imports included), taken in
    turn, medians of 3 (one run each with ``--quick``)."""
    count, seconds = (2, 3) if quick else (10, 15)
    folder = work / "fifteen"
    folder.mkdir()
    _fifteen_second_videos(folder, count, seconds)
    videos = [str(v) for v in sorted(folder.glob("*.mp4"))]
    tracker, scoring = [], []
    for run in range(1 if quick else REPEATS):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", _TRACK_ONLY, *videos], check=True)
        tracker.append(time.perf_counter() - start)
        # A new cache each time: every run tracks every video.
        scoring.append(_score(folder, work / f"timed{run}", work / f"cache-timed{run}")[0])
    tracker, scoring = statistics.median(tracker), statistics.median(scoring)
    ratio = scoring / tracker
    print(
        f"{len(videos)} videos of {seconds} s, fresh processes, medians of {run + 1}: "
        f"the tracker alone {tracker:.1f} s (baseline), headmotion score {scoring:.1f} s: "
        f"ratio {ratio:.2f} (target <= 1.10) -> {verdict(ratio <= 1.10)}"
    )


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    if not VIDEOS.is_dir() or not REAL_DEV.is_dir():
        print("The real videos are not here: nothing to measure.")
        return
    print(f"CPUs: {os.cpu_count()}; load average: {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        videos = _videos(work, args.quick)
        _twice_targets(videos, work)
        _coupling_targets(videos, work / "cache")
        _rendered_targets(work, args.quick)
        _time_target(work, args.quick)


if __name__ == "__main__":
    main()
