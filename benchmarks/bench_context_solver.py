"""mlp-context's trainer: mini-batch Adam against full-batch SCG, figure by figure.

``mlp-context`` (and ``mlp-context-gv``, the same fitted network generating with global
variance) was trained full-batch by SCG. Mini-batches are faster here and are what a
corpus of hours needs; they are kept only if no figure gets worse.

1. The choice of Adam's settings, on the synthetic corpus's 133 training sentences only
   (3-fold cross-validation inside them): each candidate (batch size, learning rate),
   with early stopping on held-out utterances as SCG, is scored on the held-out
   sentences. The rule: the fastest candidate whose every figure, for both systems, is
   within SCG's 95% interval or better than SCG's estimate (standardized MSE lower; CCA
   and speed synchrony higher; amplitude ratio closer to 1).
2. The check, on data the choice never saw: (a) the default comparison's 30 test
   sentences, trained on the 133; (b) the real development clips
   (``../shared/data/real_dev/``), leave one speaker out. Printed for each system and
   figure: SCG's estimate and interval, the chosen candidate's, and their paired
   difference (Adam - SCG) with its 95% interval (the same bootstrap resamples).
   Target: every figure of the chosen candidate within SCG's interval or better, in both
   parts; otherwise the package keeps SCG and the line names the figure that moved.

The last line says whether the package's ``mlp-context`` uses what the rule chose.

Run: python benchmarks/bench_context_solver.py [--quick] (about 15 minutes on 2 cores)
"""

import time

import numpy as np
from _bench import benchmark_parser, quick_note, record_data, verdict
from bench_context import _fit, synthetic_training_folds
from joblib import delayed
from sklearn.base import clone
from sklearn.model_selection import GroupKFold, LeaveOneGroupOut

from sklearn_headmotion import make_system
from sklearn_headmotion.comparison._scoring import _metrics
from sklearn_headmotion.metrics._bootstrap import (
    percentile_interval,
    resampled_metric,
    resampling_indices,
)
from sklearn_headmotion.utils._parallel import run_parallel

#: Adam's candidate settings: (batch size, learning rate).
CANDIDATES = ((256, 1e-3), (512, 1e-3), (1024, 1e-3), (1024, 3e-3))
#: The figures compared, and how each is better: +1 higher, -1 lower, 0 closer to 1.
FIGURES = {"mse_standardised": -1, "cca": +1, "speed_synchrony": +1, "amplitude": 0}
#: The systems one fit gives: the network generating without and with global variance.
SYSTEMS = {"mlp-context": None, "mlp-context-gv": "generation"}
N_RESAMPLES = 1000


def _model(candidate, quick):
    """mlp-context trained by SCG (``candidate`` None) or by Adam with its settings."""
    model = make_system("mlp-context", random_state=0, quick=quick)
    if candidate is None:
        return model.set_params(solver="scg")
    batch_size, learning_rate = candidate
    return model.set_params(solver="adam", batch_size=batch_size, learning_rate_init=learning_rate)


def _label(candidate):
    if candidate is None:
        return "SCG"
    batch_size, learning_rate = candidate
    return f"Adam, batches of {batch_size}, rate {learning_rate:g}"


def _fold(model, X, y, train, test):
    """Held-out predictions of one fold, without and with global variance; seconds."""
    start = time.perf_counter()
    fitted = _fit(clone(model), [X[i] for i in train], [y[i] for i in train])
    seconds = time.perf_counter() - start
    held_out = [X[i] for i in test]
    predictions = {
        system: fitted.set_params(global_variance=gv).predict(held_out)
        for system, gv in SYSTEMS.items()
    }
    return test, predictions, seconds, fitted.n_iter_


def _predictions(model, X, y, folds):
    """The held-out predictions (folds on two workers), in the order of the utterances
    that some fold holds out; the fits' seconds, summed; the epochs, on average."""
    results = run_parallel(
        (delayed(_fold)(model, X, y, train, test) for train, test in folds), n_jobs=2
    )
    scored = np.sort(np.concatenate([test for test, _, _, _ in results]))
    position = {int(i): k for k, i in enumerate(scored)}
    predictions = {system: [None] * len(scored) for system in SYSTEMS}
    for test, fold_predictions, _, _ in results:
        for system, predicted in fold_predictions.items():
            for i, p in zip(test, predicted):
                predictions[system][position[int(i)]] = p
    seconds = sum(r[2] for r in results)
    return predictions, seconds, float(np.mean([r[3] for r in results]))


def _figures(y, predictions, scale, indices):
    """System -> figure -> (estimate, resampled values) on the shared resamples."""
    metrics = _metrics(scale)
    return {
        system: {name: resampled_metric(metrics[name], y, pred, indices) for name in FIGURES}
        for system, pred in predictions.items()
    }


def _no_worse(name, estimate, reference):
    """Within the reference's interval, or better than its estimate."""
    ref_estimate, ref_resampled = reference
    low, high = percentile_interval(ref_resampled)
    if low <= estimate <= high:
        return True
    better = FIGURES[name]
    if better == 0:
        return abs(np.log(estimate)) < abs(np.log(ref_estimate))
    return better * (estimate - ref_estimate) > 0


def _moved(figures, reference):
    """The (system, figure) pairs that got worse than the reference beyond its interval."""
    return [
        (system, name)
        for system in SYSTEMS
        for name in FIGURES
        if not _no_worse(name, figures[system][name][0], reference[system][name])
    ]


def _print_paired(figures, reference):
    for system in SYSTEMS:
        print(f"    {system}:")
        for name in FIGURES:
            (estimate, resampled) = figures[system][name]
            ref_estimate, ref_resampled = reference[system][name]
            low, high = percentile_interval(ref_resampled)
            d_low, d_high = percentile_interval(resampled - ref_resampled)
            flag = "" if _no_worse(name, estimate, reference[system][name]) else "  <- worse"
            print(
                f"      {name:17s} SCG {ref_estimate:.4f} [{low:.4f}, {high:.4f}], Adam "
                f"{estimate:.4f}; difference {estimate - ref_estimate:+.4f} "
                f"[{d_low:+.4f}, {d_high:+.4f}]{flag}"
            )


def _part(X, y, folds, candidates, quick):
    """Every candidate's held-out figures and seconds, with SCG's as the reference."""
    scale = np.concatenate(y).std(axis=0)
    y_scored = [y[i] for i in np.sort(np.concatenate([test for _, test in folds]))]
    indices = resampling_indices(len(y_scored), N_RESAMPLES, 0)
    results = {}
    for candidate in (None, *candidates):
        predictions, seconds, epochs = _predictions(_model(candidate, quick), X, y, folds)
        results[candidate] = {
            "figures": _figures(y_scored, predictions, scale, indices),
            "seconds": seconds,
        }
        moved = []
        if candidate is not None:
            moved = _moved(results[candidate]["figures"], results[None]["figures"])
        results[candidate]["moved"] = moved
        summary = "no figure worse" if not moved else "worse: " + _named(moved)
        if candidate is None:
            summary = "the reference"
        print(
            f"  {_label(candidate)}: fits {seconds:.1f} s in all, {epochs:.0f} epochs on "
            f"average; {summary}",
            flush=True,
        )
    return results


def choose(quick):
    """Part 1: the fastest candidate with no figure worse, inside the training sentences."""
    data, folds = synthetic_training_folds(quick)
    print(
        f"1. Choice: 3-fold cross-validation inside the {len(data.X_train)} training "
        "sentences of the synthetic corpus (its test sentences are not used)"
    )
    results = _part(data.X_train, data.y_train, folds, CANDIDATES, quick)
    keeping = [c for c in CANDIDATES if not results[c]["moved"]]
    chosen = min(keeping, key=lambda c: results[c]["seconds"]) if keeping else None
    print(f"  chosen: {_label(chosen) if chosen else 'none (SCG kept)'}")
    return chosen, data


def check(chosen, data, quick):
    """Part 2: the chosen candidate against SCG on the test sentences and the real clips."""
    print(
        f"2a. The default comparison's split: trained on {len(data.X_train)} sentences, "
        f"scored on its {len(data.X_test)} test sentences"
    )
    X = data.X_train + data.X_test
    y = data.y_train + data.y_test
    n_train = len(data.X_train)
    split = [(np.arange(n_train), np.arange(n_train, len(X)))]
    parts = {"synthetic test sentences": _part(X, y, split, [chosen], quick)}
    from _real_clips import load_real_clips

    real = load_real_clips(max_clips=6 if quick else None)
    if real is None:
        print("2b. Real clips: ../shared/data/real_dev/ is not here; skipped")
    else:
        splitter = GroupKFold(3) if quick else LeaveOneGroupOut()
        folds = list(splitter.split(real.X, groups=real.speakers))
        print(f"2b. Real clips: {len(real.X)} clips, {len(folds)} folds by speaker")
        parts["real clips"] = _part(real.X, real.head, folds, [chosen], quick)
    return parts


def _named(moved):
    return ", ".join(f"{system} {figure}" for system, figure in moved)


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    chosen, data = choose(args.quick)
    package = make_system("mlp-context")
    if chosen is None:
        print(
            f"no Adam setting kept every figure in the training sentences: "
            f"{verdict(package.solver == 'scg')} (the package should keep SCG; it uses "
            f"{package.solver})"
        )
        return
    parts = check(chosen, data, args.quick)
    moved = {}
    for part, results in parts.items():
        print(f"  {part}: {_label(chosen)} against SCG")
        _print_paired(results[chosen]["figures"], results[None]["figures"])
        moved[part] = results[chosen]["moved"]
        speed = results[None]["seconds"] / results[chosen]["seconds"]
        print(f"    fits {speed:.1f}x faster than SCG's")
    worse = [f"{part}: {_named(m)}" for part, m in moved.items() if m]
    kept = not worse
    print(
        f"every figure of {_label(chosen)} within SCG's interval or better, on data the "
        f"choice never saw: {verdict(kept)}" + ("" if kept else " (" + "; ".join(worse) + ")")
    )
    expected = ("adam", *chosen) if kept else ("scg",)
    uses = (package.solver, package.batch_size, package.learning_rate_init)
    same = uses[: len(expected)] == expected
    print(
        f"the package's mlp-context should use "
        f"{_label(chosen) if kept else 'SCG'}; it uses "
        f"{_label(None) if package.solver == 'scg' else _label(uses[1:])} "
        f"({'the same' if same else 'NOT the same'})"
    )
    record_data(
        "paired",
        {
            part: {
                system: {
                    name: {
                        "scg": results[None]["figures"][system][name][0],
                        "adam": results[chosen]["figures"][system][name][0],
                    }
                    for name in FIGURES
                }
                for system in SYSTEMS
            }
            for part, results in parts.items()
        },
    )


if __name__ == "__main__":
    main()
