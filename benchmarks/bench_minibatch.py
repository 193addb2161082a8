"""Mini-batch Adam against full-batch SCG for the paper's network, on the default corpus.

The default synthetic corpus (163 sentences, random_state=0) and the comparison's split;
on the 133 training sentences, ``MLPHeadRegressor`` with the paper's settings (80 tanh
units, early stopping on 15% of the utterances, the same held-out utterances for both)
is trained with ``solver="scg"`` and with ``solver="adam"`` (batch_size=256,
learning_rate_init=0.001, the defaults). Printed for each: epochs, seconds, and the best
validation loss (half mean squared error of the scaled outputs on the held-out
utterances, the objective both minimize); then, for partial_fit, the same network
trained chunk by chunk (four chunks of training utterances per epoch, as from a cache of
a corpus larger than memory) for as many epochs as Adam's fit ran.

Target: Adam's best validation loss at most SCG's. The times (one run each, one BLAS
thread) are for information, not targets.

Run: python benchmarks/bench_minibatch.py (``--quick``: 14 sentences, 5 epochs)
"""

import sys
import time
import warnings

import numpy as np
from _bench import benchmark_parser, median_seconds, quick_note
from sklearn.exceptions import ConvergenceWarning

from sklearn_headmotion import MLPHeadRegressor, make_talking_head_corpus
from sklearn_headmotion.comparison import split_features


def validation_loss(model, X, y):
    """Half mean squared error of the scaled outputs (the training objective's data term)."""
    predicted = model._y_scaler.transform(np.concatenate(model.predict(X)))
    return 0.5 * float(np.mean((predicted - model._y_scaler.transform(np.concatenate(y))) ** 2))


def main():
    quick = benchmark_parser(__doc__).parse_args().quick
    quick_note(quick)
    corpus = make_talking_head_corpus(random_state=0, **({"n_utterances": 14} if quick else {}))
    settings = {"max_iter": 5} if quick else {}
    data = split_features(corpus, random_state=0)
    X, y = data.X_train, data.y_train
    # The held-out utterances early stopping uses (the same split for every solver).
    rng = np.random.RandomState(0)
    n_valid = round(0.15 * len(X))
    order = rng.permutation(len(X))
    valid = np.sort(order[:n_valid])
    X_valid, y_valid = [X[i] for i in valid], [y[i] for i in valid]
    print(f"{len(X)} training utterances, {sum(len(x) for x in X)} frames; {n_valid} held out")
    losses = {}
    for solver in ("scg", "adam"):
        model = MLPHeadRegressor(solver=solver, random_state=0, **settings)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            seconds, _ = median_seconds(lambda m=model: m.fit(X, y), repeats=1)
        losses[solver] = validation_loss(model, X_valid, y_valid)
        print(
            f"{solver:5s}: {model.n_iter_:4d} epochs in {seconds:6.1f} s "
            f"({1000 * seconds / model.n_iter_:.0f} ms/epoch), best validation loss "
            f"{losses[solver]:.5f} ({model.stop_reason_})"
        )
        if solver == "adam":
            adam_epochs = model.n_iter_
    train = np.sort(order[n_valid:])
    chunks = np.array_split(train, 4)
    model = MLPHeadRegressor(solver="adam", random_state=0, **settings)
    start = time.perf_counter()
    best = np.inf
    for _ in range(adam_epochs):
        for chunk in chunks:
            model.partial_fit([X[i] for i in chunk], [y[i] for i in chunk])
        best = min(best, validation_loss(model, X_valid, y_valid))
    seconds = time.perf_counter() - start
    print(
        f"partial_fit, 4 chunks: {adam_epochs} epochs in {seconds:.1f} s, best validation "
        f"loss {best:.5f} (chosen by the same held-out utterances)"
    )
    met = losses["adam"] <= losses["scg"]
    print(
        f"Adam's validation loss {losses['adam']:.5f} against SCG's {losses['scg']:.5f} "
        f"(target: at most SCG's): {'met' if met else 'NOT met'}"
    )
    return 0 if met or quick else 1  # a quick run checks that it runs


if __name__ == "__main__":
    sys.exit(main())
