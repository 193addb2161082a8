"""The paper's comparison: trajectory HMMs over three class schemes, the BP network, baselines.

:func:`run_comparison` trains and scores every system on one train/test split of a corpus;
:func:`write_report` writes the table (Markdown, CSV, JSON) and the figures. The
``headmotion compare`` command runs both.
"""

import os
import platform
import sys
import time
from datetime import datetime, timezone

import numpy as np
from sklearn.model_selection import GroupShuffleSplit
from sklearn.utils import Bunch

from .._version import __version__
from ..datasets import make_talking_head_corpus
from ..features import Resampler
from ..metrics import cca_chance_level, recognition_rate
from ..models import TrajectoryHMMRegressor
from ..systems import FRAME_RATE, SYSTEMS, make_features, make_system
from ..systems._registry import variant_of_fitted
from ._scoring import REFERENCES, score_system

__all__ = ["COMPARED_SYSTEMS", "run_comparison", "split_corpus", "split_features"]

#: The systems compared, in the order of the report (names of :func:`make_system`).
COMPARED_SYSTEMS = (
    "hmm-graf4",
    "hmm-fine6",
    "hmm-kmeans8",
    "mlp-paper",
    "mlp-context",
    "natural",
    "random-uniform",
    "random-smooth",
    "mean-pose",
)
# Test share of the paper's split: 30 of 163 sentences.
_TEST_SHARE = 30 / 163


class _Progress:
    """Step-by-step progress on stderr: a bar on a terminal, one line per step otherwise."""

    def __init__(self, n_steps, stream=None, enabled=True):
        self.n_steps, self.done, self.enabled = n_steps, 0, enabled
        self.stream = sys.stderr if stream is None else stream
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = time.perf_counter()

    def step(self, message):
        if not self.enabled:
            return
        self.done += 1
        elapsed = time.perf_counter() - self.start
        width = 24
        filled = int(width * self.done / self.n_steps)
        bar = "#" * filled + "-" * (width - filled)
        line = f"[{bar}] {self.done}/{self.n_steps} {message} ({elapsed:.0f} s)"
        if self.tty:
            self.stream.write("\r" + line.ljust(100) + ("\n" if self.done == self.n_steps else ""))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()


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


def _fit_hmm_system(name, model, X_train, y_train, X_test, y_test):
    """Fit one HMM system: its recognised and oracle predictions, recognition, notes."""
    model.fit(X_train, y_train)
    notes = []
    if model.dropped_classes_:
        notes.append(f"{name}: classes {model.dropped_classes_} had no training segment.")
    if model.skipped_segments_:
        notes.append(
            f"{name}: segments shorter than n_states left out of training: "
            f"{model.skipped_segments_} (class: count)."
        )
    true_labels = model.motion_labels(y_test)
    recognised = model.recognize(X_test)
    rates = {
        score: recognition_rate(true_labels, recognised, score=score)
        for score in ("accuracy", "kappa", "balanced_accuracy")
    }
    # The recogniser that always answers the commonest training class: what to beat.
    train_frames = np.concatenate(model.motion_labels(y_train))
    commonest = np.bincount(train_frames).argmax()
    rates["commonest_class"] = str(model.classes_[commonest])
    rates["commonest_class_accuracy"] = float(np.mean(np.concatenate(true_labels) == commonest))
    try:
        oracle = model.predict(X_test, labels=true_labels)
    except ValueError as err:
        oracle = None
        notes.append(f"{name} (true labels): not run: {err}")
    return model.predict(X_test), oracle, rates, notes


def _make_corpus(quick, random_state):
    if quick:
        return make_talking_head_corpus(
            n_utterances=40, duration=(4.0, 6.0), random_state=random_state
        )
    return make_talking_head_corpus(random_state=random_state)


def run_comparison(
    corpus=None, *, quick=False, n_resamples=1000, n_jobs=None, random_state=0, verbose=1
):
    """Train and score the paper's systems on one train/test split.

    Systems (built by :func:`~sklearn_headmotion.make_system`): trajectory HMMs over
    graf4, fine6 and K-means (8 clusters) classes, each with recognised classes and
    with the true classes of the test sentences (labelled by the same labeller from
    their true motion: the oracle condition); the BP network; random head motion
    (uniform within the training range, the paper's baseline, and smooth random motion
    with the training statistics); the constant mean pose. Features: the paper's 42
    audio dimensions at 100 frames/s; head motion resampled to 100 frames/s.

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
        Parallel jobs for features and HMM training (None: one, unless in a joblib
        backend context).
    random_state : int, default=0
        Seed of the corpus, the models and the speaker split.
    verbose : int, default=1
        Above 0, print progress to stderr (a bar on a terminal, a line per step
        otherwise); 0 is silent.

    Returns
    -------
    result : Bunch
        ``rows`` (one dict of figures per system: every metric with its 95% interval,
        the paired differences from the mean pose and from smooth random motion, the
        recognition scores beside the commonest-class baseline), ``predictions``
        (system name -> list of test trajectories at 100 frames/s), ``y_test``, ``test_ids``,
        ``cca_chance``, ``notes`` (e.g. classes dropped for lack of training segments),
        ``settings`` and ``timings``.
    """
    bar = _Progress(len(COMPARED_SYSTEMS) + 2, enabled=verbose > 0)
    source = "folder" if corpus is not None else "synthetic"
    if corpus is None:
        corpus = _make_corpus(quick, random_state)
    timings = {}
    start = time.perf_counter()
    data = split_features(corpus, n_jobs=n_jobs, random_state=random_state)
    X_train, y_train, X_test, y_test = data.X_train, data.y_train, data.X_test, data.y_test
    train, test = data.train, data.test
    timings["features"] = time.perf_counter() - start
    bar.step(f"audio features of {len(train) + len(test)} utterances")
    scale = np.concatenate(y_train).std(axis=0)

    predictions, extras, notes, fitted = {}, {}, [], {}
    for name in COMPARED_SYSTEMS:
        label = SYSTEMS[name]
        model = make_system(name, random_state=random_state, n_jobs=n_jobs, quick=quick)
        start = time.perf_counter()
        variant = variant_of_fitted(name, fitted)
        if variant is not None:
            # The same network as its sibling, generated differently: no second training.
            model = variant
            pred, oracle, rates = model.predict(X_test), None, None
            notes.append(f"{label}: the fitted network of its sibling, generated differently.")
        elif isinstance(model, TrajectoryHMMRegressor):
            pred, oracle, rates, hmm_notes = _fit_hmm_system(
                label, model, X_train, y_train, X_test, y_test
            )
            notes += hmm_notes
        else:
            pred, oracle, rates = model.fit(X_train, y_train).predict(X_test), None, None
        timings[label] = time.perf_counter() - start
        predictions[label] = pred
        extras[label] = {"recognition": rates, "seconds": timings[label]}
        if oracle is not None:
            predictions[f"{label} (true labels)"] = oracle
            extras[f"{label} (true labels)"] = {"recognition": None, "seconds": None}
        fitted[name] = model
        bar.step(label)
    references = {ref: predictions[ref] for ref in REFERENCES if ref in predictions}
    rows = []
    for label, pred in predictions.items():
        row = {"system": label}
        row.update(
            score_system(
                y_test,
                pred,
                scale=scale,
                references={k: v for k, v in references.items() if k != label},
                n_resamples=n_resamples,
                random_state=random_state,
            )
        )
        row["recognition"] = extras[label]["recognition"]
        row["seconds"] = extras[label]["seconds"]
        rows.append(row)
    bar.step("scores with bootstrap intervals")
    mlp = fitted["mlp-paper"]
    return Bunch(
        rows=rows,
        predictions=predictions,
        y_test=y_test,
        test_ids=[str(corpus.utterance_ids[i]) for i in test],
        cca_chance=cca_chance_level(y_test),
        notes=notes,
        settings={
            "corpus": source,
            "n_utterances": len(train) + len(test),
            "n_train": len(train),
            "n_test": len(test),
            "n_speakers": int(len(np.unique(corpus.speakers))),
            "quick": quick,
            "random_state": random_state,
            "n_resamples": n_resamples,
            "frame_rate": FRAME_RATE,
            "hmm": {
                key: fitted["hmm-graf4"].get_params()[key] for key in ("n_states", "max_iter")
            },
            "mlp": {
                "hidden_layer_size": mlp.hidden_layer_size,
                "max_iter": mlp.max_iter,
                "epochs_run": int(mlp.n_iter_),
                "stop_reason": mlp.stop_reason_,
            },
            "version": __version__,
            "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "machine": f"{platform.system()} {platform.machine()}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()}",
        },
        timings=timings,
    )
