"""The context network: epoch time and memory without the stacked copy, and its reduction.

``mlp-context`` reads 250 ms of context either side of every frame (11 frames of the
42 features). Before, a ContextWindow stacked them into a 462-wide matrix ahead of the
network; now the network sums its first layer over the offsets of the frames stored
once, and can first reduce every frame to a few principal components
(``context_components``), which divides the first layer's cost.

1. Speed and memory, at the paper's training-set size (133 utterances, about 160,000
   frames, of 42 smooth synthetic features), for the stacked pipeline of before (the
   baseline, measured in the same run), the network reading its own context, and each
   number of components: the time of an SCG epoch ((fit of E epochs - fit of 1 epoch) /
   (E - 1), medians of 3 runs, one BLAS thread) and the peak memory of a fit
   (tracemalloc) over the features' own size.
2. Accuracy, to choose the number of components by measurement: standardized MSE and
   canonical correlation (CCA) of every candidate, with the 95% bootstrap intervals of
   their paired differences from the full context,
   a. by 3-fold cross-validation inside the 133 training sentences of the synthetic
      corpus (its test sentences are never used);
   b. on the real development clips (../shared/data/real_dev/), leave one speaker out.

   The rule: the fewest components that cost no accuracy in either part, neither a
   higher MSE nor a lower CCA than the full context's beyond the paired 95% interval.
   The package's ``mlp-context`` uses the number this chose.

Targets, for ``mlp-context`` as ``make_system`` builds it: peak memory of training at
most 2x the features, and an epoch at most 0.6x the stacked pipeline's.

Run: python benchmarks/bench_context.py [--quick] [--skip-accuracy]
"""

import time
import tracemalloc
import warnings

import numpy as np
from _bench import REPEATS, benchmark_parser, median_seconds, quick_note, verdict
from _real_clips import load_real_clips
from scipy.ndimage import uniform_filter1d
from sklearn.base import clone
from sklearn.exceptions import ConvergenceWarning
from sklearn.model_selection import GroupKFold, KFold, LeaveOneGroupOut
from sklearn.pipeline import make_pipeline

from sklearn_headmotion import (
    ContextWindow,
    bootstrap_interval,
    canonical_correlation,
    make_system,
    make_talking_head_corpus,
    sequence_mse,
)
from sklearn_headmotion.comparison import split_features

CANDIDATES = [None, 24, 16, 12, 8]
#: With ``--quick``: all features and the package's choice only.
QUICK_CANDIDATES = [None, 12]
EPOCHS = 6


def smooth_features(n_utterances, seed=0):
    """Utterances of 42 correlated, smoothly varying features and 3 angles."""
    rng = np.random.default_rng(seed)
    mixing, readout = rng.normal(size=(12, 42)), rng.normal(size=(12, 3))
    X, y = [], []
    for n in rng.integers(1000, 1400, n_utterances):
        latent = uniform_filter1d(rng.normal(size=(n, 12)), size=9, axis=0)
        X.append(latent @ mixing + 0.3 * rng.normal(size=(n, 42)))
        y.append(10 * np.tanh(latent @ readout) + rng.normal(size=(n, 3)))
    return X, y


def with_components(n_components, quick, **changes):
    """mlp-context as make_system builds it, with ``n_components`` components, trained
    full-batch by SCG as when the components were chosen (an epoch is then the whole
    training set, the cost this benchmark compares)."""
    model = make_system("mlp-context", random_state=0, quick=quick)
    return model.set_params(solver="scg", context_components=n_components, **changes)


def stacked_pipeline(quick, **changes):
    """The pipeline of before: a ContextWindow, then the network on 462 inputs."""
    network = with_components(None, quick, context_width=0, **changes)
    return make_pipeline(ContextWindow(width=5, step=5), network)


def _fit(model, X, y):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        return model.fit(X, y)


def epoch_seconds(build, X, y, epochs):
    """Seconds per SCG epoch, the set-up (scaling, copies) taken out."""
    fixed = {"max_iter": 1, "early_stopping": False, "tol": 0.0}
    one, _ = median_seconds(lambda: _fit(build(**fixed), X, y))
    fixed["max_iter"] = epochs
    many, _ = median_seconds(lambda: _fit(build(**fixed), X, y))
    return (many - one) / (epochs - 1)


def peak_memory(build, X, y):
    tracemalloc.start()
    _fit(build(max_iter=3, early_stopping=False), X, y)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def speed_part(quick):
    X, y = smooth_features(12 if quick else 133)
    features = sum(x.nbytes for x in X)
    n_frames = sum(len(x) for x in X)
    print(
        f"1. Speed and memory: {len(X)} utterances, {n_frames} frames x 42 features "
        f"({features / 2**20:.0f} MiB); SCG epochs, medians of {REPEATS}, one BLAS thread"
    )
    epochs = 10 if quick else EPOCHS
    rows = [("stacked ContextWindow + network (before)", lambda **c: stacked_pipeline(quick, **c))]
    for n in CANDIDATES:
        label = "own context, all 42 features" if n is None else f"own context, {n} components"
        rows.append((label, lambda n=n, **c: with_components(n, quick, **c)))
    figures = {}
    for label, build in rows:
        seconds = epoch_seconds(build, X, y, epochs)
        peak = peak_memory(build, X, y)
        figures[label] = (seconds, peak / features)
    base = figures[rows[0][0]][0]
    print(f"  {'':42s} {'epoch':>9s} {'/ before':>9s} {'peak / features':>16s}")
    for label, (seconds, memory) in figures.items():
        print(f"  {label:42s} {seconds * 1000:7.0f} ms {seconds / base:9.2f} {memory:15.2f}x")
    return figures, base


def _cross_validated(model, X, y, folds):
    predictions = [None] * len(X)
    for train, test in folds:
        fitted = _fit(clone(model), [X[i] for i in train], [y[i] for i in train])
        for i, p in zip(test, fitted.predict([X[i] for i in test])):
            predictions[i] = p
    return predictions


def compare_candidates(X, y, folds, quick):
    """Every candidate's held-out MSE and CCA, with paired intervals against all features.

    Returns
    -------
    dict
        ``{n_components: {"mse": Bunch, "cca": Bunch}}`` from
        :func:`~sklearn_headmotion.bootstrap_interval` (the full context is ``None``).
    """
    scale = np.concatenate(y).std(axis=0)

    def mse(y_true, y_pred):
        return sequence_mse(y_true, y_pred, scale=scale)

    predictions, results = {}, {}
    for n in CANDIDATES:
        start = time.perf_counter()
        predictions[n] = _cross_validated(with_components(n, quick), X, y, folds)
        seconds = time.perf_counter() - start
        results[n] = {
            name: bootstrap_interval(
                metric, y, predictions[n], y_pred_reference=predictions[None], random_state=0
            )
            for name, metric in (("mse", mse), ("cca", canonical_correlation))
        }
        figures = ", ".join(
            f"{name.upper()} {r.estimate:.4f} ({r.difference:+.4f} [{r.difference_low:+.4f}, "
            f"{r.difference_high:+.4f}])"
            for name, r in results[n].items()
        )
        print(f"  components {n or 'all':>4}: {figures} ({seconds:.0f} s)", flush=True)
    return results


def synthetic_training_folds(quick):
    """The default synthetic corpus's split, and 3 folds inside its training sentences
    (its test sentences are never used by them)."""
    corpus = make_talking_head_corpus(random_state=0, **({"n_utterances": 16} if quick else {}))
    data = split_features(corpus, n_jobs=2)
    return data, list(KFold(3, shuffle=True, random_state=0).split(data.X_train))


def synthetic_accuracy(quick):
    corpus = make_talking_head_corpus(random_state=0, **({"n_utterances": 16} if quick else {}))
    data = split_features(corpus, n_jobs=2)  # its test sentences are never used here
    X, y = data.X_train, data.y_train
    speakers = np.asarray(corpus.speakers)[data.train]
    if len(set(speakers)) >= 3:  # by speaker where there are enough of them
        folds = list(GroupKFold(n_splits=3).split(X, groups=speakers))
    else:
        folds = list(KFold(3, shuffle=True, random_state=0).split(X))
    print(
        f"2a. Synthetic corpus: 3-fold cross-validation in the {len(X)} training sentences; "
        "differences from all features, 95% paired bootstrap intervals over sentences"
    )
    return compare_candidates(X, y, folds, quick)


def real_accuracy(quick):
    real = load_real_clips(max_clips=6 if quick else None)
    if real is None:
        print("2b. Real clips: ../shared/data/real_dev/ is not here; skipped")
        return None
    folds = list(LeaveOneGroupOut().split(real.X, groups=real.speakers))
    print(
        f"2b. Real clips: {len(real.X)} clips, leave one speaker out ({len(folds)} folds); "
        "differences from all features, 95% paired bootstrap intervals over clips"
    )
    return compare_candidates(real.X, real.head, folds, quick)


def costs_no_accuracy(results):
    """Neither MSE higher nor CCA lower than the full context's beyond the interval."""
    return results["mse"].difference_low <= 0 and results["cca"].difference_high >= 0


def chosen_components(synthetic, real):
    """The fewest components that cost no accuracy in either part (the docstring's rule)."""
    for n in sorted(n for n in CANDIDATES if n is not None):
        if costs_no_accuracy(synthetic[n]) and (real is None or costs_no_accuracy(real[n])):
            return n
    return None


def main():
    global CANDIDATES
    parser = benchmark_parser(__doc__)
    parser.add_argument("--skip-accuracy", action="store_true", help="part 1 only")
    args = parser.parse_args()
    quick_note(args.quick)
    if args.quick:
        CANDIDATES = QUICK_CANDIDATES
    figures, base = speed_part(args.quick)
    if not args.skip_accuracy:
        choice = chosen_components(synthetic_accuracy(args.quick), real_accuracy(args.quick))
        default = make_system("mlp-context").context_components
        print(
            f"chosen by the rule: {choice or 'all features'} components; the package's "
            f"mlp-context uses {default or 'all features'}"
            f" ({'the same' if choice == default else 'NOT the same'})"
        )
    default = make_system("mlp-context").context_components
    label = (
        "own context, all 42 features" if default is None else f"own context, {default} components"
    )
    seconds, memory = figures[label]
    print("Targets (mlp-context as make_system builds it):")
    print(f"  peak memory / features: {memory:.2f}x (target <= 2x): {verdict(memory <= 2)}")
    ratio = seconds / base
    print(f"  epoch / stacked pipeline's: {ratio:.2f} (target <= 0.6): {verdict(ratio <= 0.6)}")


if __name__ == "__main__":
    main()
