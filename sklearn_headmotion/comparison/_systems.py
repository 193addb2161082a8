"""The comparison's systems fitted, predicted and resampled side by side, one task each.

Each compared system is one task (:func:`_fit_and_resample`): fit on the training
utterances, predict the test utterances, and resample its figures on the bootstrap
resamples every system shares. The tasks run on joblib's workers (or a Dask cluster), the
longest first, each on one BLAS thread, so that the figures are the same for every
``n_jobs`` and backend; what is left to the parent is pairing the figures with the
references' (:func:`~sklearn_headmotion.comparison._scoring.score_system`).
"""

import os
import tempfile
import time
from pathlib import Path

import numpy as np
from joblib import delayed, effective_n_jobs
from sklearn.utils import Bunch

from ..metrics import recognition_rate
from ..models import TrajectoryHMMRegressor
from ..systems import SYSTEMS, make_system
from ..utils._parallel import WorkerDiedError, one_blas_thread, run_parallel, worker_death_errors
from ._scoring import oracle_name, resampled_figures, timing_figures

__all__ = ["LONGEST_FIRST", "fit_systems"]

#: The compared systems, longest fit first, so that the longest does not start last on
#: a busy worker. Seconds on the default corpus with one job (2-core machine,
#: 2026-12-21): mlp-context 62, hmm-kmeans8 16, hmm-fine6 11, hmm-graf4 10, mlp-paper 6,
#: natural 3, the others under a second.
LONGEST_FIRST = (
    "mlp-context",
    "hmm-kmeans8",
    "hmm-fine6",
    "hmm-graf4",
    "mlp-paper",
    "natural",
    "energy-timed",
    "random-smooth",
    "random-uniform",
    "mean-pose",
)


def fit_systems(names, data, scoring, *, quick, n_jobs, random_state, bar):
    """Every system fitted, predicted and resampled in parallel tasks, longest first.

    Parameters
    ----------
    names : sequence of str
        The systems, in the order of the results.
    data : Bunch
        The comparison's split (:func:`~sklearn_headmotion.comparison.split_features`).
    scoring : Bunch
        ``scale``, ``indices`` (the shared bootstrap resamples) and ``timing`` (the
        test utterances' onsets and energy).
    quick : bool
        The systems' quick settings.
    n_jobs : int or None
        Workers (at most one per system); None: joblib's backend decides.
    random_state : int
        Seed of every system.
    bar : Progress
        Stepped once per system as its result arrives.

    Returns
    -------
    list of Bunch
        Per system, in the order of ``names``: ``name``, ``model`` (fitted),
        ``conditions`` (condition name -> prediction: the system's, and its true-label
        condition for an HMM), ``figures`` (condition name -> resampled figures and
        timing figures), ``recognition``, ``notes`` and ``seconds`` (its fit and
        prediction).

    Raises
    ------
    WorkerDiedError
        If a worker dies (killed, out of memory), naming the systems in progress.
    """
    order = [name for name in LONGEST_FIRST if name in names]
    order += [name for name in names if name not in order]
    models = {name: make_system(name, random_state=random_state, quick=quick) for name in order}
    workers = None if n_jobs is None else min(effective_n_jobs(n_jobs), len(models))
    results = {}
    with tempfile.TemporaryDirectory(prefix="headmotion-workers-") as markers:
        tasks = (
            delayed(_fit_and_resample)(name, model, data, scoring, markers)
            for name, model in models.items()
        )
        with bar.working(f"training and scoring {len(models)} systems"):
            try:
                for result in run_parallel(tasks, n_jobs=workers, return_as="generator"):
                    results[result.name] = result
                    bar.step(SYSTEMS[result.name])
            except worker_death_errors() as err:
                raise _worker_died(err, markers, order) from err
    return [results[name] for name in names]


@one_blas_thread
def _fit_and_resample(name, model, data, scoring, markers):
    """A worker's task: one system fitted, its test predictions and their figures.

    One BLAS thread wherever it runs (the parent, a worker, a Dask worker), so that the
    figures do not depend on ``n_jobs``. ``markers`` is a folder where the task notes
    that it started and finished, when the folder is on this machine: what names the
    system of a worker that dies.
    """
    _mark(markers, name, "started")
    start = time.perf_counter()
    conditions, rates, notes = _fit_and_predict(name, model, data)
    seconds = time.perf_counter() - start
    figures = {
        condition: (
            resampled_figures(data.y_test, pred, scale=scoring.scale, indices=scoring.indices),
            timing_figures(pred, *scoring.timing),
        )
        for condition, pred in conditions.items()
    }
    _mark(markers, name, "finished")
    return Bunch(
        name=name,
        model=model,
        conditions=conditions,
        figures=figures,
        recognition=rates,
        notes=notes,
        seconds=seconds,
    )


def _fit_and_predict(name, model, data):
    """Predictions by condition, recognition rates (HMMs) and notes of one system."""
    if not isinstance(model, TrajectoryHMMRegressor):
        prediction = model.fit(data.X_train, data.y_train).predict(data.X_test)
        return {name: prediction}, None, []
    prediction, oracle, rates, notes = _fit_hmm_system(name, model, data)
    conditions = {name: prediction}
    if oracle is not None:
        conditions[oracle_name(name)] = oracle
    return conditions, rates, notes


def _fit_hmm_system(name, model, data):
    """Fit one HMM system: its recognized and oracle predictions, recognition, notes."""
    model.fit(data.X_train, data.y_train)
    label = SYSTEMS[name]
    notes = []
    if model.dropped_classes_:
        notes.append(f"{label}: classes {model.dropped_classes_} had no training segment.")
    if model.skipped_segments_:
        notes.append(
            f"{label}: segments shorter than n_states left out of training: "
            f"{model.skipped_segments_} (class: count)."
        )
    true_labels = model.motion_labels(data.y_test)
    recognised = model.recognize(data.X_test)
    rates = {
        score: recognition_rate(true_labels, recognised, score=score)
        for score in ("accuracy", "kappa", "balanced_accuracy")
    }
    # The recognizer that always answers the commonest training class: what to beat.
    train_frames = np.concatenate(model.motion_labels(data.y_train))
    commonest = np.bincount(train_frames).argmax()
    rates["commonest_class"] = str(model.classes_[commonest])
    rates["commonest_class_accuracy"] = float(np.mean(np.concatenate(true_labels) == commonest))
    try:
        oracle = model.predict(data.X_test, labels=true_labels)
    except ValueError as err:
        oracle = None
        notes.append(f"{label} (true labels): not run: {err}")
    return model.predict(data.X_test), oracle, rates, notes


def _mark(markers, name, event):
    if markers is not None and os.path.isdir(markers):
        Path(markers, f"{name}.{event}").touch()


def _worker_died(err, markers, names):
    """The error for a worker that died, naming the systems it may have been fitting."""
    running = [
        name
        for name in names
        if Path(markers, f"{name}.started").exists()
        and not Path(markers, f"{name}.finished").exists()
    ]
    if not running:  # a remote worker, which writes no marker here
        running = [name for name in names if not Path(markers, f"{name}.finished").exists()]
    # With several workers busy, which of them died cannot be told: loky kills the
    # others as soon as one dies. Then all the systems in progress are named.
    which = " or ".join([", ".join(running[:-1]), running[-1]] if len(running) > 1 else running)
    reason = str(err).strip().split(". ")[0].rstrip(".") or type(err).__name__
    return WorkerDiedError(
        f"The worker process fitting {which} died before it finished ({reason}). No report "
        "was written. If it ran out of memory, run with fewer jobs (--n-jobs 1)."
    )
