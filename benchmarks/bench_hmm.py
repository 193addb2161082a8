"""Training and synthesis speed of TrajectoryHMMRegressor on the default synthetic corpus.

The default corpus (163 utterances of 10-15 s) is split as in the paper: 133 utterances
for training, 30 for testing. Features are the paper's 42 audio dimensions at 100
frames/s. For each class scheme (graf4, fine6, kmeans8) the script prints the time to
train all class HMMs (7 states, 2 parallel jobs) and the speed of recognition plus
parameter generation on the test set as a multiple of the test audio's duration.

Then, for graf4, the training time with 3 Gaussians per state against 1 Gaussian in
the same run.

Targets: training under 2 minutes on 2 cores; synthesis at least 1000 times faster than
real time; 3-component mixtures at most 3 times the single-Gaussian training time.

Run: python benchmarks/bench_hmm.py
"""

import time
import warnings

from sklearn_headmotion import (
    AudioFeatures,
    DeltaStacker,
    HeadMotionLabeller,
    Resampler,
    TrajectoryHMMRegressor,
    make_talking_head_corpus,
)


def main():
    corpus = make_talking_head_corpus(random_state=0)
    start = time.perf_counter()
    X = DeltaStacker(order=2).fit_transform(
        AudioFeatures(sr=corpus.sr, n_jobs=2).fit_transform(corpus.audio)
    )
    print(f"features: {time.perf_counter() - start:.1f} s for {len(X)} utterances")
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    X_train, y_train, X_test = X[:133], y[:133], X[133:]
    test_seconds = sum(len(a) for a in corpus.audio[133:]) / corpus.sr
    n_frames = sum(len(x) for x in X_train)
    print(f"training set: 133 utterances, {n_frames} frames; test audio: {test_seconds:.0f} s")
    print(f"{'scheme':>8s}{'train s':>10s}{'synthesis s':>14s}{'x real time':>13s}")
    for name, labeller in [
        ("graf4", HeadMotionLabeller(scheme="graf4")),
        ("fine6", HeadMotionLabeller(scheme="fine6")),
        ("kmeans8", HeadMotionLabeller(scheme="kmeans", n_clusters=8, random_state=0)),
    ]:
        model = TrajectoryHMMRegressor(labeller=labeller, n_jobs=2, random_state=0)
        start = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # hmmlearn's convergence chatter
            model.fit(X_train, y_train)
        train = time.perf_counter() - start
        model.predict(X_test[:1])  # warm-up
        start = time.perf_counter()
        model.predict(X_test)
        synthesis = time.perf_counter() - start
        print(f"{name:>8s}{train:10.1f}{synthesis:14.3f}{test_seconds / synthesis:13.0f}")
        print(
            f"{'':8s}targets: training < 120 s {'met' if train < 120 else 'NOT met'}, "
            f">= 1000x real time {'met' if test_seconds / synthesis >= 1000 else 'NOT met'}"
        )
        if name == "graf4":
            single = train
    mixture = TrajectoryHMMRegressor(n_mix=3, n_jobs=2, random_state=0)
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mixture.fit(X_train, y_train)
    ratio = (time.perf_counter() - start) / single
    print(
        f"graf4 with n_mix=3: {ratio:.2f} times the n_mix=1 training time "
        f"(target <= 3: {'met' if ratio <= 3 else 'NOT met'})"
    )


if __name__ == "__main__":
    main()
