"""Training speed of MLPHeadRegressor (SCG) against scikit-learn's MLPRegressor (L-BFGS).

On about 160,000 frames x 42 inputs (the paper's training-set size: 133 sentences of
10-15 s at 100 frames/s), measured in the same run:

1. the time scikit-learn's ``MLPRegressor(hidden_layer_sizes=(80,), activation="tanh",
   solver="lbfgs", max_iter=200)`` takes, and the training loss (half mean squared error,
   the objective both minimize) it reaches;
2. the time our SCG trainer (the code MLPHeadRegressor runs, from the same kind of
   Glorot start) takes to reach that loss;
3. the time per epoch of ``MLPHeadRegressor`` itself and the projected time of a full
   3000-epoch run (``--full`` runs it instead of projecting);
4. peak memory of a fit on half and on all of the frames (it should double, not more);
5. the physical limit: the floating-point work of an epoch (the five matrix products of
   each of its two gradient evaluations) over its time, in GFLOP/s, against the same
   products timed alone as NumPy float32 matmuls of the same shapes on one thread (the
   floor of an epoch on one core), and a large square matmul (the core's GEMM peak);
6. the epoch with ``n_jobs=2`` (its blocks on two threads) against ``n_jobs=1``, and
   whether the two fits are the same bits;
7. ``mlp-context``'s epoch (the system as ``make_system`` builds it, on the same frames
   cut into utterances of 1000; the fit of 10 epochs less the fit of one, over 9) in
   GFLOP/s against the GEMM peak of 5. Target: at least 60% of the peak.

Targets: SCG reaches the loss in at most half of scikit-learn's time; 3000 epochs take
under 10 minutes on 2 cores.

The data are synthetic: 42 correlated, smoothly varying features (like stacked audio
features) and 3 targets that depend on them nonlinearly, plus noise.

Run: python benchmarks/bench_mlp.py [--frames 160000] [--full] [--quick]
"""

import time
import tracemalloc
import warnings

import numpy as np
from _bench import REPEATS, benchmark_parser, median_seconds, quick_note, verdict
from scipy.ndimage import uniform_filter1d
from sklearn.exceptions import ConvergenceWarning
from sklearn.neural_network import MLPRegressor
from sklearn.preprocessing import StandardScaler
from threadpoolctl import threadpool_limits

from sklearn_headmotion import MLPHeadRegressor, make_system
from sklearn_headmotion.models import _network, scg_minimize
from sklearn_headmotion.models._network import Network


def make_data(n_frames, seed=0):
    rng = np.random.default_rng(seed)
    latent = uniform_filter1d(rng.normal(size=(n_frames, 12)), size=9, axis=0)
    X = latent @ rng.normal(size=(12, 42)) + 0.3 * rng.normal(size=(n_frames, 42))
    W1, W2 = rng.normal(size=(12, 20)), rng.normal(size=(20, 3))
    y = np.tanh(latent @ W1) @ W2 + 0.5 * rng.normal(size=(n_frames, 3))
    return StandardScaler().fit_transform(X), StandardScaler().fit_transform(y)


def sklearn_baseline(X, y):
    model = MLPRegressor(
        hidden_layer_sizes=(80,),
        activation="tanh",
        solver="lbfgs",
        max_iter=200,
        random_state=0,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        elapsed, _ = median_seconds(lambda: model.fit(X, y))
    data_loss = 0.5 * np.mean((model.predict(X) - y) ** 2)
    return elapsed, data_loss, model.n_iter_


def scg_time_to_loss(X, y, target, max_iter=3000):
    network = Network(X.shape[1], 80, y.shape[1], "tanh", alpha=0.0)
    X32, y32 = X.astype(np.float32), y.astype(np.float32)
    theta0 = network.init_params(np.random.RandomState(0))
    reached = {}
    start = time.perf_counter()

    def callback(theta, iteration, loss):
        if loss <= target:
            reached.update(time=time.perf_counter() - start, epochs=iteration, loss=loss)
            return True
        return False

    result = scg_minimize(
        lambda t: network.loss_and_grad(t, X32, y32),
        theta0,
        grad=lambda t: network.grad(t, X32, y32),
        max_iter=max_iter,
        min_grad=0.0,
        callback=callback,
    )
    if not reached:
        reached.update(time=time.perf_counter() - start, epochs=result.n_iter, loss=result.fun)
        reached["failed"] = True
    return reached


def epoch_time(X, y, epochs, n_jobs=None, repeats=REPEATS):
    model = MLPHeadRegressor(
        max_iter=epochs, early_stopping=False, tol=0.0, random_state=0, n_jobs=n_jobs
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        seconds, _ = median_seconds(lambda: model.fit(X, y), repeats=repeats)
    return seconds / model.n_iter_, model


def peak_memory(X, y):
    tracemalloc.start()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        MLPHeadRegressor(max_iter=3, early_stopping=False, random_state=0).fit(X, y)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def _gradient_products(n_in, n_hidden, n_out):
    """The shapes (m, k, n) of one block's matrix products in a gradient evaluation."""
    block = _network.block_frames(n_in)
    return [
        (block, n_in, n_hidden),  # hidden = x @ W1
        (block, n_hidden, n_out),  # output = hidden @ W2
        (n_hidden, block, n_out),  # grad W2 = hidden.T @ error
        (block, n_out, n_hidden),  # d_hidden = error @ W2.T
        (n_in, block, n_hidden),  # grad W1 = x.T @ d_hidden
    ]


def _matmul_seconds(m, k, n, repeats=20):
    """Median time of one float32 (m, k) @ (k, n) product on one thread."""
    rng = np.random.default_rng(0)
    a = rng.normal(size=(m, k)).astype(np.float32)
    b = rng.normal(size=(k, n)).astype(np.float32)
    out = np.empty((m, n), dtype=np.float32)
    times = []
    with threadpool_limits(1):
        for _ in range(repeats):
            start = time.perf_counter()
            np.matmul(a, b, out=out)
            times.append(time.perf_counter() - start)
    return float(np.median(times))


def physical_limit(per_epoch, n_frames, n_in, n_hidden=80, n_out=3):
    """Print the epoch's GFLOP/s against single-thread GEMM of its shapes and a square one."""
    products = _gradient_products(n_in, n_hidden, n_out)
    blocks = n_frames / _network.block_frames(n_in)
    evaluations = 2  # SCG evaluates the gradient at the new point and at its sigma step
    flops = evaluations * blocks * sum(2 * m * k * n for m, k, n in products)
    floor = evaluations * blocks * sum(_matmul_seconds(*shape) for shape in products)
    square = _matmul_seconds(1024, 1024, 1024, repeats=5)
    print(
        f"epoch: {flops / 1e9:.2f} GFLOP in {per_epoch * 1000:.0f} ms = "
        f"{flops / per_epoch / 1e9:.1f} GFLOP/s; its products alone (float32 matmul of the "
        f"same shapes, one thread): {floor * 1000:.0f} ms = {flops / floor / 1e9:.1f} GFLOP/s "
        f"(the epoch takes {per_epoch / floor:.2f}x its floor)"
    )
    print(
        f"single-thread float32 GEMM peak (1024^3): {2 * 1024**3 / square / 1e9:.1f} GFLOP/s; "
        f"the epoch runs at {flops / per_epoch / (2 * 1024**3 / square):.0%} of it"
    )


#: mlp-context's epoch against the GEMM peak: the target.
CONTEXT_PEAK_TARGET = 0.6


def context_epoch(X, y, epochs):
    """Print mlp-context's SCG epoch in GFLOP/s against the single-thread GEMM peak.

    The system as ``make_system`` builds it, on the frames cut into utterances of 1000
    frames, its early stopping's validation included. The epoch is (the fit of
    ``epochs`` epochs - the fit of one) / (``epochs`` - 1), as ``bench_context.py``
    measures it: the fit's set-up (the projection, the scaling, the stored context, the
    residual variance's predictions at the end) is printed apart, not spread over the
    epochs.
    """
    lengths = np.full(len(X) // 1000, 1000)
    X_utt, y_utt = np.split(X[: lengths.sum()], len(lengths)), np.split(y, len(lengths))

    def fit_seconds(n_epochs):
        model = make_system("mlp-context", random_state=0).set_params(
            max_iter=n_epochs, n_iter_no_change=n_epochs + 1
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            seconds, _ = median_seconds(lambda: model.fit(X_utt, y_utt[: len(X_utt)]))
        return seconds, model

    seconds, model = fit_seconds(epochs)
    one_epoch, _ = fit_seconds(1)
    per_epoch = (seconds - one_epoch) / (model.n_iter_ - 1)
    print(
        f"mlp-context fit of {model.n_iter_} epochs: {seconds:.2f} s; of one: "
        f"{one_epoch:.2f} s (set-up {one_epoch - per_epoch:.2f} s)"
    )
    network = model._network
    (n_in, n_hidden), n_out = network.shapes[0], network.shapes[3][0]
    products = _gradient_products(n_in, n_hidden, n_out)
    n_train = sum(len(x) for x in X_utt) * (1 - model.validation_fraction)
    blocks = n_train / _network.block_frames(n_in)
    flops = 2 * blocks * sum(2 * m * k * n for m, k, n in products)
    peak = 2 * 1024**3 / _matmul_seconds(1024, 1024, 1024, repeats=5)
    share = flops / per_epoch / peak
    print(
        f"mlp-context ({n_in} inputs, {n_hidden} hidden, {n_out} outputs, "
        f"about {n_train:.0f} training frames): {per_epoch * 1000:.0f} ms per epoch, "
        f"{flops / per_epoch / 1e9:.1f} GFLOP/s, {share:.0%} of the GEMM peak "
        f"({peak / 1e9:.1f} GFLOP/s; target >= {CONTEXT_PEAK_TARGET:.0%}) -> "
        f"{verdict(share >= CONTEXT_PEAK_TARGET)}"
    )


def threaded_epoch(X, y, epochs, per_epoch_one):
    """Print the epoch on two threads against one, and whether the fits are the same bits."""
    per_epoch_two, two = epoch_time(X, y, epochs, n_jobs=2)
    _, one = epoch_time(X, y, epochs, repeats=1)
    same = all(np.array_equal(a, b) for a, b in zip(one.coefs_, two.coefs_))
    print(
        f"MLPHeadRegressor n_jobs=2: {per_epoch_two * 1000:.0f} ms per epoch, "
        f"{per_epoch_two / per_epoch_one:.2f}x n_jobs=1; the same weights bit for bit: {same}"
    )


def main():
    parser = benchmark_parser(__doc__)
    parser.add_argument("--frames", type=int, default=160_000)
    parser.add_argument("--epochs", type=int, default=30, help="epochs timed for the projection")
    parser.add_argument("--full", action="store_true", help="run all 3000 epochs")
    args = parser.parse_args()
    quick_note(args.quick)
    if args.quick:
        args.frames, args.epochs = 4000, 3
    X, y = make_data(args.frames)
    print(
        f"data: {args.frames} frames x {X.shape[1]} inputs -> {y.shape[1]} outputs; one BLAS "
        f"thread, medians of {REPEATS} runs"
    )

    sk_time, sk_loss, sk_iter = sklearn_baseline(X, y)
    print(
        f"sklearn MLPRegressor lbfgs ({sk_iter} iterations): {sk_time:.1f} s, "
        f"training loss {sk_loss:.5f}"
    )
    with threadpool_limits(1):
        runs = [scg_time_to_loss(X, y, sk_loss) for _ in range(REPEATS)]
    ours = sorted(runs, key=lambda run: run["time"])[len(runs) // 2]  # the median run
    status = "NOT reached" if ours.get("failed") else "reached"
    print(f"SCG {status} loss {ours['loss']:.5f} in {ours['epochs']} epochs, {ours['time']:.1f} s")
    ratio = ours["time"] / sk_time
    print(
        f"time ratio SCG / sklearn: {ratio:.2f} (target <= 0.5: "
        f"{'met' if ratio <= 0.5 and not ours.get('failed') else 'NOT met'})"
    )

    epochs = 3000 if args.full else args.epochs
    per_epoch, model = epoch_time(X, y, epochs)
    total = per_epoch * 3000
    label = "measured" if args.full else f"projected from {epochs} epochs"
    print(
        f"MLPHeadRegressor: {per_epoch * 1000:.0f} ms per epoch; 3000 epochs: "
        f"{total / 60:.1f} min ({label}; target < 10 min: "
        f"{'met' if total < 600 else 'NOT met'})"
    )

    physical_limit(per_epoch, len(X), X.shape[1])
    threaded_epoch(X, y, epochs, per_epoch)
    with threadpool_limits(1):
        context_epoch(X, y, min(epochs, 10))

    half, full = peak_memory(X[: len(X) // 2], y[: len(y) // 2]), peak_memory(X, y)
    print(
        f"peak memory of fit: {half / 2**20:.0f} MiB on half the frames, "
        f"{full / 2**20:.0f} MiB on all (ratio {full / half:.2f}; linear would be 2)"
    )


if __name__ == "__main__":
    main()
