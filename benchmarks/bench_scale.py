"""How cost grows with the corpus: seconds and peak memory per stage, log-log slopes.

Synthetic corpora of about 0.25, 0.5, 1 and 2 hours (sentences of 10-15 s, one process,
no parallelism); for each stage the wall time and the peak of memory allocated during it
(tracemalloc, which sees NumPy's buffers), against the size of the corpus's features
(n_frames x 42 float64 at 100 frames/s):

- features: make_features (AudioFeatures + DeltaStacker) over the waveforms;
- labeller: HeadMotionLabeller("graf4") fit and transform of the head motion;
- HMM EM iteration: TrajectoryHMMRegressor of "hmm-graf4" (3 Gaussians per state) fitted
  with max_iter=2, the time divided by the iterations run (flat start included);
- MLP epoch: one epoch of mini-batch Adam (partial_fit) over every frame;
- prediction: the MLP and the HMM predicting every utterance.

Every stage runs 3 times at every size: its time is the median, its peak memory the
largest. The slope of log(cost) against log(hours) is fitted over the sizes for each of
the 3 runs; the median slope is the target's figure and the range of the 3 its spread.
Then the stages are
projected to 100 hours on N workers (features and prediction split by utterance, HMM
training by class; with the fitted slope, or linearly where it is below 1), stated as a
projection.

A small corpus is run first and not reported (one-time costs: imports, compiled kernels).

Targets: every slope <= 1.1; every stage's peak memory <= 2x the features' size.

Run: python benchmarks/bench_scale.py [--hours 0.25 0.5 1 2] [--workers 16] [--quick]
(``--quick``: corpora of 0.01-0.04 hours).
"""

import gc
import sys
import time
import tracemalloc
import warnings

import numpy as np
from _bench import REPEATS, benchmark_parser, quick_note, verdict
from sklearn.exceptions import ConvergenceWarning
from threadpoolctl import threadpool_limits

from sklearn_headmotion import (
    HeadMotionLabeller,
    MLPHeadRegressor,
    Resampler,
    make_features,
    make_system,
    make_talking_head_corpus,
)

SENTENCE_SECONDS = 12.5  # the corpus's mean sentence length (10-15 s)
STAGES = ("features", "labeller", "HMM EM iteration", "MLP epoch", "prediction")


def measure(function, repeats=REPEATS):
    """Run ``function`` ``repeats`` times: its last result, each run's seconds, the peak bytes."""
    times, peak = [], 0
    for _ in range(repeats):
        gc.collect()
        tracemalloc.start()
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
        peak = max(peak, tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    return result, np.array(times), peak


def run_size(hours, seed):
    n = max(6, round(hours * 3600 / SENTENCE_SECONDS))
    corpus = make_talking_head_corpus(n_utterances=n, n_speakers=4, random_state=seed)
    audio_hours = sum(len(a) for a in corpus.audio) / corpus.sr / 3600
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    out = {}
    X, *out["features"] = measure(lambda: make_features(sr=corpus.sr).fit_transform(corpus.audio))
    feature_bytes = sum(x.nbytes for x in X)
    _, *out["labeller"] = measure(
        lambda: HeadMotionLabeller(scheme="graf4", frame_rate=100).fit(y).transform(y)
    )
    hmm = make_system("hmm-graf4", random_state=0).set_params(max_iter=2)
    _, seconds, peak = measure(lambda: hmm.fit(X, y))
    # Classes train one after another here, each for at most max_iter iterations.
    out["HMM EM iteration"] = [seconds / max(int(hmm.n_iter_.max()), 1), peak]
    mlp = MLPHeadRegressor(solver="adam", random_state=0)
    mlp.partial_fit(X[:1], y[:1])  # start the network; the epoch below is then timed alone
    _, *out["MLP epoch"] = measure(lambda: mlp.partial_fit(X, y))
    _, *out["prediction"] = measure(lambda: (mlp.predict(X), hmm.predict(X)))
    return audio_hours, sum(len(x) for x in X), feature_bytes, out


def slope(hours, values):
    return float(np.polyfit(np.log(hours), np.log(values), 1)[0])


def main():
    parser = benchmark_parser(__doc__)
    parser.add_argument("--hours", type=float, nargs="+", default=[0.25, 0.5, 1.0, 2.0])
    parser.add_argument("--workers", type=int, default=16)
    args = parser.parse_args()
    quick_note(args.quick)
    if args.quick:
        args.hours = [0.01, 0.02, 0.04]
    warnings.simplefilter("ignore", ConvergenceWarning)
    threadpool_limits(1)  # one process, one thread: the cost of the work, not of the machine
    # A small run first, not reported: imports, librosa's compiled kernels and caches
    # would otherwise count in the first size's time and memory.
    run_size(0.005 if args.quick else 0.02, seed=99)
    rows = []
    for k, hours in enumerate(args.hours):
        audio_hours, n_frames, feature_bytes, out = run_size(hours, seed=k)
        rows.append((audio_hours, n_frames, feature_bytes, out))
        cells = "  ".join(
            f"{stage} {np.median(out[stage][0]):7.2f} s {out[stage][1] / feature_bytes:4.2f}x"
            for stage in STAGES
        )
        size = f"{audio_hours:5.2f} h, {n_frames:8d} frames, {feature_bytes / 1e6:6.1f} MB"
        print(f"{size}: {cells}")
    measured = np.array([r[0] for r in rows])
    print(
        f"\n{'stage':18s} {'slope':>6s} {'spread':>13s} {'peak/features':>14s}  "
        "target: median slope <= 1.1, memory <= 2x"
    )
    met_all = True
    slopes = {}
    for stage in STAGES:
        runs = np.array([r[3][stage][0] for r in rows])  # sizes x repeats
        ratios = [r[3][stage][1] / r[2] for r in rows]
        each = [slope(measured, runs[:, k]) for k in range(runs.shape[1])]
        slopes[stage] = float(np.median(each))
        met = slopes[stage] <= 1.1 and max(ratios) <= 2.0
        met_all &= met
        spread = f"[{min(each):.2f}, {max(each):.2f}]"
        print(
            f"{stage:18s} {slopes[stage]:6.2f} {spread:>13s} {max(ratios):13.2f}x  {verdict(met)}"
        )
    largest = rows[-1]
    scale = 100.0 / largest[0]
    print(
        f"\nProjection (not a measurement) to 100 hours from the {largest[0]:.2f} h run with "
        f"each stage's slope (1 where it is below: no economy of scale assumed), on 1 and on "
        f"{args.workers} workers:"
    )
    split_by = {"features": None, "prediction": None, "HMM EM iteration": 4}
    for stage in STAGES:
        one = np.median(largest[3][stage][0]) * scale ** max(slopes[stage], 1.0)
        parallel = split_by.get(stage, 1)
        workers = args.workers if parallel is None else min(args.workers, parallel)
        how = "by utterance" if parallel is None else "by class" if parallel > 1 else "serial"
        print(
            f"  {stage:18s} {one / 60:8.1f} min on 1 worker, {one / workers / 60:8.1f} min on "
            f"{args.workers} ({how})"
        )
    features_100h = largest[2] * scale
    print(
        f"  features of 100 h: {features_100h / 1e9:.1f} GB (float64): train from "
        "cached_features in chunks (MLP partial_fit) when that exceeds memory"
    )
    print(f"\nall targets: {verdict(met_all)}")
    return 0 if met_all or args.quick else 1


if __name__ == "__main__":
    sys.exit(main())
