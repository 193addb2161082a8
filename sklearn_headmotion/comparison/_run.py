"""The paper's comparison: trajectory HMMs over three class schemes, the BP network, baselines.

:func:`run_comparison` trains and scores every system on the paper's split of the
embedded corpus, or cross-validated on a corpus of one's own (:mod:`._folds`), beside
the built-in model and any other system's predictions (:func:`score_predictions`);
:func:`write_report` writes the table (Markdown, CSV, JSON) and the figures. The
``headmotion compare`` and ``headmotion score`` commands run both.
"""

import contextlib
import os
import platform
import shutil
import tempfile
import time
import weakref
from datetime import datetime, timezone
from numbers import Integral

import numpy as np
from sklearn.utils import Bunch

from .._compat import Interval, StrOptions, validate_params
from .._progress import Progress
from .._version import __version__
from ..datasets import make_talking_head_corpus
from ..features import Resampler
from ..metrics import cca_chance_level
from ..metrics._bootstrap import percentile_interval, resampling_indices
from ..models import MLPHeadRegressor, TrajectoryHMMRegressor
from ..systems import FRAME_RATE, SYSTEMS, make_features
from ..utils._parallel import N_JOBS, while_workers_start
from ._data import comparison_data, scoring_inputs
from ._folds import split_corpus
from ._saved import new_predictions_folder, save_external_predictions
from ._scoring import (
    BUILTIN_ROWS,
    PAIRED_WITH,
    REFERENCES,
    rhythm_floors,
    score_system,
    system_label,
    timing_figures,
)
from ._systems import fit_systems, score_predictions_rows

__all__ = [
    "COMPARED_SYSTEMS",
    "MAIN_SYSTEMS",
    "run_comparison",
    "score_predictions",
    "split_corpus",
    "split_features",
]


#: The systems compared, in the order of the report (names of :func:`make_system`, and
#: the built-in model of real speech as shipped and adapted).
COMPARED_SYSTEMS = (
    "hmm-graf4",
    "hmm-fine6",
    "hmm-kmeans8",
    "hmm-graf4-gv",
    "hmm-fine6-gv",
    "hmm-kmeans8-gv",
    "mlp-paper",
    "mlp-context",
    "mlp-context-gv",
    "natural",
    "builtin-natural",
    "builtin-natural-adapted",
    "energy-timed",
    "random-uniform",
    "random-smooth",
    "mean-pose",
)
#: The systems of the per-speaker table and figure (with any scored predictions).
MAIN_SYSTEMS = (
    "mlp-context",
    "natural",
    "builtin-natural",
    "builtin-natural-adapted",
    "energy-timed",
    "random-smooth",
)
#: Fewest resampled units (speakers or utterances) from which "beyond noise" is claimed:
#: a percentile bootstrap over a handful of recordings is too narrow to trust.
MIN_UNITS_FOR_CLAIMS = 10


@validate_params(
    {
        "corpus": [Bunch],
        "include_voicing": ["boolean"],
        "n_jobs": N_JOBS,
        "random_state": ["random_state"],
    },
    prefer_skip_nested_validation=True,
)
def split_features(corpus, *, include_voicing=False, n_jobs=None, random_state=0):
    """The paper's split of a corpus: features and head motion at 100 frames/s.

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

    Examples
    --------
    >>> from sklearn_headmotion import make_talking_head_corpus as make_corpus
    >>> corpus = make_corpus(n_utterances=6, n_speakers=3, duration=(2, 3), random_state=0)
    >>> from sklearn_headmotion.comparison import split_features
    >>> data = split_features(corpus)
    >>> len(data.X_train), data.X_train[0].shape[1]  # 42 audio dims at 100 frames/s
    (4, 42)
    """
    train, test = split_corpus(corpus, random_state=random_state)
    X, y = _features_and_motion(corpus, include_voicing=include_voicing, n_jobs=n_jobs)
    return Bunch(
        X_train=[X[i] for i in train],
        y_train=[y[i] for i in train],
        X_test=[X[i] for i in test],
        y_test=[y[i] for i in test],
        train=train,
        test=test,
    )


def _features_and_motion(corpus, *, include_voicing=False, n_jobs=None):
    """Every utterance's features and head motion, both at 100 frames/s."""
    X = make_features(sr=corpus.sr, include_voicing=include_voicing, n_jobs=n_jobs).fit_transform(
        corpus.audio
    )
    y = Resampler(source_rate=corpus.frame_rate, target_rate=FRAME_RATE).fit_transform(corpus.head)
    return X, y


#: What the comparison's tasks import in the workers.
_WORKER_MODULES = (
    "sklearn_headmotion.systems._corpus_cache",
    "sklearn_headmotion.comparison._systems",
)


def _features_once():
    """Features of a second of noise: librosa's compiled code loaded in a worker."""
    noise = np.random.default_rng(0).normal(size=16000).astype(np.float32)
    make_features(sr=16000).fit_transform([noise])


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


def _omitted_row(condition, reason):
    return {
        "system": condition,
        "label": system_label(condition),
        "omitted": reason,
        "differences": {},
        "recognition": None,
        "seconds": None,
    }


def _rows(systems, scoring, *, random_state):
    """One row of figures per system and condition, paired with the references."""
    figures = {key: value for system in systems for key, value in system.figures.items()}
    missing = [ref for ref in REFERENCES if ref not in figures]
    if missing:
        raise ValueError(f"the comparison's references {missing} were not run")
    truth = timing_figures(scoring.y, *scoring.timing)  # the recorded motion's own
    floors = rhythm_floors(scoring.y, random_state=random_state)
    rows = []
    for system in systems:
        for condition, pred in system.conditions.items():
            resampled, timing_row, _ = figures[condition]
            references = {ref: figures[ref][0] for ref in REFERENCES if ref != condition}
            if PAIRED_WITH.get(condition) in figures:
                references[PAIRED_WITH[condition]] = figures[PAIRED_WITH[condition]][0]
            row = {"system": condition, "label": system_label(condition)}
            row.update(score_system(scoring.y, pred, resampled, references))
            row.update(timing_row)
            row["beat_alignment_truth"] = truth["beat_alignment"]
            row["speed_energy_lag_truth"] = truth["speed_energy_lag"]
            row.update(floors)
            own = condition == system.name
            row["recognition"] = system.recognition if own else None
            row["seconds"] = system.seconds if own else None
            rows.append(row)
        rows += [_omitted_row(c, reason) for c, reason in system.omitted.items()]
    return rows


def _per_utterance(systems, data, corpus):
    """The main figures of every scored utterance and system, as table rows."""
    ids = np.asarray(corpus.utterance_ids)[data.scored]
    speakers = np.asarray(corpus.speakers)[data.scored]
    table = []
    for system in systems:
        for condition in system.conditions:
            values = system.figures[condition][2]  # computed with the condition's scores
            for k, (uid, speaker, fold) in enumerate(zip(ids, speakers, data.fold_of)):
                row = {"utterance": str(uid), "speaker": str(speaker), "fold": int(fold) + 1}
                row["system"] = condition
                row.update({name: float(v[k]) for name, v in values.items()})
                table.append(row)
    return table


def _per_group(per_utterance, key, systems, *, n_resamples, random_state):
    """Speed synchrony of ``systems`` per speaker (or fold), with intervals.

    Each group's figure is the mean of its utterances' speed synchrony; its interval
    resamples those utterances (none from one utterance).
    """
    rng = np.random.RandomState(random_state)
    groups = list(dict.fromkeys(row[key] for row in per_utterance))
    table = []
    for group in groups:
        entry = {key: group}
        for system in systems:
            values = np.array(
                [
                    r["speed_synchrony"]
                    for r in per_utterance
                    if r[key] == group and r["system"] == system
                ]
            )
            if len(values) == 0:
                continue
            ci = None
            if len(values) > 1:
                draws = resampling_indices(len(values), n_resamples, rng)
                ci = list(percentile_interval(values[draws].mean(axis=1)))
            entry[system] = {"value": float(values.mean()), "ci": ci, "n": len(values)}
        entry["n_utterances"] = max(v["n"] for k, v in entry.items() if isinstance(v, dict))
        table.append(entry)
    return table


def _settings(corpus, source, data, models, *, quick, n_resamples, random_state, evaluation):
    """What the comparison ran: corpus, folds, model settings, version, machine."""
    ids = np.asarray(corpus.utterance_ids)
    speakers = np.asarray(corpus.speakers)
    n_units = len(np.unique(speakers[data.scored])) if data.clustered else len(data.scored)
    settings = {
        "corpus": source,
        "evaluation": evaluation,
        "evaluation_description": data.description,
        "folds": [
            {"train": [str(u) for u in ids[train]], "test": [str(u) for u in ids[test]]}
            for train, test in data.folds
        ],
        "n_utterances": len(ids),
        "n_train": int(np.mean([len(train) for train, _ in data.folds])),
        "n_test": len(data.scored),
        "n_speakers": int(len(np.unique(speakers))),
        "n_scored_speakers": int(len(np.unique(speakers[data.scored]))),
        "intervals_over": "speakers" if data.clustered else "utterances",
        "n_interval_units": int(n_units),
        "beyond_noise_claimed": bool(n_units >= MIN_UNITS_FOR_CLAIMS),
        "quick": quick,
        "random_state": random_state,
        "n_resamples": n_resamples,
        "frame_rate": FRAME_RATE,
        "version": __version__,
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": f"{platform.system()} {platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}",
    }
    for name, fitted in models.items():
        first = fitted[0] if fitted else None
        if isinstance(first, TrajectoryHMMRegressor) and "hmm" not in settings:
            settings["hmm"] = {k: first.get_params()[k] for k in ("n_states", "max_iter")}
        if isinstance(first, MLPHeadRegressor) and "mlp" not in settings:
            settings["mlp"] = {
                "system": name,
                "hidden_layer_size": first.hidden_layer_size,
                "max_iter": first.max_iter,
                "epochs_run": int(first.n_iter_),
                "epochs_run_per_fold": [int(m.n_iter_) for m in fitted],
                "stop_reason": first.stop_reason_,
            }
    return settings


def _evaluation(evaluation, corpus):
    if evaluation != "auto":
        return evaluation
    return "split" if corpus is None else "cross-validation"


#: What :func:`run_comparison` and :func:`score_predictions` both take.
_SCORING_CONSTRAINTS = {
    "folds": [Interval(Integral, 2, None, closed="left"), StrOptions({"speakers"}), None],
    "n_resamples": [Interval(Integral, 1, None, closed="left")],
    "cache": [str, os.PathLike, None],
    "n_jobs": N_JOBS,
    "random_state": ["random_state"],
    "verbose": ["verbose"],
}


@validate_params(
    {
        "corpus": [Bunch, None],
        "systems": ["array-like", None],
        "predictions": [dict, None],
        "evaluation": [StrOptions({"auto", "split", "cross-validation"})],
        "quick": ["boolean"],
        **_SCORING_CONSTRAINTS,
    },
    prefer_skip_nested_validation=True,
)
def run_comparison(
    corpus=None,
    *,
    systems=None,
    predictions=None,
    evaluation="auto",
    folds=None,
    quick=False,
    n_resamples=1000,
    cache=None,
    n_jobs=None,
    random_state=0,
    verbose=1,
):
    """Train and score the paper's systems, the built-in model and others' predictions.

    Systems (built by :func:`~sklearn_headmotion.make_system`): trajectory HMMs over
    graf4, fine6 and K-means (8 clusters) classes, each with recognized classes and
    with the true classes of the test sentences (labeled by the same labeller from
    their true motion: the oracle condition); the BP network; the speech-timed
    ``natural`` system; the built-in ``natural`` model of real speech as shipped
    (``builtin-natural``, never trained on the corpus) and adapted on each fold's
    training utterances (``builtin-natural-adapted``); random head motion (uniform
    within the training range, the paper's baseline, and smooth random motion with the
    training statistics); the constant mean pose. Features: the paper's 42 audio
    dimensions at 100 frames/s, computed once; head motion resampled to 100 frames/s.

    On the embedded corpus the comparison uses the paper's split (133 sentences for
    training, 30 for testing); on a corpus of one's own it cross-validates
    (:func:`~sklearn_headmotion.comparison.comparison_folds`): folds of whole speakers
    with three or more speakers, of contiguous utterances otherwise, every utterance
    predicted once by models that never saw it. Intervals resample speakers where three
    or more are scored, utterances otherwise; paired differences use the same resamples.

    Parameters
    ----------
    corpus : Bunch, default=None
        ``audio``, ``sr``, ``head``, ``frame_rate``, ``speakers``, ``utterance_ids``
        (as from :func:`~sklearn_headmotion.datasets.load_corpus`); None generates the
        default synthetic corpus (``make_talking_head_corpus(random_state=random_state)``),
        or a small one with ``quick``.
    systems : list of str, default=None
        The systems to train (:data:`COMPARED_SYSTEMS` by default); must include the
        references ``mean-pose``, ``random-smooth`` and ``energy-timed``.
    predictions : dict of str to list of ndarray, default=None
        Other systems' predictions to score beside them: name -> one (n_frames_i, 3)
        trajectory per corpus utterance, at the corpus's ``frame_rate`` (see
        :func:`~sklearn_headmotion.comparison.read_predictions`).
    evaluation : {"auto", "split", "cross-validation"}, default="auto"
        ``"auto"``: the paper's split for the embedded corpus, cross-validation for a
        corpus given.
    folds : int >= 2, "speakers" or None, default=None
        Cross-validation's folds: None for 5 (fewer where the corpus has fewer
        speakers or utterances), ``"speakers"`` for one speaker per fold.
    quick : bool, default=False
        Small settings for a fast check: with no corpus given, 40 utterances of 4-6 s;
        the systems' ``quick`` settings (see :func:`~sklearn_headmotion.make_system`).
    n_resamples : int, default=1000
        Bootstrap resamples behind every interval.
    cache : str or path-like, default=None
        The feature cache: each utterance's features, motion and onsets are computed
        once into this folder (:func:`~sklearn_headmotion.systems.cache_corpus`) and
        read from it, memory-mapped, by the tasks that need them; a later run on the
        same corpus reuses them. With a corpus loaded with ``lazy=True`` no process
        holds the corpus's audio. None: a temporary folder, removed at the end.
    n_jobs : int, default=None
        Worker processes (-1: every core, -2: all but one, as joblib) for the features,
        then the systems' folds (fitted side by side, longest first, each on one BLAS
        thread) and then their scores. None: one, unless in a joblib backend context
        (a Dask cluster). The figures are the same for every ``n_jobs`` and backend. A
        dying worker raises :class:`~sklearn_headmotion.utils.WorkerDiedError` naming
        the system it was fitting.
    random_state : int, default=0
        Seed of the corpus, the models, the speaker split and the resamples.
    verbose : int, default=1
        Above 0, print progress to stderr (a bar on a terminal, a line per step
        otherwise); 0 is silent.

    Returns
    -------
    result : Bunch
        ``rows`` (one dict of figures per system, keyed by ``system``, the name of
        :data:`~sklearn_headmotion.SYSTEMS`, a built-in row, a name of ``predictions``
        or ``<name>:true-labels`` for the oracle condition, with its report ``label``:
        every metric with its 95% interval, the paired differences from the
        references, the recognition scores beside the commonest-class baseline; a row
        that could not be run has ``omitted``, the reason), ``predictions`` (system
        name -> list of scored trajectories at 100 frames/s), ``y_test`` (the scored
        utterances' true motion), ``test_ids``, ``test_speakers``, ``per_utterance``
        (utterance, speaker, fold, system and its main figures), ``per_speaker`` and
        ``per_fold`` (speed synchrony of :data:`MAIN_SYSTEMS` and the predictions, with
        intervals), ``cca_chance``, ``notes`` (e.g. classes dropped for lack of
        training segments), ``cache`` (the feature cache's ``folder``, utterances
        ``computed`` and ``reused``, ``bytes`` read), ``settings`` (``evaluation``,
        ``folds`` with their utterance ids, what the intervals resample, ...) and
        ``timings`` (by system name, and ``features``).

    Examples
    --------
    >>> from sklearn_headmotion.comparison import run_comparison, write_report
    >>> write_report(run_comparison(quick=True, n_jobs=2), "results/")  # doctest: +SKIP
    """
    names = list(COMPARED_SYSTEMS if systems is None else systems)
    unknown = [n for n in names if n not in SYSTEMS and n not in BUILTIN_ROWS]
    if unknown:
        raise ValueError(
            f"Unknown systems {unknown}; the systems are {[*SYSTEMS, *BUILTIN_ROWS]}."
        )
    missing = [ref for ref in REFERENCES if ref not in names]
    if missing:
        raise ValueError(f"The systems must include the references {missing}.")
    evaluation = _evaluation(evaluation, corpus)
    bar = Progress(len(names) + 2, enabled=verbose > 0)
    if corpus is None:  # the workers start while the synthetic corpus is made (seconds)
        corpus, source = while_workers_start(
            n_jobs, _WORKER_MODULES, _features_once, _comparison_corpus, None, quick, random_state
        )
    else:
        corpus, source = _comparison_corpus(corpus, quick, random_state)
    start = time.perf_counter()
    predictions_in = cache
    with contextlib.ExitStack() as stack:
        if cache is None:
            cache = stack.enter_context(
                tempfile.TemporaryDirectory(prefix="headmotion-cache-", ignore_cleanup_errors=True)
            )
        with bar.working("audio features"):
            data = comparison_data(
                corpus,
                evaluation=evaluation,
                folds=folds,
                builtin=any(n in BUILTIN_ROWS for n in names),
                cache=cache,
                n_jobs=n_jobs,
                random_state=random_state,
                verbose=verbose,
            )
        data.features_seconds = time.perf_counter() - start
        bar.step(
            f"audio features of {len(data.X)} utterances ({data.cache['computed']} computed, "
            f"{data.cache['reused']} reused)"
        )
        return _compared(
            names,
            corpus,
            data,
            predictions,
            source=source,
            quick=quick,
            n_resamples=n_resamples,
            n_jobs=n_jobs,
            random_state=random_state,
            evaluation=evaluation,
            bar=bar,
            predictions_in=predictions_in,
        )


def _compared(*args, predictions_in, **kwargs):
    """:func:`_compared_in` with a folder for the systems' predictions, which the result owns.

    The folder is in ``predictions_in`` (the feature cache the caller gave, which the
    workers of a cluster see) or the temporary folder, and is removed with the result.
    """
    saved = new_predictions_folder(predictions_in)
    try:
        result = _compared_in(*args, saved=saved, **kwargs)
    except BaseException:
        shutil.rmtree(saved, ignore_errors=True)
        raise
    weakref.finalize(result, shutil.rmtree, saved, ignore_errors=True)
    return result


def _compared_in(
    names,
    corpus,
    data,
    predictions,
    *,
    source,
    saved,
    quick,
    n_resamples,
    n_jobs,
    random_state,
    evaluation,
    bar,
):
    """The comparison once the features are in the cache: fit, predict, score."""
    external = save_external_predictions(predictions, corpus, data, names, saved)
    scoring = scoring_inputs(
        corpus, data, evaluation=evaluation, n_resamples=n_resamples, random_state=random_state
    )
    del data["onsets"]  # in the scoring inputs now; every fitting task is sent ``data``
    fitted = fit_systems(
        names,
        data,
        scoring,
        saved=saved,
        quick=quick,
        n_jobs=n_jobs,
        random_state=random_state,
        bar=bar,
    )
    with bar.working("scoring"):
        fitted += score_predictions_rows(external, scoring, n_jobs=n_jobs)
        rows = _rows(fitted, scoring, random_state=random_state)
        per_utterance = _per_utterance(fitted, data, corpus)
    bar.step("scores with bootstrap intervals")
    main = [n for n in (*MAIN_SYSTEMS, *external) if any(r["system"] == n for r in rows)]
    groups = {"n_resamples": n_resamples, "random_state": random_state}
    timings = {"features": data.features_seconds}
    timings.update({system.name: system.seconds for system in fitted if system.seconds})
    return Bunch(
        rows=rows,
        predictions={
            condition: pred for system in fitted for condition, pred in system.conditions.items()
        },
        # Views of the cache's pack: they stay readable once a temporary cache is gone.
        y_test=list(scoring.y),
        test_ids=[str(corpus.utterance_ids[i]) for i in data.scored],
        test_speakers=[str(corpus.speakers[i]) for i in data.scored],
        per_utterance=per_utterance,
        per_speaker=_per_group(per_utterance, "speaker", main, **groups),
        per_fold=_per_group(per_utterance, "fold", main, **groups),
        cca_chance=cca_chance_level(scoring.y),
        notes=[note for system in fitted for note in system.notes],
        settings=_settings(
            corpus,
            source,
            data,
            {system.name: system.models for system in fitted},
            quick=quick,
            n_resamples=n_resamples,
            random_state=random_state,
            evaluation=evaluation,
        ),
        timings=timings,
        cache=data.cache,
    )


@validate_params(
    {
        "corpus": [Bunch],
        "predictions": [dict],
        "evaluation": [StrOptions({"split", "cross-validation"})],
        **_SCORING_CONSTRAINTS,
    },
    prefer_skip_nested_validation=True,
)
def score_predictions(
    corpus,
    predictions,
    *,
    evaluation="cross-validation",
    folds=None,
    n_resamples=1000,
    random_state=0,
    n_jobs=None,
    cache=None,
    verbose=0,
):
    """Score other systems' predictions of a corpus with every figure of the comparison.

    No model of the package is trained: the predictions are scored against the
    corpus's true motion with the comparison's metrics, chance levels, intervals and
    paired differences. The differences need the three references (the mean pose,
    smooth random motion, the energy-timed rule); they are simple statistics of the
    training utterances, fitted per fold of ``evaluation`` in about a second.

    Parameters
    ----------
    corpus : Bunch
        The truth, as from :func:`~sklearn_headmotion.datasets.load_corpus`.
    predictions : dict of str to list of ndarray
        Name -> one (n_frames_i, 3) trajectory per corpus utterance, in degrees, at
        the corpus's ``frame_rate`` (:func:`~sklearn_headmotion.comparison.read_predictions`
        reads them from folders).
    evaluation : {"cross-validation", "split"}, default="cross-validation"
        How the references are fitted, as :func:`run_comparison`'s: every utterance
        is scored with cross-validation.
    folds : int >= 2, "speakers" or None, default=None
        The cross-validation's folds, as :func:`run_comparison`'s.
    n_resamples : int, default=1000
        Bootstrap resamples behind every interval.
    random_state : int, default=0
        Seed of the references and the resamples.
    n_jobs : int, default=None
        Worker processes.
    cache : str or path-like, default=None
        The feature cache folder (see :func:`run_comparison`).
    verbose : int, default=0
        Above 0, progress on stderr.

    Returns
    -------
    Bunch
        As :func:`run_comparison`'s, with a row per name of ``predictions`` beside the
        references'.

    Examples
    --------
    >>> from sklearn_headmotion import make_talking_head_corpus
    >>> from sklearn_headmotion.comparison import score_predictions
    >>> corpus = make_talking_head_corpus(n_utterances=6, duration=(3, 4), random_state=0)
    >>> result = score_predictions(corpus, {"truth": corpus.head}, n_resamples=50)
    >>> row = next(r for r in result.rows if r["system"] == "truth")
    >>> row["speed_synchrony"] > 0.5  # 1 minus the chance level of these sentences
    True
    """
    if not predictions:
        raise ValueError("No predictions to score: give at least one name -> trajectories.")
    return run_comparison(
        corpus,
        systems=list(REFERENCES),
        predictions=predictions,
        evaluation=evaluation,
        folds=folds,
        n_resamples=n_resamples,
        random_state=random_state,
        n_jobs=n_jobs,
        cache=cache,
        verbose=verbose,
    )
