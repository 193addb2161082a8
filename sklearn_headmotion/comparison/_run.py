"""The paper's comparison: trajectory HMMs over three class schemes, the BP network, baselines.

:func:`run_comparison` trains and scores every system on one train/test split of a corpus;
:func:`write_report` writes the table (Markdown, CSV, JSON) and the figures. The
``headmotion compare`` command runs both.
"""

import os
import platform
import tempfile
import time
from datetime import datetime, timezone
from numbers import Integral
from pathlib import Path

import numpy as np
from joblib import delayed, effective_n_jobs
from sklearn.model_selection import GroupShuffleSplit
from sklearn.utils import Bunch

from .._compat import Interval, validate_params
from .._progress import Progress
from .._version import __version__
from ..datasets import make_talking_head_corpus
from ..features import Resampler
from ..metrics import cca_chance_level, recognition_rate, speech_onsets
from ..metrics._bootstrap import resampling_indices
from ..models import MLPHeadRegressor, TrajectoryHMMRegressor
from ..systems import FRAME_RATE, SYSTEMS, make_features, make_system
from ..utils._parallel import (
    N_JOBS,
    WorkerDiedError,
    one_blas_thread,
    run_parallel,
    worker_death_errors,
)
from ._scoring import (
    REFERENCES,
    oracle_name,
    resampled_figures,
    rhythm_floors,
    score_system,
    system_label,
    timing_figures,
)

__all__ = ["COMPARED_SYSTEMS", "run_comparison", "split_corpus", "split_features"]


#: The systems compared, in the order of the report (names of :func:`make_system`).
COMPARED_SYSTEMS = (
    "hmm-graf4",
    "hmm-fine6",
    "hmm-kmeans8",
    "mlp-paper",
    "mlp-context",
    "natural",
    "energy-timed",
    "random-uniform",
    "random-smooth",
    "mean-pose",
)
# Test share of the paper's split: 30 of 163 sentences.
_TEST_SHARE = 30 / 163


@validate_params(
    {"corpus": [Bunch], "random_state": ["random_state"]}, prefer_skip_nested_validation=True
)
def split_corpus(corpus, random_state=0):
    """Train and test utterance indices: the paper's fixed split, or by speaker.

    With one speaker the last ``round(n * 30 / 163)`` utterances (at least two) are the
    test set (for the default corpus: utterances 133-162, the paper's 133/30 split). With several
    speakers, whole speakers are held out (about the same share of utterances), so no
    test speaker is seen in training.

    Parameters
    ----------
    corpus : Bunch
        With ``audio`` and ``speakers``.
    random_state : int, default=0
        Seeds the speaker split.

    Returns
    -------
    train, test : ndarray of int
        Utterance indices.
    """
    n = len(corpus.audio)
    if n < 6:
        raise ValueError(
            f"The corpus has {n} utterances; a train/test comparison needs at least 6 "
            "(two to test, with intervals over them, and four to train)."
        )
    speakers = np.asarray(corpus.speakers)
    if len(np.unique(speakers)) == 1:
        n_test = max(2, int(round(n * _TEST_SHARE)))
        return np.arange(n - n_test), np.arange(n - n_test, n)
    splitter = GroupShuffleSplit(n_splits=1, test_size=_TEST_SHARE, random_state=random_state)
    train, test = next(splitter.split(np.zeros(n), groups=speakers))
    return np.sort(train), np.sort(test)


@validate_params(
    {
        "corpus": [Bunch],
        "include_voicing": ["boolean"],
        "n_jobs": [Integral, None],
        "random_state": ["random_state"],
    },
    prefer_skip_nested_validation=True,
)
def split_features(corpus, *, include_voicing=False, n_jobs=None, random_state=0):
    """The comparison's data: features and head motion at 100 frames/s, split.

    Parameters
    ----------
    corpus : Bunch
        ``audio``, ``sr``, ``head``, ``frame_rate``, ``speakers`` (as from
        :func:`~sklearn_headmotion.datasets.load_corpus`).
    include_voicing : bool, default=False
        Features with the voicing probability (see
        :func:`~sklearn_headmotion.make_features`).
    n_jobs : int, default=None
        Utterances featurised in parallel.
    random_state : int, default=0
        Seeds the speaker split (see :func:`split_corpus`).

    Returns
    -------
    Bunch
        ``X_train``, ``y_train``, ``X_test``, ``y_test`` (features from
        :func:`~sklearn_headmotion.make_features`, head motion resampled to 100
        frames/s) and the utterance indices ``train``, ``test``.
    """
    train, test = split_corpus(corpus, random_state=random_state)
    X = make_features(sr=corpus.sr, include_voicing=include_voicing, n_jobs=n_jobs).fit_transform(
        corpus.audio
    )
    y = Resampler(source_rate=corpus.frame_rate, target_rate=FRAME_RATE).fit_transform(corpus.head)
    return Bunch(
        X_train=[X[i] for i in train],
        y_train=[y[i] for i in train],
        X_test=[X[i] for i in test],
        y_test=[y[i] for i in test],
        train=train,
        test=test,
    )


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


def _comparison_corpus(corpus, quick, random_state):
    """The corpus to compare on, and where it came from."""
    if corpus is not None:
        return corpus, "folder"
    if quick:
        return (
            make_talking_head_corpus(
                n_utterances=40, duration=(4.0, 6.0), random_state=random_state
            ),
            "synthetic",
        )
    return make_talking_head_corpus(random_state=random_state), "synthetic"


#: The compared systems, longest fit first, so that the longest does not start last on
#: a busy worker. Seconds on the default corpus with one job (2-core machine,
#: 2026-12-21): mlp-context 62, hmm-kmeans8 16, hmm-fine6 11, hmm-graf4 10, mlp-paper 6,
#: natural 3, the others under a second.
_LONGEST_FIRST = (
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


@one_blas_thread
def _fit_system(name, model, data, markers):
    """A worker's task: fit one system and predict the test utterances.

    One BLAS thread wherever it runs (the parent, a worker, a Dask worker), so that the
    figures do not depend on ``n_jobs``. ``markers`` is a folder where the task notes
    that it started and finished, when the folder is on this machine: what names the
    system of a worker that dies.
    """
    _mark(markers, name, "started")
    start = time.perf_counter()
    if isinstance(model, TrajectoryHMMRegressor):
        prediction, oracle, rates, notes = _fit_hmm_system(name, model, data)
    else:
        prediction = model.fit(data.X_train, data.y_train).predict(data.X_test)
        oracle, rates, notes = None, None, []
    result = Bunch(
        name=name,
        model=model,
        prediction=prediction,
        oracle=oracle,
        recognition=rates,
        notes=notes,
        seconds=time.perf_counter() - start,
    )
    _mark(markers, name, "finished")
    return result


def _mark(markers, name, event):
    if markers is not None and os.path.isdir(markers):
        Path(markers, f"{name}.{event}").touch()


def _fitted_systems(data, *, quick, n_jobs, random_state, bar):
    """Every compared system fitted in parallel workers, longest first; in report order."""
    models = {
        name: make_system(name, random_state=random_state, quick=quick) for name in _LONGEST_FIRST
    }
    workers = None if n_jobs is None else min(effective_n_jobs(n_jobs), len(models))
    results = {}
    with tempfile.TemporaryDirectory(prefix="headmotion-workers-") as markers:
        tasks = (
            delayed(_fit_system)(name, model, data, markers) for name, model in models.items()
        )
        with bar.working(f"training {len(models)} systems"):
            try:
                for result in run_parallel(tasks, n_jobs=workers, return_as="generator"):
                    results[result.name] = result
                    bar.step(SYSTEMS[result.name])
            except worker_death_errors() as err:
                raise _worker_died(err, markers, list(models)) from err
    return [results[name] for name in COMPARED_SYSTEMS]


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


def _fit_and_predict(data, *, quick, n_jobs, random_state, bar):
    """Fit every compared system; their test predictions, keyed by system name."""
    fitted, predictions, extras, notes = {}, {}, {}, []
    for result in _fitted_systems(
        data, quick=quick, n_jobs=n_jobs, random_state=random_state, bar=bar
    ):
        name = result.name
        predictions[name] = result.prediction
        extras[name] = {"recognition": result.recognition, "seconds": result.seconds}
        if result.oracle is not None:
            predictions[oracle_name(name)] = result.oracle
            extras[oracle_name(name)] = {"recognition": None, "seconds": None}
        fitted[name] = result.model
        notes += result.notes
    # Report order: each system followed by its true-label condition.
    order = [k for name in COMPARED_SYSTEMS for k in (name, oracle_name(name)) if k in predictions]
    return fitted, {k: predictions[k] for k in order}, extras, notes


def _timing_inputs(corpus, data):
    """The test utterances' speech onsets and log energy (100 frames/s)."""
    names = list(make_features(sr=corpus.sr).steps[0][1].get_feature_names_out())
    energy = [x[:, names.index("log_energy")] for x in data.X_test]
    onsets = speech_onsets([corpus.audio[i] for i in data.test], sr=corpus.sr)
    return onsets, energy


def _score(predictions, extras, data, timing, *, n_resamples, n_jobs, random_state):
    """One row of figures per system, paired with the references.

    Every system's figures are resampled once, in a task of its own (in parallel), on
    the same resamples drawn from ``random_state``, and then paired with the
    references' in the parent: the intervals do not depend on ``n_jobs``.
    """
    missing = [ref for ref in REFERENCES if ref not in predictions]
    if missing:
        raise ValueError(f"the comparison's references {missing} were not run")
    scale = np.concatenate(data.y_train).std(axis=0)
    indices = resampling_indices(len(data.y_test), n_resamples, random_state)
    tasks = (
        delayed(_resampled_system)(data.y_test, pred, timing, scale=scale, indices=indices)
        for pred in predictions.values()
    )
    workers = None if n_jobs is None else min(effective_n_jobs(n_jobs), len(predictions))
    resampled = dict(zip(predictions, run_parallel(tasks, n_jobs=workers)))
    truth = timing_figures(data.y_test, *timing)  # the recorded motion's own
    floors = rhythm_floors(data.y_test, random_state=random_state)
    rows = []
    for name, pred in predictions.items():
        figures, timing_row = resampled[name]
        references = {ref: resampled[ref][0] for ref in REFERENCES if ref != name}
        row = {"system": name, "label": system_label(name)}
        row.update(score_system(data.y_test, pred, figures, references))
        row.update(timing_row)
        row["beat_alignment_truth"] = truth["beat_alignment"]
        row["speed_energy_lag_truth"] = truth["speed_energy_lag"]
        row.update(floors)
        row.update(extras[name])
        rows.append(row)
    return rows


@one_blas_thread
def _resampled_system(y_test, pred, timing, *, scale, indices):
    """A worker's task: one system's resampled figures, and its timing figures."""
    return resampled_figures(y_test, pred, scale=scale, indices=indices), timing_figures(
        pred, *timing
    )


def _settings(corpus, source, data, fitted, *, quick, n_resamples, random_state):
    """What the comparison ran: corpus, split, model settings, version, machine."""
    train, test = data.train, data.test
    settings = {
        "corpus": source,
        "n_utterances": len(train) + len(test),
        "n_train": len(train),
        "n_test": len(test),
        "n_speakers": int(len(np.unique(corpus.speakers))),
        "quick": quick,
        "random_state": random_state,
        "n_resamples": n_resamples,
        "frame_rate": FRAME_RATE,
        "version": __version__,
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": f"{platform.system()} {platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}",
    }
    for name, model in fitted.items():
        if isinstance(model, TrajectoryHMMRegressor) and "hmm" not in settings:
            settings["hmm"] = {k: model.get_params()[k] for k in ("n_states", "max_iter")}
        if isinstance(model, MLPHeadRegressor) and "mlp" not in settings:
            settings["mlp"] = {
                "system": name,
                "hidden_layer_size": model.hidden_layer_size,
                "max_iter": model.max_iter,
                "epochs_run": int(model.n_iter_),
                "stop_reason": model.stop_reason_,
            }
    return settings


@validate_params(
    {
        "corpus": [Bunch, None],
        "quick": ["boolean"],
        "n_resamples": [Interval(Integral, 1, None, closed="left")],
        "n_jobs": N_JOBS,
        "random_state": ["random_state"],
        "verbose": ["verbose"],
    },
    prefer_skip_nested_validation=True,
)
def run_comparison(
    corpus=None, *, quick=False, n_resamples=1000, n_jobs=None, random_state=0, verbose=1
):
    """Train and score the paper's systems on one train/test split.

    Systems (built by :func:`~sklearn_headmotion.make_system`): trajectory HMMs over
    graf4, fine6 and K-means (8 clusters) classes, each with recognized classes and
    with the true classes of the test sentences (labeled by the same labeller from
    their true motion: the oracle condition); the BP network; random head motion
    (uniform within the training range, the paper's baseline, and smooth random motion
    with the training statistics); the constant mean pose. Features: the paper's 42
    audio dimensions at 100 frames/s; head motion resampled to 100 frames/s. The steps
    read as the experiment: corpus, features, fit and predict, score.

    Parameters
    ----------
    corpus : Bunch, default=None
        ``audio``, ``sr``, ``head``, ``frame_rate``, ``speakers``, ``utterance_ids``
        (as from :func:`~sklearn_headmotion.datasets.load_corpus`); None generates the
        default synthetic corpus (``make_talking_head_corpus(random_state=random_state)``),
        or a small one with ``quick``.
    quick : bool, default=False
        Small settings for a fast check: with no corpus given, 40 utterances of 4-6 s;
        the systems' ``quick`` settings (see :func:`~sklearn_headmotion.make_system`).
    n_resamples : int, default=1000
        Bootstrap resamples of the test utterances behind every interval.
    n_jobs : int, default=None
        Worker processes (-1: one per core) for the features, then the systems (fitted
        side by side, longest first, each on one BLAS thread) and then their scores.
        None: one, unless in a joblib backend context (a Dask cluster). The figures are
        the same for every ``n_jobs`` and backend. A worker that dies (killed, out of
        memory) raises :class:`~sklearn_headmotion.utils.WorkerDiedError` naming the
        system it was fitting.
    random_state : int, default=0
        Seed of the corpus, the models and the speaker split.
    verbose : int, default=1
        Above 0, print progress to stderr (a bar on a terminal, a line per step
        otherwise); 0 is silent.

    Returns
    -------
    result : Bunch
        ``rows`` (one dict of figures per system, keyed by ``system``, the name of
        :data:`~sklearn_headmotion.SYSTEMS` or ``<name>:true-labels`` for the oracle
        condition, with its report ``label``: every metric with its 95% interval, the
        paired differences from the references, the recognition scores beside the
        commonest-class baseline), ``predictions`` (system name -> list of test
        trajectories at 100 frames/s), ``y_test``, ``test_ids``, ``cca_chance``,
        ``notes`` (e.g. classes dropped for lack of training segments), ``settings``
        and ``timings`` (by system name, and ``features``).
    """
    bar = Progress(len(COMPARED_SYSTEMS) + 2, enabled=verbose > 0)
    corpus, source = _comparison_corpus(corpus, quick, random_state)
    start = time.perf_counter()
    with bar.working("audio features"):
        data = split_features(corpus, n_jobs=n_jobs, random_state=random_state)
    features_seconds = time.perf_counter() - start
    bar.step(f"audio features of {len(data.train) + len(data.test)} utterances")
    fitted, predictions, extras, notes = _fit_and_predict(
        data, quick=quick, n_jobs=n_jobs, random_state=random_state, bar=bar
    )
    with bar.working("scoring"):
        rows = _score(
            predictions,
            extras,
            data,
            _timing_inputs(corpus, data),
            n_resamples=n_resamples,
            n_jobs=n_jobs,
            random_state=random_state,
        )
    bar.step("scores with bootstrap intervals")
    timings = {"features": features_seconds}
    timings.update({name: extras[name]["seconds"] for name in COMPARED_SYSTEMS})
    return Bunch(
        rows=rows,
        predictions=predictions,
        y_test=data.y_test,
        test_ids=[str(corpus.utterance_ids[i]) for i in data.test],
        cca_chance=cca_chance_level(data.y_test),
        notes=notes,
        settings=_settings(
            corpus,
            source,
            data,
            fitted,
            quick=quick,
            n_resamples=n_resamples,
            random_state=random_state,
        ),
        timings=timings,
    )
