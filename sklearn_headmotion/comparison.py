"""The paper's comparison: trajectory HMMs over three class schemes, the BP network, baselines.

:func:`run_comparison` trains and scores every system on one train/test split of a corpus;
:func:`write_report` writes the table (Markdown, CSV, JSON) and the figures. The
``headmotion compare`` command runs both.
"""

import json
import os
import platform
import sys
import time
from datetime import datetime, timezone

import numpy as np
from sklearn.model_selection import GroupShuffleSplit
from sklearn.utils import Bunch

from ._version import __version__
from .datasets import make_talking_head_corpus
from .features import Resampler
from .metrics import canonical_correlation, recognition_rate, sequence_mse
from .models import TrajectoryHMMRegressor
from .systems import FRAME_RATE, SYSTEMS, make_features, make_system

__all__ = ["COMPARED_SYSTEMS", "PAPER_TABLE", "run_comparison", "split_corpus", "write_report"]

#: Table 1 of the paper (MSE, CCA) and its recognition rates, for reference.
PAPER_TABLE = {
    "graf4": (0.2987, 0.6210, 0.5551),
    "graf4 (true labels)": (0.2335, 0.6403, None),
    "fine6": (0.2902, 0.6812, 0.5062),
    "fine6 (true labels)": (0.2339, 0.6849, None),
    "kmeans8": (0.3198, 0.6550, 0.4709),
    "kmeans8 (true labels)": (0.3047, 0.8684, None),
    "MLP (paper)": (0.2794, 0.7471, None),
    "random (uniform)": (0.3729, 0.3616, None),
}

#: The systems compared, in the order of the report (names of :func:`make_system`).
COMPARED_SYSTEMS = (
    "hmm-graf4",
    "hmm-fine6",
    "hmm-kmeans8",
    "mlp-paper",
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

    With one speaker the last ``round(n * 30 / 163)`` utterances are the test set (for
    the default corpus: utterances 133-162, the paper's 133/30 split). With several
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
    if n < 4:
        raise ValueError(f"The corpus has {n} utterances; a train/test comparison needs 4.")
    speakers = np.asarray(corpus.speakers)
    if len(np.unique(speakers)) == 1:
        n_test = max(1, int(round(n * _TEST_SHARE)))
        return np.arange(n - n_test), np.arange(n - n_test, n)
    splitter = GroupShuffleSplit(n_splits=1, test_size=_TEST_SHARE, random_state=random_state)
    train, test = next(splitter.split(np.zeros(n), groups=speakers))
    return np.sort(train), np.sort(test)


def _scores(y_test, pred, scale):
    per_utt = canonical_correlation(y_test, pred, average=False, zero_variance=np.nan)
    defined = per_utt[np.isfinite(per_utt)]
    return {
        "mse_deg2": sequence_mse(y_test, pred),
        "mse_standardised": sequence_mse(y_test, pred, scale=scale),
        "cca": float(defined.mean()) if len(defined) else None,
        "cca_undefined_utterances": int(len(per_utt) - len(defined)),
    }


def _cca_chance_level(y_test):
    """Mean CCA between each test utterance and the true motion of the next one."""
    if len(y_test) < 2:
        return None
    values = []
    for i, a in enumerate(y_test):
        b = y_test[(i + 1) % len(y_test)]
        n = min(len(a), len(b))
        values.append(canonical_correlation([a[:n]], [b[:n]], zero_variance=np.nan))
    values = np.array(values)
    return float(np.nanmean(values))


def _fit_hmm_system(name, model, X_train, y_train, X_test, y_test):
    """Fit one HMM system; its recognised and oracle predictions, rate and notes."""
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
    rate = recognition_rate(true_labels, model.recognize(X_test))
    try:
        oracle = model.predict(X_test, labels=true_labels)
    except ValueError as err:
        oracle = None
        notes.append(f"{name} (true labels): not run: {err}")
    return model.predict(X_test), oracle, rate, notes


def _make_corpus(quick, random_state):
    if quick:
        return make_talking_head_corpus(
            n_utterances=40, duration=(4.0, 6.0), random_state=random_state
        )
    return make_talking_head_corpus(random_state=random_state)


def run_comparison(corpus=None, *, quick=False, n_jobs=None, random_state=0, progress=True):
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
    n_jobs : int, default=None
        Parallel jobs for features and HMM training (None: one, unless in a joblib
        backend context).
    random_state : int, default=0
        Seed of the corpus, the models and the speaker split.
    progress : bool, default=True
        Print progress to stderr.

    Returns
    -------
    result : Bunch
        ``rows`` (one dict of scores per system), ``predictions`` (system name -> list
        of test trajectories at 100 frames/s), ``y_test``, ``test_ids``,
        ``cca_chance``, ``notes`` (e.g. classes dropped for lack of training segments),
        ``settings`` and ``timings``.
    """
    bar = _Progress(len(COMPARED_SYSTEMS) + 2, enabled=progress)
    source = "folder" if corpus is not None else "synthetic"
    if corpus is None:
        corpus = _make_corpus(quick, random_state)
    train, test = split_corpus(corpus, random_state=random_state)
    timings = {}

    start = time.perf_counter()
    X = make_features(sr=corpus.sr, n_jobs=n_jobs).fit_transform(corpus.audio)
    y = Resampler(source_rate=corpus.frame_rate, target_rate=FRAME_RATE).fit_transform(corpus.head)
    timings["features"] = time.perf_counter() - start
    bar.step(f"audio features of {len(X)} utterances")
    X_train, y_train = [X[i] for i in train], [y[i] for i in train]
    X_test, y_test = [X[i] for i in test], [y[i] for i in test]
    scale = np.concatenate(y_train).std(axis=0)

    rows, predictions, notes, fitted = [], {}, [], {}

    def record(label, pred, recognition=None, seconds=None):
        row = {"system": label, **_scores(y_test, pred, scale), "recognition_rate": recognition}
        row["seconds"] = seconds
        rows.append(row)
        predictions[label] = pred

    for name in COMPARED_SYSTEMS:
        label = SYSTEMS[name]
        model = make_system(name, random_state=random_state, n_jobs=n_jobs, quick=quick)
        start = time.perf_counter()
        if isinstance(model, TrajectoryHMMRegressor):
            pred, oracle, rate, hmm_notes = _fit_hmm_system(
                label, model, X_train, y_train, X_test, y_test
            )
            notes += hmm_notes
            timings[label] = time.perf_counter() - start
            record(label, pred, rate, timings[label])
            if oracle is not None:
                record(f"{label} (true labels)", oracle)
        else:
            pred = model.fit(X_train, y_train).predict(X_test)
            timings[label] = time.perf_counter() - start
            record(label, pred, seconds=timings[label])
        fitted[name] = model
        bar.step(label)
    bar.step("done")
    mlp = fitted["mlp-paper"]
    return Bunch(
        rows=rows,
        predictions=predictions,
        y_test=y_test,
        test_ids=[str(corpus.utterance_ids[i]) for i in test],
        cca_chance=_cca_chance_level(y_test),
        notes=notes,
        settings={
            "corpus": source,
            "n_utterances": len(X),
            "n_train": len(train),
            "n_test": len(test),
            "n_speakers": int(len(np.unique(corpus.speakers))),
            "quick": quick,
            "random_state": random_state,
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


def _fmt(value, digits=4):
    if value is None:
        return "-"
    return f"{value:.{digits}f}"


def format_table(result):
    """The results as a Markdown table.

    Parameters
    ----------
    result : Bunch
        From :func:`run_comparison`.

    Returns
    -------
    str
        Markdown table with the paper's figures alongside.
    """
    lines = [
        "| system | MSE (deg²) | MSE (standardised) | CCA | recognition | paper MSE / CCA |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for row in result.rows:
        paper = PAPER_TABLE.get(row["system"])
        paper_text = f"{paper[0]:.4f} / {paper[1]:.4f}" if paper else "-"
        cca = _fmt(row["cca"]) if row["cca"] is not None else "undefined (constant)"
        rate = row["recognition_rate"]
        rec = f"{rate:.1%}" if rate is not None else "-"
        lines.append(
            f"| {row['system']} | {_fmt(row['mse_deg2'], 3)} | {_fmt(row['mse_standardised'])} "
            f"| {cca} | {rec} | {paper_text} |"
        )
    return "\n".join(lines)


def write_report(result, out_dir):
    """Write ``report.md``, ``results.csv``, ``results.json`` and the figures.

    Figures (with matplotlib): ``pitch_curves.png``, the pitch of one test sentence, true
    and predicted by every system (the paper's Figure 4), and ``scores.png``, CCA and
    standardised MSE per system.

    Parameters
    ----------
    result : Bunch
        From :func:`run_comparison`.
    out_dir : str or path-like
        Output folder (created if needed; files in it are overwritten).

    Returns
    -------
    list of str
        Paths written.
    """
    os.makedirs(out_dir, exist_ok=True)
    written = []
    columns = [
        "system",
        "mse_deg2",
        "mse_standardised",
        "cca",
        "cca_undefined_utterances",
        "recognition_rate",
        "seconds",
    ]
    path = os.path.join(out_dir, "results.csv")
    with open(path, "w") as handle:
        handle.write(",".join(columns) + "\n")
        for row in result.rows:
            handle.write(",".join("" if row[c] is None else str(row[c]) for c in columns) + "\n")
    written.append(path)
    path = os.path.join(out_dir, "results.json")
    with open(path, "w") as handle:
        json.dump(
            {
                "settings": result.settings,
                "cca_chance": result.cca_chance,
                "timings": result.timings,
                "results": result.rows,
            },
            handle,
            indent=2,
        )
    written.append(path)
    figures = _figures(result, out_dir)
    written += figures
    path = os.path.join(out_dir, "report.md")
    with open(path, "w") as handle:
        handle.write(_report_text(result, figures))
    written.append(path)
    return written


def _report_text(result, figures):
    s = result.settings
    chance = _fmt(result.cca_chance)
    text = [
        "# Speech-driven head motion: comparison of systems",
        "",
        f"Run {s['date']} on {s['machine']}, sklearn_headmotion {s['version']}.",
        f"Corpus: {s['corpus']}, {s['n_utterances']} utterances, {s['n_speakers']} speaker(s); "
        f"{s['n_train']} for training, {s['n_test']} for testing"
        f"{' (quick settings)' if s['quick'] else ''}. Head motion and features at "
        f"{s['frame_rate']:.0f} frames/s.",
        f"HMMs: {s['hmm']['n_states']} states, {s['hmm']['max_iter']} EM iterations. BP network: "
        f"{s['mlp']['hidden_layer_size']} tanh units, {s['mlp']['epochs_run']} epochs of SCG.",
        "",
        format_table(result),
        "",
        "MSE is the per-frame mean squared error of the three angles, averaged over test "
        "sentences; standardised divides each angle's error by its training standard "
        "deviation. CCA is the first canonical correlation between the true and the "
        "predicted trajectory of a sentence, averaged over sentences. Recognition is the "
        "frame accuracy of the recognised classes against the labeller's classes of the "
        'true motion. "true labels" systems are given those classes (the oracle).',
        "",
        f"How to read CCA: between each test sentence and the true motion of another test "
        f"sentence, unrelated to it, the mean CCA is {chance}. A smooth trajectory reaches "
        "such values without any link to the speech, so compare CCA with this chance "
        "level and with the smooth random baseline, and read it together with the MSE.",
        "",
        "The paper's figures come from 163 news sentences of a real anchor and hand "
        "labels; these come from the data above, so only the shape of the comparison "
        "is comparable.",
        "",
    ]
    if result.notes:
        text += ["Notes from training:", ""] + [f"- {note}" for note in result.notes] + [""]
    for fig in figures:
        text.append(f"![{os.path.basename(fig)}]({os.path.basename(fig)})")
    return "\n".join(text) + "\n"


def _figures(result, out_dir):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.stderr.write(
            "matplotlib is not installed: no figures (pip install 'sklearn-headmotion[plot]').\n"
        )
        return []
    written = []
    names = [row["system"] for row in result.rows]
    true = result.y_test[0]
    t = np.arange(len(true)) / FRAME_RATE
    n_cols = 2
    n_rows = int(np.ceil(len(names) / n_cols))
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(11, 1.9 * n_rows), sharex=True, sharey=True)
    for ax, name in zip(axes.ravel(), names):
        ax.plot(t, true[:, 0], color="0.3", lw=1.2, label="true")
        ax.plot(t, result.predictions[name][0][:, 0], color="C3", lw=1.2, label="predicted")
        ax.set_title(name, fontsize=9)
        ax.set_ylabel("pitch (deg)", fontsize=8)
    for ax in axes.ravel()[len(names) :]:
        ax.axis("off")
    axes.ravel()[0].legend(fontsize=8, loc="upper right")
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(f"Pitch of test sentence {result.test_ids[0]}: true and predicted", fontsize=11)
    fig.tight_layout()
    path = os.path.join(out_dir, "pitch_curves.png")
    fig.savefig(path, dpi=90)
    plt.close(fig)
    written.append(path)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    positions = np.arange(len(names))
    cca = [row["cca"] if row["cca"] is not None else 0.0 for row in result.rows]
    mse = [row["mse_standardised"] for row in result.rows]
    ax1.barh(positions, cca, color="C0")
    if result.cca_chance is not None:
        ax1.axvline(result.cca_chance, color="k", ls="--", lw=1, label="chance (unrelated pairs)")
        ax1.legend(fontsize=8, loc="lower right")
    ax1.set_yticks(positions, names, fontsize=8)
    ax1.set_xlabel("CCA (higher is better)")
    ax1.invert_yaxis()
    ax2.barh(positions, mse, color="C1")
    ax2.set_yticks(positions, names, fontsize=8)
    ax2.set_xlabel("standardised MSE (lower is better)")
    ax2.invert_yaxis()
    fig.tight_layout()
    path = os.path.join(out_dir, "scores.png")
    fig.savefig(path, dpi=90)
    plt.close(fig)
    written.append(path)
    return written
