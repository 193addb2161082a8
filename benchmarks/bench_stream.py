"""Streaming: compute per chunk, latency, and the trade of look-ahead against timing.

Three parts, each printed with its target:

1. **Compute.** Speech streamed in 20 ms chunks through ``natural`` (the recommended
   system), with one BLAS thread on one core; each ``push`` is timed. Target: the
   compute is at most 10% of real time. The baseline is the offline ``predict`` of the
   same recordings, measured in the same run. The other streaming systems are printed
   for information.
2. **Latency.** For look-aheads 0-500 ms: the time from each pose's own time to the
   moment it is emitted (every pose, 10 ms chunks), and the first pose that a click
   changes. Target: both equal the look-ahead plus one frame.
3. **Look-ahead against timing** on the real development clips (leave one speaker
   out: ``natural`` is trained on the other speakers' clips and streams the held-out
   ones with look-aheads of 0, 100, 200, 300 and 500 ms): speed synchrony and
   standardized MSE with bootstrap intervals over clips, against the offline take of
   the same seed; and the RMS difference of the streamed from the offline take, as a
   share of the motion's spread. Skipped when the clips are not there.

Run: ``python benchmarks/bench_stream.py`` (about 5 minutes on 2 cores);
``--quick`` for a small synthetic run (compute and latency only).
"""

import os
import time

import numpy as np
from _bench import REPEATS, benchmark_parser, median_seconds, quick_note, verdict
from _real_clips import load_real_clips
from sklearn.pipeline import Pipeline
from sklearn.utils import Bunch
from threadpoolctl import threadpool_limits

from sklearn_headmotion import (
    HeadMotionStream,
    amplitude_ratio,
    bootstrap_interval,
    make_features,
    make_system,
    make_talking_head_corpus,
    sequence_mse,
    speed_synchrony,
)
from sklearn_headmotion.systems import TrainedSystem, train_system

COMPUTE_TARGET = 0.10
LOOKAHEADS = (0.0, 0.1, 0.2, 0.3, 0.5)
CHUNK = 0.02


def streamed(system, speech, *, lookahead=0.3, seed=0, chunk=CHUNK, timings=None):
    """All poses of one recording pushed in chunks of ``chunk`` seconds, then flushed."""
    stream = HeadMotionStream(system, lookahead=lookahead, random_state=seed)
    size = int(round(chunk * system.sr))
    poses = []
    for start in range(0, len(speech), size):
        began = time.perf_counter()
        poses.append(stream.push(speech[start : start + size]))
        if timings is not None:
            timings.append(time.perf_counter() - began)
    poses.append(stream.flush())
    return np.vstack(poses)


def compute_part(systems, recordings, sr):
    print(f"\n1. Compute per 20 ms chunk, one core, one BLAS thread, median of {REPEATS} runs")
    seconds = sum(len(r) for r in recordings) / sr
    print(f"   {len(recordings)} recordings, {seconds:.0f} s of speech")
    all_met = True
    with threadpool_limits(1):
        for name, system in systems.items():
            runs = []
            for _ in range(REPEATS):
                timings = []
                for speech in recordings:
                    streamed(system, speech, timings=timings)
                runs.append(timings)
            timings = sorted(runs, key=sum)[len(runs) // 2]  # the median run
            offline, _ = median_seconds(lambda s=system: s.predict(recordings))
            share = sum(timings) / seconds
            chunk_ms = 1000 * np.array(timings)
            line = (
                f"   {name:14s} stream {100 * share:5.2f}% of real time (median chunk "
                f"{np.median(chunk_ms):.2f} ms, 99th percentile {np.percentile(chunk_ms, 99):.2f}"
                f" ms of 20); offline predict {100 * offline / seconds:5.2f}% (baseline): "
                f"ratio {share * seconds / offline:.2f}"
            )
            if name == "natural":
                ok = share <= COMPUTE_TARGET
                all_met &= ok
                line += f"  -> target <= {100 * COMPUTE_TARGET:.0f}%: {verdict(ok)}"
            print(line, flush=True)
    return all_met


def _emission_delays(system, speech, lookahead):
    """Seconds from each pose's time to its emission, pushing 10 ms at a time."""
    stream = HeadMotionStream(system, lookahead=lookahead)
    size, delays = system.sr // 100, []
    for start in range(0, len(speech), size):
        n = len(stream.push(speech[start : start + size]))
        heard = min(start + size, len(speech)) / system.sr
        first = stream.n_emitted - n
        delays += [heard - (first + k) / system.frame_rate for k in range(n)]
    return np.array(delays)


def _click_delay(system, lookahead):
    """Emission time minus pose time of the first pose a click changes."""
    sr = system.sr
    quiet = 1e-3 * np.random.default_rng(0).standard_normal(sr).astype(np.float32)
    click = quiet.copy()
    click[6000:6080] = 0.8
    runs = []
    for speech in (quiet, click):
        stream = HeadMotionStream(system, lookahead=lookahead, random_state=0)
        poses, emitted = [], []
        for start in range(0, len(speech), 16):
            out = stream.push(speech[start : start + 16])
            poses.extend(out)
            emitted.extend([(start + 16) / sr] * len(out))
        runs.append(np.array(poses))
    changed = np.flatnonzero(np.abs(runs[1] - runs[0]).max(axis=1) > 1e-9)
    first = changed[0]
    return emitted[first] - first / system.frame_rate, emitted[first] - 6000 / sr


def latency_part(system, speech):
    print("\n2. Latency (10 ms chunks; a click in noise, 1 ms chunks)")
    header = f"{'look-ahead':>10s} {'expected':>9s} {'every pose':>18s}"
    print(f"   {header} {'first pose a click changes':>28s}")
    all_met = True
    for lookahead in LOOKAHEADS:
        expected = lookahead + 1 / system.frame_rate
        delays = _emission_delays(system, speech, lookahead)
        click, after_click = _click_delay(system, lookahead)
        ok = np.allclose(delays, expected, atol=1e-9) and abs(click - expected) < 1e-3
        all_met &= ok
        print(
            f"   {1000 * lookahead:8.0f} ms {1000 * expected:6.0f} ms "
            f"{1000 * delays.min():7.1f}-{1000 * delays.max():5.1f} ms "
            f"{1000 * click:9.1f} ms ({1000 * after_click:.1f} ms after the click) "
            f"-> {verdict(ok)}"
        )
    return all_met


def _interval(metric, y, pred, scale=None):
    kwargs = {} if scale is None else {"scale": scale}
    result = bootstrap_interval(lambda a, b: metric(a, b, **kwargs), y, pred, random_state=0)
    return f"{result.estimate:+.3f} [{result.low:+.3f}, {result.high:+.3f}]"


def lookahead_part(real):
    from sklearn.model_selection import LeaveOneGroupOut

    print(f"\n3. Look-ahead against timing: {len(real.audio)} real clips, leave one speaker out")
    features = make_features(sr=real.sr).fit(real.audio[:1])
    takes = {lookahead: [None] * len(real.audio) for lookahead in LOOKAHEADS}
    offline = [None] * len(real.audio)
    for train, test in LeaveOneGroupOut().split(real.X, groups=real.speakers):
        model = make_system("natural", random_state=0).fit(
            [real.X[i] for i in train], [real.head[i] for i in train]
        )
        system = TrainedSystem(
            Pipeline([*features.steps, ("model", model)]), name="natural", sr=real.sr
        )
        for i in test:
            speech = np.asarray(real.audio[i])
            offline[i] = system.sample(speech, random_state=i)[0]
            for lookahead in LOOKAHEADS:
                takes[lookahead][i] = streamed(system, speech, lookahead=lookahead, seed=i)
    head = real.head
    scale = np.concatenate(head).std(axis=0)
    spread = np.concatenate(offline).std(axis=0).mean()
    print(
        f"   {'look-ahead':>10s} {'speed synchrony':>25s} {'standardized MSE':>25s} "
        f"{'amplitude':>9s} {'vs offline':>11s}"
    )
    print(
        f"   {'offline':>10s} {_interval(speed_synchrony, head, offline):>25s} "
        f"{_interval(sequence_mse, head, offline, scale):>25s} "
        f"{amplitude_ratio(head, offline):9.2f}"
    )
    for lookahead, pred in takes.items():
        difference = np.sqrt(np.mean(np.concatenate([p - o for p, o in zip(pred, offline)]) ** 2))
        print(
            f"   {1000 * lookahead:8.0f} ms {_interval(speed_synchrony, head, pred):>25s} "
            f"{_interval(sequence_mse, head, pred, scale):>25s} "
            f"{amplitude_ratio(head, pred):9.2f} {difference / spread:10.2f}x"
        )


def _audio(recordings):
    return [np.asarray(r, dtype=np.float32) for r in recordings]


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    print(f"CPUs: {os.cpu_count()}; load average: {os.getloadavg()[0]:.2f}")
    corpus = make_talking_head_corpus(
        n_utterances=12 if args.quick else 40, duration=(5, 8), random_state=0
    )
    n_test = 3 if args.quick else 8
    train = Bunch(
        audio=corpus.audio[n_test:], head=corpus.head[n_test:], sr=corpus.sr,
        frame_rate=corpus.frame_rate,
    )  # fmt: skip
    names = ["natural"] if args.quick else ["natural", "energy-timed", "mlp-paper", "mlp-context"]
    systems = {name: train_system(name, train, quick=args.quick) for name in names}
    recordings = _audio(corpus.audio[:n_test])
    verdicts = [compute_part(systems, recordings, corpus.sr)]
    verdicts.append(latency_part(systems["natural"], recordings[0]))
    real = None if args.quick else load_real_clips()
    if real is None:
        print("\n3. Look-ahead against timing: skipped (quick run, or no real clips here)")
    else:
        real.audio = _audio(real.audio)
        lookahead_part(real)
    print(f"\n{sum(verdicts)} of {len(verdicts)} targets met.")


if __name__ == "__main__":
    main()
