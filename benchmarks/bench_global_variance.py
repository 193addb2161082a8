"""Global variance: speed of the exact solver, its equality, and the -gv systems' motion.

Targets, each printed met / not met:

1. Speed: the HMM of graf4 classes (5 states) fitted on 30 utterances of the default
   synthetic corpus, predicting 10: ``predict`` with ``global_variance="generation"``
   at most 5 times ``predict`` without (medians of 3, one BLAS thread), on its own
   decoded statistics.
2. Linear cost: global-variance generation on those decoded statistics tiled to 1e3,
   1e4 and 1e5 frames; the slope of log time against log frames at most 1.1.
3. Equality (``tests/data/global_variance_reference.npz``): within 1e-6 of the maximum
   of the criterion (dense oracle) in every case; the deviation from what the previous
   solver (ascent steps, at most 100) returned is printed beside it.
4. Motion: every ``-gv`` system's amplitude within 0.6-1.6 of the truth's and its speed
   distance below its plain twin's, on the default corpus (the paper's split) and on the
   real development clips (5 folds grouped by speaker), with 95% intervals.
5. Time: the default comparison (``n_jobs=2``) with the three ``-gv`` systems at most
   1.1 times the same comparison without them, in the same process.

Beside them, the context network predicting with and without global variance on the
default split (amplitude, speed distance, speed synchrony, MSE), for the user guide.

Run: python benchmarks/bench_global_variance.py (about 10 minutes on 2 cores);
``--quick``: small corpora, one run of each, the comparisons with one pair of twins.
"""

import time
import warnings
from pathlib import Path

import numpy as np
from _bench import benchmark_parser, median_seconds, quick_note, verdict
from _real_clips import REAL_DEV

from sklearn_headmotion import (
    AudioFeatures,
    DeltaStacker,
    HeadMotionLabeller,
    Resampler,
    TrajectoryHMMRegressor,
    load_corpus,
    make_system,
    make_talking_head_corpus,
    mlpg,
)
from sklearn_headmotion.comparison import COMPARED_SYSTEMS, run_comparison, split_features
from sklearn_headmotion.metrics import (
    amplitude_ratio,
    sequence_mse,
    speed_histogram_distance,
    speed_synchrony,
)
from sklearn_headmotion.systems import GLOBAL_VARIANCE_TWINS

REFERENCE = (
    Path(__file__).resolve().parents[1] / "tests" / "data" / "global_variance_reference.npz"
)


def _quiet(function, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # hmmlearn's chatter; classes without segments
        return function(*args, **kwargs)


def _small_corpus():
    """The quick runs' corpus: 10 short utterances."""
    return make_talking_head_corpus(n_utterances=10, duration=(4.0, 6.0), random_state=0)


def fitted_hmm(quick):
    """The graf4 HMM (5 states) on 30 utterances, the 10 test utterances' features."""
    n_train, n_test = (6, 2) if quick else (30, 10)
    corpus = make_talking_head_corpus(n_utterances=n_train + n_test, random_state=0)
    X = DeltaStacker(order=2).fit_transform(
        AudioFeatures(sr=corpus.sr, n_jobs=2).fit_transform(corpus.audio)
    )
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    model = TrajectoryHMMRegressor(
        labeller=HeadMotionLabeller(scheme="graf4"), n_states=5, random_state=0, n_jobs=2
    )
    return _quiet(model.fit, X[:n_train], y[:n_train]), X[n_train:]


def predict_ratio(model, X_test):
    times = {}
    for method in (None, "generation"):
        model.set_params(global_variance=method)
        model.predict(X_test[:1])  # warm-up
        times[method], _ = median_seconds(lambda: model.predict(X_test))
    ratio = times["generation"] / times[None]
    print(
        f"1. predict of {len(X_test)} utterances: {1000 * times[None]:.1f} ms plain "
        f"(baseline), {1000 * times['generation']:.1f} ms with global variance: ratio "
        f"{ratio:.2f} (target <= 5) -> {verdict(ratio <= 5)}"
    )
    model.set_params(global_variance=None)


def scaling(model, X_test, quick):
    statistics = model._trajectory_statistics(X_test)
    means = np.vstack([m for m, _ in statistics])
    variances = np.vstack([v for _, v in statistics])
    sizes = (1_000, 3_000) if quick else (1_000, 10_000, 100_000)
    gv = {"gv_mean": model.gv_mean_, "gv_variance": model.gv_variance_}
    seconds = []
    for n in sizes:
        reps = -(-n // len(means))
        m, v = np.tile(means, (reps, 1))[:n], np.tile(variances, (reps, 1))[:n]
        plain, _ = median_seconds(lambda m=m, v=v: mlpg(m, v))
        with_gv, _ = median_seconds(lambda m=m, v=v: mlpg(m, v, **gv))
        seconds.append(with_gv)
        print(f"   {n:7d} frames: plain {1000 * plain:8.1f} ms, with it {1000 * with_gv:8.1f} ms")
    slope = np.polyfit(np.log(sizes), np.log(seconds), 1)[0]
    print(
        f"2. cost against frames, {sizes[0]:.0e} to {sizes[-1]:.0e}: slope {slope:.2f} "
        f"(target <= 1.1) -> {verdict(slope <= 1.1)}"
    )


def equality():
    stored = np.load(REFERENCE)
    names = sorted({key.split("/")[0] for key in stored.files})
    worst = worst_previous = 0.0
    capped = []
    for name in names:
        case = {k.split("/")[1]: stored[k] for k in stored.files if k.startswith(name + "/")}
        out = mlpg(
            case["means"],
            case["variances"],
            gv_mean=case["gv_mean"],
            gv_variance=case["gv_variance"],
            gv_weight=float(case["gv_weight"]),
        )
        worst = max(worst, np.abs(out - case["maximum"]).max())
        worst_previous = max(worst_previous, np.abs(out - case["previous"]).max())
        capped += [f"{name}[{d}]" for d, s in enumerate(case["previous_steps"]) if s >= 100]
    print(
        f"3. {len(names)} stored cases: largest deviation from the maximum of the criterion "
        f"{worst:.1e} (target <= 1e-6) -> {verdict(worst <= 1e-6)}"
    )
    print(
        f"   from the previous solver's output: {worst_previous:.3g} (degrees or units): it "
        f"stopped short of the maximum (at its 100-step cap in {len(capped)} of the "
        f"dimensions: {', '.join(capped)}); equal to it within 1e-6 -> "
        f"{verdict(worst_previous <= 1e-6)}"
    )


def motion(result, where):
    rows = {row["system"]: row for row in result.rows if not row.get("omitted")}
    for variant, twin in GLOBAL_VARIANCE_TWINS.items():
        if variant not in rows:
            continue
        row, plain = rows[variant], rows[twin]
        low, high = row["amplitude_ci"]
        lower = row["speed_distance"] < plain["speed_distance"]
        difference = row["differences"][twin]["speed_distance"]
        print(
            f"4. {where}, {variant}: amplitude {row['amplitude']:.2f} [{low:.2f}, {high:.2f}] "
            f"(plain {plain['amplitude']:.2f}; target 0.6-1.6) -> "
            f"{verdict(0.6 <= row['amplitude'] <= 1.6)}; speed distance "
            f"{row['speed_distance']:.3f} against {plain['speed_distance']:.3f}, paired "
            f"{difference[0]:+.3f} [{difference[1]:+.3f}, {difference[2]:+.3f}] -> "
            f"{verdict(lower)}"
        )


#: The systems every comparison needs (its references).
REFERENCES = ["mean-pose", "random-smooth", "energy-timed"]
#: ``--quick``: one pair of twins, enough to run every part.
QUICK_PAIR = ["hmm-graf4", "hmm-graf4-gv"]


def motion_targets(quick):
    hmms = QUICK_PAIR if quick else [*GLOBAL_VARIANCE_TWINS.values(), *GLOBAL_VARIANCE_TWINS]
    systems = [*hmms, *REFERENCES]
    corpus = _small_corpus() if quick else None
    kwargs = {"systems": systems, "quick": quick, "n_jobs": 2, "verbose": 0}
    motion(_quiet(run_comparison, corpus, evaluation="auto", **kwargs), "default corpus")
    if quick:
        return
    if not REAL_DEV.is_dir():
        print(f"4. no development clips at {REAL_DEV}: the real-speech targets are not measured")
        return
    clips = load_corpus(REAL_DEV, layout="flat", recursive=True, frame_rate=25, center="utterance")
    motion(_quiet(run_comparison, clips, folds=5, **kwargs), "development clips, 5 folds")


def comparison_time(quick):
    every = [*QUICK_PAIR, *REFERENCES] if quick else list(COMPARED_SYSTEMS)
    without = [name for name in every if name not in GLOBAL_VARIANCE_TWINS]
    corpus = _small_corpus() if quick else None
    seconds = {}
    for label, systems in (("without", without), ("with", every)):
        start = time.perf_counter()
        _quiet(run_comparison, corpus, systems=systems, quick=quick, n_jobs=2, verbose=0)
        seconds[label] = time.perf_counter() - start
    ratio = seconds["with"] / seconds["without"]
    print(
        f"5. the default comparison, n_jobs=2: {seconds['without']:.1f} s without the -gv "
        f"systems (baseline), {seconds['with']:.1f} s with them: ratio {ratio:.3f} "
        f"(target <= 1.1) -> {verdict(ratio <= 1.1)}"
    )


def context_network(quick):
    corpus = _small_corpus() if quick else make_talking_head_corpus(random_state=0)
    data = split_features(corpus, n_jobs=2)
    model = make_system("mlp-context", random_state=0, n_jobs=2, quick=quick)
    model.fit(data.X_train, data.y_train)
    print("context network on the default split (mlp-context's fitted model):")
    for method in (None, "generation"):
        pred = model.set_params(global_variance=method).predict(data.X_test)
        print(
            f"   global_variance={method}: amplitude {amplitude_ratio(data.y_test, pred):.2f}, "
            f"speed distance {speed_histogram_distance(data.y_test, pred):.3f}, speed "
            f"synchrony {speed_synchrony(data.y_test, pred):.3f}, MSE "
            f"{sequence_mse(data.y_test, pred):.2f}"
        )


def main():
    quick = benchmark_parser(__doc__).parse_args().quick
    quick_note(quick)
    model, X_test = fitted_hmm(quick)
    predict_ratio(model, X_test)
    scaling(model, X_test, quick)
    equality()
    motion_targets(quick)
    comparison_time(quick)
    context_network(quick)


if __name__ == "__main__":
    main()
