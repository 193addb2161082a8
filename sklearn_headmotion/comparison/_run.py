"""The paper's comparison: trajectory HMMs over three class schemes, the BP network, baselines.

:func:`run_comparison` trains and scores every system on one train/test split of a corpus;
:func:`write_report` writes the table (Markdown, CSV, JSON) and the figures. The
``headmotion compare`` command runs both.
"""

import os
import platform
import time
from datetime import datetime, timezone
from numbers import Integral

import numpy as np
from sklearn.model_selection import GroupShuffleSplit
from sklearn.utils import Bunch

from .._compat import Interval, validate_params
from .._progress import Progress
from .._version import __version__
from ..datasets import make_talking_head_corpus
from ..features import Resampler
from ..metrics import cca_chance_level, speech_onsets
from ..metrics._bootstrap import resampling_indices
from ..models import MLPHeadRegressor, TrajectoryHMMRegressor
from ..systems import FRAME_RATE, make_features
from ..utils._parallel import N_JOBS
from ._scoring import (
    REFERENCES,
    rhythm_floors,
    score_system,
    system_label,
    timing_figures,
)
from ._systems import fit_systems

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


def _scoring_inputs(corpus, data, *, n_resamples, random_state):
    """What every system's figures need: the MSE scale, the resamples, the timing inputs.

    The bootstrap resamples are drawn once, from ``random_state``, and shared by every
    system: the paired differences pair the same resamples, whatever ran where.
    """
    names = list(make_features(sr=corpus.sr).steps[0][1].get_feature_names_out())
    energy = [x[:, names.index("log_energy")] for x in data.X_test]
    onsets = speech_onsets([corpus.audio[i] for i in data.test], sr=corpus.sr)
    return Bunch(
        scale=np.concatenate(data.y_train).std(axis=0),
        indices=resampling_indices(len(data.y_test), n_resamples, random_state),
        timing=(onsets, energy),
    )


def _rows(systems, data, scoring, *, random_state):
    """One row of figures per system and condition, paired with the references."""
    figures = {key: value for system in systems for key, value in system.figures.items()}
    missing = [ref for ref in REFERENCES if ref not in figures]
    if missing:
        raise ValueError(f"the comparison's references {missing} were not run")
    truth = timing_figures(data.y_test, *scoring.timing)  # the recorded motion's own
    floors = rhythm_floors(data.y_test, random_state=random_state)
    rows = []
    for system in systems:
        for condition, pred in system.conditions.items():
            resampled, timing_row = figures[condition]
            references = {ref: figures[ref][0] for ref in REFERENCES if ref != condition}
            row = {"system": condition, "label": system_label(condition)}
            row.update(score_system(data.y_test, pred, resampled, references))
            row.update(timing_row)
            row["beat_alignment_truth"] = truth["beat_alignment"]
            row["speed_energy_lag_truth"] = truth["speed_energy_lag"]
            row.update(floors)
            own = condition == system.name
            row["recognition"] = system.recognition if own else None
            row["seconds"] = system.seconds if own else None
            rows.append(row)
    return rows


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
    scoring = _scoring_inputs(corpus, data, n_resamples=n_resamples, random_state=random_state)
    systems = fit_systems(
        COMPARED_SYSTEMS,
        data,
        scoring,
        quick=quick,
        n_jobs=n_jobs,
        random_state=random_state,
        bar=bar,
    )
    with bar.working("scoring"):
        rows = _rows(systems, data, scoring, random_state=random_state)
    bar.step("scores with bootstrap intervals")
    timings = {"features": features_seconds}
    timings.update({system.name: system.seconds for system in systems})
    return Bunch(
        rows=rows,
        predictions={
            condition: pred for system in systems for condition, pred in system.conditions.items()
        },
        y_test=data.y_test,
        test_ids=[str(corpus.utterance_ids[i]) for i in data.test],
        cca_chance=cca_chance_level(data.y_test),
        notes=[note for system in systems for note in system.notes],
        settings=_settings(
            corpus,
            source,
            data,
            {system.name: system.model for system in systems},
            quick=quick,
            n_resamples=n_resamples,
            random_state=random_state,
        ),
        timings=timings,
    )
