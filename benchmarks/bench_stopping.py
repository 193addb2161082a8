"""mlp-context's early stopping: how few epochs without losing accuracy?

``mlp-context`` stops when its validation score has not improved for
``n_iter_no_change`` epochs. A shorter patience stops earlier; the question is whether it
loses accuracy. For each candidate patience, measured as ``bench_context.py`` measures
its reduction (the same folds, metrics and rule):

a. 3-fold cross-validation inside the 133 training sentences of the synthetic corpus (its
   test sentences are never used);
b. the real development clips (``../shared/data/real_dev/``), leave one speaker out.

Printed: the held-out standardized MSE and CCA of each candidate with the 95% paired
bootstrap interval of its difference from the longest patience, and the epochs it ran.
The rule: the shortest patience that costs no accuracy in either part (neither a higher
MSE nor a lower CCA beyond the paired interval). The package's ``mlp-context`` should use
the patience this chooses.

Run: python benchmarks/bench_stopping.py [--quick] (about 15 minutes on 2 cores)
"""

import time

import numpy as np
from _bench import benchmark_parser, quick_note
from bench_context import _fit, costs_no_accuracy, synthetic_training_folds
from joblib import delayed
from sklearn.base import clone
from sklearn.model_selection import GroupKFold, LeaveOneGroupOut

from sklearn_headmotion import (
    bootstrap_interval,
    canonical_correlation,
    make_system,
    sequence_mse,
)
from sklearn_headmotion.utils._parallel import run_parallel

#: Candidate patiences, the longest (the reference) first.
PATIENCES = (20, 15, 10)


def _fold(model, X, y, train, test):
    fitted = _fit(clone(model), [X[i] for i in train], [y[i] for i in train])
    return test, fitted.predict([X[i] for i in test]), fitted.n_iter_


def _cross_validated(model, X, y, folds):
    """Held-out predictions of every utterance (folds on two workers) and mean epochs."""
    predictions = [None] * len(X)
    results = run_parallel(
        (delayed(_fold)(model, X, y, train, test) for train, test in folds), n_jobs=2
    )
    for test, fold_predictions, _ in results:
        for i, p in zip(test, fold_predictions):
            predictions[i] = p
    return predictions, float(np.mean([epochs for _, _, epochs in results]))


def compare_patiences(X, y, folds, quick):
    """Each patience's MSE and CCA, paired against the longest; and its epochs."""
    scale = np.concatenate(y).std(axis=0)

    def mse(y_true, y_pred):
        return sequence_mse(y_true, y_pred, scale=scale)

    predictions, results = {}, {}
    reference = PATIENCES[0]
    for patience in PATIENCES:
        model = make_system("mlp-context", random_state=0, quick=quick)
        model.set_params(n_iter_no_change=patience)
        start = time.perf_counter()
        predictions[patience], epochs = _cross_validated(model, X, y, folds)
        seconds = time.perf_counter() - start
        results[patience] = {
            name: bootstrap_interval(
                metric,
                y,
                predictions[patience],
                y_pred_reference=predictions[reference],
                random_state=0,
            )
            for name, metric in (("mse", mse), ("cca", canonical_correlation))
        }
        figures = ", ".join(
            f"{name.upper()} {r.estimate:.4f} ({r.difference:+.4f} [{r.difference_low:+.4f}, "
            f"{r.difference_high:+.4f}])"
            for name, r in results[patience].items()
        )
        print(
            f"  patience {patience:>3}: {figures}; {epochs:.0f} epochs on average "
            f"({seconds:.0f} s)",
            flush=True,
        )
    return results


def synthetic_part(quick):
    data, folds = synthetic_training_folds(quick)
    print(
        f"a. Synthetic corpus: 3-fold cross-validation in the {len(data.X_train)} training "
        f"sentences; differences from patience {PATIENCES[0]}, 95% paired intervals"
    )
    return compare_patiences(data.X_train, data.y_train, folds, quick)


def real_part(quick):
    from _real_clips import load_real_clips

    real = load_real_clips(max_clips=6 if quick else None)
    if real is None:
        print("b. Real clips: ../shared/data/real_dev/ is not here; skipped")
        return None
    splitter = GroupKFold(3) if quick else LeaveOneGroupOut()
    folds = list(splitter.split(real.X, groups=real.speakers))
    print(
        f"b. Real clips: {len(real.X)} clips, {len(folds)} folds by speaker; differences "
        f"from patience {PATIENCES[0]}, 95% paired intervals"
    )
    return compare_patiences(real.X, real.head, folds, quick)


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    synthetic, real = synthetic_part(args.quick), real_part(args.quick)
    keeping = [
        p
        for p in PATIENCES
        if costs_no_accuracy(synthetic[p]) and (real is None or costs_no_accuracy(real[p]))
    ]
    choice = min(keeping)
    default = make_system("mlp-context").n_iter_no_change
    print(
        f"chosen by the rule: patience {choice}; the package's mlp-context uses {default} "
        f"({'the same' if choice == default else 'NOT the same'})"
    )


if __name__ == "__main__":
    main()
