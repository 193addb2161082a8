"""The comparison's systems fitted, predicted and scored side by side: a task per fold.

Each compared system is fitted once per fold (:func:`_fit_fold`): fit on the fold's
training utterances, predict its test utterances. The tasks run on joblib's workers (or
a Dask cluster), the longest first, each on one BLAS thread, so that the figures are the
same for every ``n_jobs`` and backend. With one fold (the paper's split) the task also
scores its system, so that scoring runs while the longest system is still fitting; with
several folds each system's out-of-fold predictions are gathered first and then scored
in tasks of their own (:func:`_score_condition`). What is left to the parent is pairing
the figures with the references' (:func:`~sklearn_headmotion.comparison._scoring.score_system`).

Besides the named systems of :data:`~sklearn_headmotion.SYSTEMS`, two rows show the
built-in model of real speech: as shipped (never trained on the corpus) and adapted on
each fold's training utterances (:class:`BuiltinModel`).

A system generating with global variance whose plain twin is compared too
(:data:`~sklearn_headmotion.systems.GLOBAL_VARIANCE_TWINS`) is not fitted again: its
twin's task predicts both ways with the same fitted model, and the variant's time is
that of its own predictions.
"""

import copy
import os
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np
from joblib import delayed, effective_n_jobs
from sklearn.utils import Bunch

from ..metrics import recognition_rate
from ..models import TrajectoryHMMRegressor
from ..systems import GLOBAL_VARIANCE_TWINS, make_system
from ..utils._parallel import WorkerDiedError, one_blas_thread, run_parallel, worker_death_errors
from ._saved import save_sequences
from ._scoring import (
    BUILTIN_ROWS,
    oracle_name,
    per_utterance_figures,
    resampled_figures,
    system_label,
    timing_figures,
)

__all__ = ["LONGEST_FIRST", "BuiltinModel", "fit_systems", "score_predictions_rows"]

#: The compared systems, longest fit first, so that the longest does not start last on
#: a busy worker. On the default corpus mlp-context's fit takes about twice
#: mlp-paper's, which takes about as long as each HMM's with its variant and their
#: scoring (so the order of those four changes nothing); natural and the adapted
#: built-in model take a few seconds, the others under one (``bench_threads.py``).
LONGEST_FIRST = (
    "mlp-context",
    "mlp-context-gv",
    "hmm-kmeans8",
    "hmm-fine6",
    "hmm-graf4",
    "hmm-kmeans8-gv",
    "hmm-fine6-gv",
    "hmm-graf4-gv",
    "mlp-paper",
    "natural",
    "builtin-natural-adapted",
    "builtin-natural",
    "energy-timed",
    "random-smooth",
    "random-uniform",
    "mean-pose",
)

#: Seconds of the speaker's data that weigh as much as the built-in model when it is
#: adapted (``headmotion adapt``'s default).
ADAPTATION_PRIOR_SECONDS = 30.0


class BuiltinModel:
    """The built-in ``natural`` model in a comparison: as shipped, or adapted per fold.

    ``fit`` leaves the shipped model as it is (``adapted=False``: it was never trained
    on the corpus) or adapts it to the fold's training utterances
    (:meth:`~sklearn_headmotion.TimedMotionRegressor.adapt`, with
    :data:`ADAPTATION_PRIOR_SECONDS`). Its features are the comparison's when they are
    the built-in model's own (``make_features`` at 16 kHz); otherwise the comparison
    gives it features of its own.

    Parameters
    ----------
    adapted : bool
        Adapt to the training utterances.
    random_state : int
        Seeds the adaptation.
    """

    def __init__(self, *, adapted, random_state):
        self.adapted = adapted
        self.random_state = random_state

    def fit(self, X, y):
        from ..systems import load_pretrained

        model = load_pretrained("natural").pipeline.steps[-1][1]
        if self.adapted:
            model = model.adapt(
                X, y, prior_seconds=ADAPTATION_PRIOR_SECONDS, random_state=self.random_state
            )
        self.model_ = model
        return self

    def predict(self, X):
        return self.model_.predict(X)


def build_model(name, *, random_state, quick):
    """The unfitted model of a compared system (a named system or a built-in row)."""
    if name in BUILTIN_ROWS:
        return BuiltinModel(adapted=name.endswith("-adapted"), random_state=random_state)
    return make_system(name, random_state=random_state, quick=quick)


def fit_systems(names, data, scoring, *, saved, quick, n_jobs, random_state, bar):
    """Every system fitted per fold, predicted and scored in parallel tasks, longest first.

    Parameters
    ----------
    names : sequence of str
        The systems, in the order of the results.
    data : Bunch
        The comparison's data (``X``, ``y``, ``X_builtin``, ``folds``, ``scored``; see
        :func:`~sklearn_headmotion.comparison.comparison_data`).
    scoring : Bunch
        ``scale``, ``indices`` (the shared bootstrap resamples), ``timing`` (the scored
        utterances' onsets and energy) and ``y`` (their true motion).
    saved : str
        The folder where the tasks save their predictions (one that every worker sees);
        the conditions returned are views of those files, valid while they exist.
    quick : bool
        The systems' quick settings.
    n_jobs : int or None
        Workers (at most one per task); None: joblib's backend decides.
    random_state : int
        Seed of every system.
    bar : Progress
        Stepped once per system as its last fold arrives.

    Returns
    -------
    list of Bunch
        Per system, in the order of ``names``: ``name``, ``models`` (fitted, one per
        fold), ``conditions`` (condition name -> out-of-fold predictions of the scored
        utterances: the system's, and its true-label condition for an HMM),
        ``omitted`` (condition name -> why it has no row), ``figures`` (condition name
        -> resampled figures and timing figures), ``recognition``, ``notes`` and
        ``seconds`` (its fits and predictions, summed over folds).

    Raises
    ------
    WorkerDiedError
        If a worker dies (killed, out of memory), naming the systems in progress.
    """
    order = [name for name in LONGEST_FIRST if name in names]
    order += [name for name in names if name not in order]
    # A variant whose twin is compared is predicted in the twin's task.
    variant_of = {
        GLOBAL_VARIANCE_TWINS[v]: v for v in order if GLOBAL_VARIANCE_TWINS.get(v) in order
    }
    n_folds = len(data.folds)
    tasks = [
        (name, k) for name in order if name not in variant_of.values() for k in range(n_folds)
    ]
    workers = _workers(n_jobs, len(tasks))
    per_fold = {name: [None] * n_folds for name in order}

    def jobs(tasks):
        return (
            delayed(_fit_fold)(
                name,
                build_model(name, random_state=random_state, quick=quick),
                data,
                k,
                scoring if n_folds == 1 else None,
                markers,
                saved,
                variant=variant_of.get(name),
            )
            for name, k in tasks
        )

    with tempfile.TemporaryDirectory(prefix="headmotion-workers-") as markers:
        runs = run_parallel(jobs(tasks), n_jobs=workers, return_as="generator")
        with bar.working(f"training {len(order)} systems on {n_folds} fold(s)"):
            try:
                for results in runs:
                    for result in results:
                        per_fold[result.name][result.fold] = result
                        if all(r is not None for r in per_fold[result.name]):
                            bar.step(system_label(result.name))
            except worker_death_errors() as err:
                raise _worker_died(err, markers, [f"{n}.{k}" for n, k in tasks]) from err
        systems = {name: _merged(per_fold[name], data) for name in order}
    if n_folds > 1:
        conditions = [(s.name, c, p) for s in systems.values() for c, p in s.conditions.items()]
        figures = run_parallel(
            (delayed(_score_condition)(pred, scoring) for _, _, pred in conditions),
            n_jobs=_workers(n_jobs, len(conditions)),
        )
        for (name, condition, _), figure in zip(conditions, figures):
            systems[name].figures[condition] = figure
    return [systems[name] for name in names]


def _workers(n_jobs, n_tasks):
    """At most one worker per task; None leaves the count to joblib's backend."""
    return None if n_jobs is None else min(effective_n_jobs(n_jobs), max(n_tasks, 1))


def score_predictions_rows(predictions, scoring, *, n_jobs):
    """Figures of other systems' predictions (name -> scored utterances' trajectories)."""
    names = list(predictions)
    figures = run_parallel(
        (delayed(_score_condition)(predictions[name], scoring) for name in names),
        n_jobs=_workers(n_jobs, len(names)),
    )
    return [
        Bunch(
            name=name,
            models=[],
            conditions={name: predictions[name]},
            omitted={},
            figures={name: figure},
            recognition=None,
            notes=[],
            seconds=None,
        )
        for name, figure in zip(names, figures)
    ]


@one_blas_thread
def _score_condition(pred, scoring):
    """One condition's figures: resampled, timing, and per utterance (computed once)."""
    per_utterance = per_utterance_figures(scoring.y, pred, scale=scoring.scale)
    resampled = resampled_figures(
        scoring.y, pred, scale=scoring.scale, indices=scoring.indices, per_utterance=per_utterance
    )
    return resampled, timing_figures(pred, *scoring.timing), per_utterance


@one_blas_thread
def _fit_fold(name, model, data, fold, scoring, markers, saved, variant=None):
    """A worker's task: one system fitted on one fold and its test predictions.

    One BLAS thread wherever it runs (the parent, a worker, a Dask worker), so that the
    figures do not depend on ``n_jobs``. With ``scoring`` (one fold: the test
    utterances are all the scored ones) the task scores its predictions too.
    ``markers`` is a folder where the task notes that it started and finished, when
    the folder is on this machine: what names the system of a worker that dies. The
    predictions are saved in the folder ``saved`` (:func:`save_sequences`), and the
    result refers to them. With
    ``variant`` (a system of GLOBAL_VARIANCE_TWINS whose twin is ``name``), the fitted
    model also predicts with global variance, as that system.

    Returns
    -------
    list of Bunch
        The fold's result for ``name``, then for ``variant``.
    """
    _mark(markers, f"{name}.{fold}", "started")
    train, test = data.folds[fold]
    X = data.X_builtin if name in BUILTIN_ROWS and data.X_builtin is not None else data.X
    split = Bunch(
        X_train=[X[i] for i in train],
        y_train=[data.y[i] for i in train],
        X_test=[X[i] for i in test],
        y_test=[data.y[i] for i in test],
    )
    start = time.perf_counter()
    try:
        results = [Bunch(name=name, model=model, **_fit_and_predict(name, model, split))]
        results[0].seconds = time.perf_counter() - start
        if variant is not None:
            start = time.perf_counter()
            twin = copy.copy(model).set_params(global_variance="generation")
            results.append(
                Bunch(
                    name=variant, model=twin, **_predict_fitted(variant, twin, split, results[0])
                )
            )
            results[1].seconds = time.perf_counter() - start
    except ValueError as err:
        raise ValueError(
            f"{system_label(name)} could not be fitted on fold {fold + 1} of "
            f"{len(data.folds)} ({len(train)} training utterances): {err}"
        ) from err
    for result in results:
        result.fold = fold
        result.figures = {}
        if scoring is not None:
            result.figures = {
                c: _score_condition(p, scoring) for c, p in result.conditions.items()
            }
        result.conditions = {
            c: save_sequences(saved, f"{c.replace(':', '_')}.{fold}", p)
            for c, p in result.conditions.items()
        }
    _mark(markers, f"{name}.{fold}", "finished")
    return results


def _fit_and_predict(name, model, split):
    """Predictions by condition, recognition rates (HMMs), notes and omitted conditions."""
    if not isinstance(model, TrajectoryHMMRegressor):
        prediction = model.fit(split.X_train, split.y_train).predict(split.X_test)
        return dict(conditions={name: prediction}, recognition=None, notes=[], omitted={})
    prediction, oracle, rates, notes = _fit_hmm_system(name, model, split)
    conditions, omitted = {name: prediction}, {}
    if isinstance(oracle, str):
        omitted[oracle_name(name)] = oracle
    else:
        conditions[oracle_name(name)] = oracle
    return dict(conditions=conditions, recognition=rates, notes=notes, omitted=omitted)


def _predict_fitted(variant, model, split, twin):
    """The fold's predictions of a twin's fitted model as ``variant`` (global variance)."""
    conditions = {variant: model.predict(split.X_test)}
    omitted = {}
    if oracle_name(twin.name) in twin.conditions:
        conditions[oracle_name(variant)] = model.predict(
            split.X_test, labels=model.motion_labels(split.y_test)
        )
    elif oracle_name(twin.name) in twin.omitted:
        omitted[oracle_name(variant)] = twin.omitted[oracle_name(twin.name)]
    return dict(conditions=conditions, recognition=twin.recognition, notes=[], omitted=omitted)


def _fit_hmm_system(name, model, split):
    """Fit one HMM system: its recognized and oracle predictions, recognition, notes.

    The oracle is the reason it could not run (a str) when a test sentence has a class
    that no training segment had.
    """
    model.fit(split.X_train, split.y_train)
    label = system_label(name)
    notes = []
    if model.dropped_classes_:
        notes.append(f"{label}: classes {model.dropped_classes_} had no training segment.")
    if model.skipped_segments_:
        notes.append(
            f"{label}: segments shorter than n_states left out of training: "
            f"{model.skipped_segments_} (class: count)."
        )
    true_labels = model.motion_labels(split.y_test)
    recognised = model.recognize(split.X_test)
    rates = {
        score: recognition_rate(true_labels, recognised, score=score)
        for score in ("accuracy", "kappa", "balanced_accuracy")
    }
    # The recognizer that always answers the commonest training class: what to beat.
    train_frames = np.concatenate(model.motion_labels(split.y_train))
    commonest = np.bincount(train_frames).argmax()
    rates["commonest_class"] = str(model.classes_[commonest])
    rates["commonest_class_accuracy"] = float(np.mean(np.concatenate(true_labels) == commonest))
    rates["n_frames"] = int(sum(map(len, true_labels)))
    try:
        oracle = model.predict(split.X_test, labels=true_labels)
    except ValueError as err:
        oracle = f"not run: {err}"
    return model.predict(split.X_test), oracle, rates, notes


def _merged(folds, data):
    """One system's fold results as one: out-of-fold predictions in the scored order."""
    position = {int(i): p for p, i in enumerate(data.scored)}
    several = len(folds) > 1
    conditions, omitted, notes = {}, {}, []
    for result in folds:
        _, test = data.folds[result.fold]
        where = f"fold {result.fold + 1}: " if several else ""
        for condition, reason in result.omitted.items():
            omitted.setdefault(condition, where + reason)
        for condition, pred in result.conditions.items():
            gathered = conditions.setdefault(condition, [None] * len(data.scored))
            for i, p in zip(test, pred):
                gathered[position[int(i)]] = p
        notes += [where + note for note in result.notes]
    for condition in omitted:
        conditions.pop(condition, None)
    figures = folds[0].figures if not several else {}
    return Bunch(
        name=folds[0].name,
        models=[r.model for r in folds],
        conditions=conditions,
        omitted=omitted,
        figures=figures,
        recognition=_pooled_recognition([r.recognition for r in folds]),
        notes=notes,
        seconds=sum(r.seconds for r in folds),
    )


def _pooled_recognition(rates):
    """Recognition rates over folds: means weighted by frames, the commonest class's name.

    Each fold's classes are its own (K-means clusters differ from fold to fold), so
    the folds' confusion matrices are not added; their rates are averaged.
    """
    if rates[0] is None:
        return None
    if len(rates) == 1:
        return {k: v for k, v in rates[0].items() if k != "n_frames"}
    weights = np.array([r["n_frames"] for r in rates], dtype=float)
    pooled = {
        key: float(np.average([r[key] for r in rates], weights=weights))
        for key in ("accuracy", "kappa", "balanced_accuracy", "commonest_class_accuracy")
    }
    pooled["commonest_class"] = Counter(r["commonest_class"] for r in rates).most_common(1)[0][0]
    return pooled


def _mark(markers, task, event):
    if markers is not None and os.path.isdir(markers):
        Path(markers, f"{task}.{event}").touch()


def _worker_died(err, markers, tasks):
    """The error for a worker that died, naming the systems it may have been fitting."""
    running = [
        task
        for task in tasks
        if Path(markers, f"{task}.started").exists()
        and not Path(markers, f"{task}.finished").exists()
    ]
    if not running:  # a remote worker, which writes no marker here
        running = [task for task in tasks if not Path(markers, f"{task}.finished").exists()]
    names = list(dict.fromkeys(task.rsplit(".", 1)[0] for task in running))
    # With several workers busy, which of them died cannot be told: loky kills the
    # others as soon as one dies. Then all the systems in progress are named.
    which = " or ".join([", ".join(names[:-1]), names[-1]] if len(names) > 1 else names)
    reason = str(err).strip().split(". ")[0].rstrip(".") or type(err).__name__
    return WorkerDiedError(
        f"The worker process fitting {which} died before it finished ({reason}). No report "
        "was written. If it ran out of memory, run with fewer jobs (--n-jobs 1)."
    )
