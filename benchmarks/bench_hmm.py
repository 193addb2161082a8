"""Training and synthesis speed of TrajectoryHMMRegressor on the default synthetic corpus.

The default corpus (163 utterances of 10-15 s) is split as in the paper: 133 utterances
for training, 30 for testing. Features are the paper's 42 audio dimensions at 100
frames/s. For each class scheme (graf4, fine6, kmeans8) the script prints the time to
train all class HMMs (7 states, 2 parallel jobs) and the speed of recognition plus
parameter generation on the test set as a multiple of the test audio's duration.

Then, for graf4, the training time with 3 Gaussians per state against 1 Gaussian in
the same run.

Last, one EM iteration of a class HMM with 3 Gaussians per state (7 states, the training
features cut into segments of 50-150 frames, as class segments are) against stock
hmmlearn ``GMMHMM`` on the same data from the same start, in the same run.

Targets: training under 2 minutes on 2 cores; synthesis at least 1000 times faster than
real time; 3-component mixtures at most 3 times the single-Gaussian training time; an
EM iteration at most 0.25 of stock GMMHMM's.

Run: python benchmarks/bench_hmm.py (``--quick``: 12 utterances, 2 EM iterations)
"""

import time
import warnings

import numpy as np
from _bench import benchmark_parser, median_seconds, quick_note, verdict

from sklearn_headmotion import (
    AudioFeatures,
    DeltaStacker,
    HeadMotionLabeller,
    Resampler,
    TrajectoryHMMRegressor,
    make_talking_head_corpus,
)


def _fit(model, X, y):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # hmmlearn's convergence chatter
        return model.fit(X, y)


def em_iteration_ratio(X_train, quick):
    """Seconds per EM iteration of FastGMMHMM and of stock GMMHMM, same data and start."""
    from hmmlearn import hmm

    from sklearn_headmotion.models import _hmm_engine

    rng = np.random.default_rng(0)
    frames = np.vstack(X_train[: 20 if quick else 60])
    cuts = np.cumsum(rng.integers(50, 151, size=len(frames) // 50))
    cuts = cuts[cuts < len(frames)]
    lengths = np.diff(np.concatenate([[0], cuts, [len(frames)]]))
    n_iter = 3 if quick else 5

    def fit():
        model = _hmm_engine.train_class(frames, lengths, 7, 3, n_iter, -np.inf, 1e-3, 0, 0)
        return model.monitor_.iter

    fast, iterations = median_seconds(fit)
    original = _hmm_engine.FastGMMHMM
    try:
        _hmm_engine.FastGMMHMM = hmm.GMMHMM
        stock, stock_iterations = median_seconds(fit)
    finally:
        _hmm_engine.FastGMMHMM = original
    per_fast, per_stock = fast / iterations, stock / stock_iterations
    print(
        f"\nEM iteration, 3 Gaussians x 7 states, {len(frames)} frames in {len(lengths)} "
        f"segments: {1000 * per_fast:.0f} ms against stock GMMHMM's {1000 * per_stock:.0f} ms "
        f"(baseline): ratio {per_fast / per_stock:.2f} (target <= 0.25: "
        f"{verdict(per_fast / per_stock <= 0.25)})"
    )


def main():
    quick = benchmark_parser(__doc__).parse_args().quick
    quick_note(quick)
    n_utterances, n_train = (12, 9) if quick else (163, 133)
    corpus = make_talking_head_corpus(n_utterances=n_utterances, random_state=0)
    start = time.perf_counter()
    X = DeltaStacker(order=2).fit_transform(
        AudioFeatures(sr=corpus.sr, n_jobs=2).fit_transform(corpus.audio)
    )
    print(f"features: {time.perf_counter() - start:.1f} s for {len(X)} utterances")
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    X_train, y_train, X_test = X[:n_train], y[:n_train], X[n_train:]
    test_seconds = sum(len(a) for a in corpus.audio[n_train:]) / corpus.sr
    n_frames = sum(len(x) for x in X_train)
    print(
        f"training set: {n_train} utterances, {n_frames} frames; test audio: "
        f"{test_seconds:.0f} s; medians of 3 runs (synthesis with one BLAS thread)"
    )
    settings = {"max_iter": 2} if quick else {}
    print(f"{'scheme':>8s}{'train s':>10s}{'synthesis s':>14s}{'x real time':>13s}")
    for name, labeller in [
        ("graf4", HeadMotionLabeller(scheme="graf4")),
        ("fine6", HeadMotionLabeller(scheme="fine6")),
        ("kmeans8", HeadMotionLabeller(scheme="kmeans", n_clusters=8, random_state=0)),
    ]:
        model = TrajectoryHMMRegressor(labeller=labeller, n_jobs=2, random_state=0, **settings)
        # Two jobs: their workers run one BLAS thread each (the package's budget).
        train, model = median_seconds(lambda m=model: _fit(m, X_train, y_train), threads=None)
        model.predict(X_test[:1])  # warm-up
        synthesis, _ = median_seconds(lambda m=model: m.predict(X_test))
        print(f"{name:>8s}{train:10.1f}{synthesis:14.3f}{test_seconds / synthesis:13.0f}")
        print(
            f"{'':8s}targets: training < 120 s {verdict(train < 120)}, "
            f">= 1000x real time {verdict(test_seconds / synthesis >= 1000)}"
        )
        if name == "graf4":
            single = train
    mixture = TrajectoryHMMRegressor(n_mix=3, n_jobs=2, random_state=0, **settings)
    seconds, _ = median_seconds(lambda: _fit(mixture, X_train, y_train), threads=None)
    ratio = seconds / single
    print(
        f"graf4 with n_mix=3: {ratio:.2f} times the n_mix=1 training time "
        f"(target <= 3: {verdict(ratio <= 3)})"
    )
    em_iteration_ratio(X_train, quick)


if __name__ == "__main__":
    main()
