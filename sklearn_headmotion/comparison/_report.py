"""The comparison's report: tables, CSV, JSON and figures."""

import csv
import json
import os
import sys

from sklearn.utils import Bunch

from .._compat import validate_params
from .._files import OutputFolder, atomic_output
from ..systems import GLOBAL_VARIANCE_TWINS
from ._scoring import COMPARED_FIGURES, REFERENCES, beyond_noise

__all__ = ["PAPER_TABLE", "format_table", "write_report"]

#: Table 1 of the paper (MSE, CCA) and its recognition rates, for reference.
#: Keyed by system name (``<name>:true-labels`` for the oracle condition); shown only
#: for the default synthetic corpus, the paper's setting.
PAPER_TABLE = {
    "hmm-graf4": (0.2987, 0.6210, 0.5551),
    "hmm-graf4:true-labels": (0.2335, 0.6403, None),
    "hmm-fine6": (0.2902, 0.6812, 0.5062),
    "hmm-fine6:true-labels": (0.2339, 0.6849, None),
    "hmm-kmeans8": (0.3198, 0.6550, 0.4709),
    "hmm-kmeans8:true-labels": (0.3047, 0.8684, None),
    "mlp-paper": (0.2794, 0.7471, None),
    "random-uniform": (0.3729, 0.3616, None),
}

#: Figures with an interval, in the order of results.csv.
FIGURES = (
    "mse_deg2",
    "mse_standardised",
    "speed_synchrony",
    "cca",
    "synchrony",
    "global_cca",
    "amplitude",
    "speed_distance",
    "acceleration_distance",
    "jerk",
    "spectrum_distance",
    "coupling_distance",
)


def _fmt(value, digits=3):
    return "-" if value is None else f"{value:.{digits}f}"


def _with_ci(row, name, digits=3):
    if row.get(name) is None:
        return "undefined" if name == "cca" else "-"
    low, high = row[f"{name}_ci"]
    return f"{row[name]:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def _marks(row):
    """Short marks for differences beyond noise from the references."""
    marks = []
    if beyond_noise(row, "mean-pose", "mse_standardised") > 0:
        marks.append("MSE below mean pose")
    if beyond_noise(row, "random-smooth", "synchrony") > 0:
        marks.append("synchrony above smooth random")
    if beyond_noise(row, "energy-timed", "speed_synchrony") > 0:
        marks.append("speed synchrony above energy-timed")
    return ", ".join(marks) or "-"


def _recognition(row):
    rates = row.get("recognition")
    if not rates:
        return "-"
    return (
        f"{rates['accuracy']:.1%} (κ {rates['kappa']:.2f}; "
        f"always {rates['commonest_class']}: {rates['commonest_class_accuracy']:.1%})"
    )


def _claims(result):
    """Whether the report claims differences beyond noise (not from a handful)."""
    return result.settings.get("beyond_noise_claimed", True)


@validate_params({"result": [Bunch]}, prefer_skip_nested_validation=True)
def format_table(result):
    """The main results as a Markdown table: timing, synchrony, naturalness, the paper's.

    Parameters
    ----------
    result : Bunch
        From :func:`run_comparison`.

    Returns
    -------
    str
        Markdown table with 95% bootstrap intervals (and, for the default synthetic
        corpus, the paper's figures alongside). A row that could not be run says why.

    Examples
    --------
    >>> from sklearn_headmotion.comparison import format_table, run_comparison
    >>> result = run_comparison(quick=True)  # doctest: +SKIP
    >>> print(format_table(result))  # doctest: +SKIP
    """
    s = result.settings
    # The paper's figures belong to its setting: the default synthetic corpus, split.
    paper_setting = (
        s["corpus"] == "synthetic" and not s["quick"] and s.get("evaluation") == "split"
    )
    header = (
        "| system | speed synchrony | synchrony above chance | amplitude | speed distance "
        "| MSE (standardized) | CCA | beyond noise | recognition |"
    )
    rule = "|---|---:|---:|---:|---:|---:|---:|---|---|"
    lines = [
        header + (" paper MSE / CCA |" if paper_setting else ""),
        rule + ("---:|" if paper_setting else ""),
    ]
    for row in result.rows:
        if row.get("omitted"):
            line = f"| {row['label']} | {row['omitted']} | - | - | - | - | - | - | - |"
        else:
            marks = _marks(row) if _claims(result) else "not claimed"
            line = (
                f"| {row['label']} | {_with_ci(row, 'speed_synchrony')} "
                f"| {_with_ci(row, 'synchrony')} | {_with_ci(row, 'amplitude', 2)} "
                f"| {_with_ci(row, 'speed_distance', 2)} | {_with_ci(row, 'mse_standardised')} "
                f"| {_with_ci(row, 'cca')} | {marks} | {_recognition(row)} |"
            )
        if paper_setting:
            paper = PAPER_TABLE.get(row["system"])
            line += f" {paper[0]:.4f} / {paper[1]:.4f} |" if paper else " - |"
        lines.append(line)
    return "\n".join(lines)


def _adaptation_text(result):
    """What adapting the built-in model changed, paired, as a paragraph (or nothing)."""
    rows = {row["system"]: row for row in result.rows}
    adapted = rows.get("builtin-natural-adapted")
    if adapted is None or adapted.get("omitted"):
        return []
    pairs = [
        (ref, label)
        for ref, label in (
            ("builtin-natural", "as shipped"),
            ("energy-timed", "the energy-timed rule"),
        )
        if ref in adapted["differences"]
    ]
    shown = [
        "{:+.3f} [{:+.3f}, {:+.3f}] against {}".format(
            *adapted["differences"][ref]["speed_synchrony"], label
        )
        for ref, label in pairs
    ]
    units = f"{result.settings['n_interval_units']} {result.settings['intervals_over']}"
    return [
        "Adapting the built-in model on the training utterances (of each fold): speed synchrony "
        f"{'; '.join(shown)} (paired differences, 95% intervals over {units}).",
        "",
    ]


def _global_variance_text(result):
    """What global variance changed in each system, paired with its twin (or nothing)."""
    rows = {row["system"]: row for row in result.rows}
    lines = []
    for variant, twin in GLOBAL_VARIANCE_TWINS.items():
        row = rows.get(variant)
        if row is None or row.get("omitted") or twin not in row["differences"]:
            continue
        change = row["differences"][twin]
        shown = ", ".join(
            "{} {:+.3f} [{:+.3f}, {:+.3f}]".format(label, *change[figure])
            for figure, label in (
                ("speed_distance", "speed distance"),
                ("speed_synchrony", "speed synchrony"),
                ("mse_standardised", "MSE"),
            )
        )
        lines.append(
            f"- {row['label']}: amplitude {_with_ci(row, 'amplitude', 2)} against "
            f"{_with_ci(rows[twin], 'amplitude', 2)} without; {shown}."
        )
    if not lines:
        return []
    units = f"{result.settings['n_interval_units']} {result.settings['intervals_over']}"
    return [
        "Global variance (the same fitted models, generating as HTS does), paired with each "
        f"system without it (differences, 95% intervals over {units}); MSE rises by "
        "design, as a person's amplitude is paid for in squared error:",
        *lines,
        "",
    ]


def _group_table(result):
    """Speed synchrony per speaker (or per fold, for one speaker), with intervals."""
    by_speaker = result.settings["n_scored_speakers"] > 1
    key, entries = ("speaker", result.per_speaker) if by_speaker else ("fold", result.per_fold)
    systems = [n for n in _group_systems(result)]
    labels = {row["system"]: row["label"] for row in result.rows}
    lines = [
        f"| {key} | utterances | " + " | ".join(labels[n] for n in systems) + " |",
        "|---|---:|" + "---:|" * len(systems),
    ]
    for entry in entries:
        cells = []
        for name in systems:
            figure = entry.get(name)
            if figure is None:
                cells.append("-")
            elif figure["ci"] is None:
                cells.append(f"{figure['value']:.3f}")
            else:
                low, high = figure["ci"]
                cells.append(f"{figure['value']:.3f} [{low:.3f}, {high:.3f}]")
        lines.append(f"| {entry[key]} | {entry['n_utterances']} | " + " | ".join(cells) + " |")
    return key, "\n".join(lines)


def _has_groups(result):
    """Whether a per-speaker (or per-fold) breakdown says more than the main table."""
    s = result.settings
    return s.get("n_scored_speakers", 1) > 1 or len(s.get("folds", ())) > 1


def _group_systems(result):
    entries = result.per_speaker or result.per_fold
    return [n for n in dict.fromkeys(k for e in entries for k in e) if n not in _GROUP_KEYS]


_GROUP_KEYS = ("speaker", "fold", "n_utterances")


def _details_table(result):
    lines = [
        "| system | speed synchrony | beat alignment | speed-energy lag (s) | MSE (deg²) "
        "| global CCA | pitch r | yaw r | roll r | acceleration distance | jerk ratio "
        "| spectrum distance | coupling distance | seconds |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    measured = [row for row in result.rows if not row.get("omitted")]
    if measured:
        truth = measured[0]
        lines.append(
            f"| recorded motion | - | {_fmt(truth['beat_alignment_truth'])} "
            f"| {_fmt(truth['speed_energy_lag_truth'], 2)} | - | - | - | - | - | - | - "
            f"| {_fmt(truth['spectrum_distance_truth'], 2)} (split half) "
            f"| {_fmt(truth['coupling_distance_truth'], 2)} (split half) | - |"
        )
    for row in result.rows:
        if row.get("omitted"):
            continue
        lines.append(
            f"| {row['label']} | {_with_ci(row, 'speed_synchrony')} "
            f"| {_fmt(row['beat_alignment'])} | {_fmt(row['speed_energy_lag'], 2)} "
            f"| {_with_ci(row, 'mse_deg2', 2)} | {_with_ci(row, 'global_cca')} "
            f"| {_fmt(row['pitch_r'])} | {_fmt(row['yaw_r'])} | {_fmt(row['roll_r'])} "
            f"| {_with_ci(row, 'acceleration_distance', 2)} | {_with_ci(row, 'jerk', 2)} "
            f"| {_with_ci(row, 'spectrum_distance', 2)} "
            f"| {_with_ci(row, 'coupling_distance', 2)} | {_fmt(row['seconds'], 1)} |"
        )
    return "\n".join(lines)


def _csv_row(row):
    values = {"system": row["system"], "label": row["label"], "omitted": row.get("omitted")}
    for name in FIGURES:
        ci = row.get(f"{name}_ci") or [None, None]
        values.update({name: row.get(name), f"{name}_low": ci[0], f"{name}_high": ci[1]})
    values.update({k: row.get(k) for k in ("pitch_r", "yaw_r", "roll_r")})
    rates = row.get("recognition") or {}
    for key in ("accuracy", "kappa", "balanced_accuracy", "commonest_class_accuracy"):
        values[f"recognition_{key}"] = rates.get(key)
    for ref in REFERENCES:
        for figure in COMPARED_FIGURES:
            key = f"{figure}_vs_{ref.replace('-', '_')}"
            compared = ref != row["system"] and not row.get("omitted")
            values[key] = beyond_noise(row, ref, figure) if compared else None
    for key in (
        "beat_alignment",
        "beat_alignment_truth",
        "speed_energy_lag",
        "speed_energy_lag_truth",
        "spectrum_distance_truth",
        "coupling_distance_truth",
    ):
        values[key] = row.get(key)
    values["cca_undefined_utterances"] = row.get("cca_undefined_utterances")
    values["seconds"] = row["seconds"]
    return values


#: The files :func:`write_report` writes into its folder (figures need matplotlib).
REPORT_FILES = (
    "results.csv",
    "results.json",
    "utterances.csv",
    "pitch_curves.png",
    "scores.png",
    "speed_synchrony_per_speaker.png",
    "report.md",
)


@validate_params(
    {"out_dir": [str, os.PathLike], "overwrite": ["boolean"], "inputs": ["array-like"]},
    prefer_skip_nested_validation=True,
)
def check_report_folder(out_dir, *, overwrite=False, inputs=()):
    """Refuse, before any work, a folder the report cannot be written in.

    Parameters
    ----------
    out_dir : str or path-like
        The report's folder.
    overwrite : bool, default=False
        Allow replacing the report files that the package wrote there before.
    inputs : list of str or path-like, default=()
        The folders and files the comparison reads (the corpus, predictions): the
        report is never written into or over them.

    Returns
    -------
    OutputFolder
        The folder, checked (see the page on model files and your recordings).

    Raises
    ------
    FileExistsError
        A report file exists and ``overwrite`` is False.
    ValueError
        The folder holds files but was not written by the package, or a report name
        there is a file the package did not write.

    Examples
    --------
    >>> import tempfile
    >>> from sklearn_headmotion.comparison import check_report_folder
    >>> folder = tempfile.TemporaryDirectory()
    >>> _ = check_report_folder(folder.name)  # an empty folder takes a report
    >>> folder.cleanup()
    """
    folder = OutputFolder(out_dir, overwrite=overwrite, inputs=inputs)
    folder.check(REPORT_FILES)
    return folder


def _write_atomically(path, text):
    """Write a whole file or nothing: a half-written report is never left behind."""
    with (
        atomic_output(path, overwrite=True) as temporary,
        open(temporary, "w", encoding="utf-8") as handle,
    ):
        handle.write(text)


@validate_params(
    {"result": [Bunch], "out_dir": [str, os.PathLike], "overwrite": ["boolean"]},
    prefer_skip_nested_validation=True,
)
def write_report(result, out_dir, *, overwrite=False):
    """Write ``report.md``, ``results.csv``, ``results.json`` and the figures.

    Figures (with matplotlib): ``pitch_curves.png``, the pitch of one test sentence, true
    and predicted by every system (the paper's Figure 4), and ``scores.png``, synchrony
    above chance against two figures of naturalness (speed-histogram distance and
    amplitude ratio) with their intervals, so that the systems that both follow the
    speech and move like a person stand out.

    Parameters
    ----------
    result : Bunch
        From :func:`run_comparison`.
    out_dir : str or path-like
        Output folder (created if needed).
    overwrite : bool, default=False
        Replace the report files that the package wrote in ``out_dir`` before; without
        it they are an error (checked before anything is written). Other files in the
        folder are never touched, and a non-empty folder the package did not write is
        refused.

    Returns
    -------
    list of str
        Paths written.

    Examples
    --------
    >>> from sklearn_headmotion.comparison import run_comparison, write_report
    >>> result = run_comparison(quick=True)  # doctest: +SKIP
    >>> write_report(result, "results/", overwrite=True)  # doctest: +SKIP
    """
    folder = check_report_folder(out_dir, overwrite=overwrite)
    written = [folder.claim(name) for name in ("results.csv", "results.json", "utterances.csv")]
    _write_csv(written[0], [_csv_row(row) for row in result.rows])
    document = {
        "settings": result.settings,
        "cca_chance": result.cca_chance,
        "timings": result.timings,
        "notes": result.notes,
        "results": result.rows,
        "per_speaker": result.per_speaker,
        "per_fold": result.per_fold,
    }
    _write_atomically(written[1], json.dumps(document, indent=2) + "\n")
    _write_csv(written[2], result.per_utterance)
    figures = _figures(result, folder)
    written += figures
    written.append(folder.claim("report.md"))
    _write_atomically(written[-1], _report_text(result, figures))
    return written


def _write_csv(path, rows):
    """A table (list of dicts with the same keys) as CSV, whole or not at all."""
    with (
        atomic_output(path, overwrite=True) as temporary,
        open(temporary, "w", encoding="utf-8", newline="") as handle,
    ):
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]) if rows else [])
        writer.writeheader()
        writer.writerows(rows)


_HOW_TO_READ = """\
How to read it. Synchrony above chance is the per-sentence CCA between the prediction and
the true motion minus the CCA of the same prediction against the true motion shifted in
time by 1/4, 1/2 and 3/4 of the sentence: zero for motion unrelated to the speech, however
smooth. Amplitude is the within-sentence standard deviation of the prediction over the
truth's (0 for a still head, 1 for the truth's); speed distance is the Hellinger distance
between the histograms of frame-to-frame speed (0 for the truth's). MSE and CCA are the
paper's scores; a still head wins MSE, and smooth curves reach a high CCA without any link
to the speech (unrelated test sentences: {chance}). Intervals are 95% bootstrap intervals
over the test sentences; "beyond noise" marks differences from the mean pose (MSE), from
smooth random motion (synchrony) and from the energy-timed rule (speed synchrony, below)
whose paired interval excludes zero. Recognition is
the frame accuracy of the recognized classes against the labeller's, with Cohen's kappa
and the accuracy of always answering the commonest training class.
"""


def _evaluation_text(s):
    """How the corpus was split and what the intervals rest on, for the report."""
    described = s.get("evaluation_description", "one train/test split")
    units, n_units = s.get("intervals_over", "utterances"), s.get("n_interval_units", s["n_test"])
    text = [
        f"Corpus: {s['corpus']}, {s['n_utterances']} utterances, {s['n_speakers']} "
        f"speaker(s); {described}"
        f"{' (quick settings)' if s['quick'] else ''}. {s['n_test']} utterances of "
        f"{s.get('n_scored_speakers', 1)} speaker(s) are scored, each predicted by models "
        "that never saw it. Head motion and features at "
        f"{s['frame_rate']:.0f} frames/s; intervals from {s['n_resamples']} bootstrap "
        f"resamples of the {n_units} scored {units}"
        + (" (whole speakers, with all their utterances)" if units == "speakers" else "")
        + "; paired differences on the same resamples."
    ]
    if not s.get("beyond_noise_claimed", True):
        text.append(
            f"The intervals rest on {n_units} {units}: too few to claim a difference "
            "beyond noise, so none is claimed (the paired intervals are in results.json)."
        )
    return " ".join(text)


def _report_text(result, figures):
    s = result.settings
    mlp = s.get("mlp")
    models = []
    if "hmm" in s:
        models.append(
            f"HMMs: {s['hmm']['n_states']} states, at most {s['hmm']['max_iter']} EM iterations."
        )
    if mlp:
        models.append(
            f"BP network: {mlp['hidden_layer_size']} tanh units, {mlp['epochs_run']} epochs "
            "of SCG" + (" (first fold)." if len(mlp["epochs_run_per_fold"]) > 1 else ".")
        )
    if "builtin-natural-adapted" in {row["system"] for row in result.rows}:
        where = "each fold's training utterances" if len(s["folds"]) > 1 else "the training set"
        models.append(
            "The built-in natural model: as shipped (never trained on this corpus), and "
            f"adapted on {where} only."
        )
    text = [
        "# Speech-driven head motion: comparison of systems",
        "",
        f"Run {s['date']} on {s['machine']}, sklearn_headmotion {s['version']}.",
        _evaluation_text(s),
        " ".join(models),
        "",
        format_table(result),
        "",
        *_adaptation_text(result),
        *_global_variance_text(result),
        _HOW_TO_READ.format(chance=_fmt(result.cca_chance)),
        "More figures. Timing, whatever the direction: speed synchrony (the correlation "
        "of the predicted and the true head speed minus its chance level against the "
        "other test sentences' speeds), beat alignment (how close the head's stops come "
        "to the speech's onsets, sigma 0.1 s; the recorded motion's own score is the "
        "reference) and the lag of the peak of the speed-energy cross-correlation "
        "(positive: the head moves before the voice). Then global CCA over pooled frames, "
        "per-angle correlation, acceleration histogram distance and jerk ratio against "
        "the truth's; rhythm: the L1 distance of the normalised velocity spectra (Welch, "
        "0-10 Hz) and the mean difference of the angles' pairwise velocity correlations, "
        "whose floors are the recorded motion's own figures between two halves of the "
        "test sentences:",
        "",
        _details_table(result),
        "",
        "The paper's figures come from 163 news sentences of a real anchor and hand "
        "labels; these come from the data above, so only the shape of the comparison "
        "is comparable.",
        "",
    ]
    if _has_groups(result):
        key, table = _group_table(result)
        text += [
            f"Speed synchrony per {key} (the mean over its utterances; the interval "
            "resamples them, none for one utterance):",
            "",
            table,
            "",
        ]
    if result.notes:
        text += ["Notes from training:", ""] + [f"- {note}" for note in result.notes] + [""]
    for fig in figures:
        text.append(f"![{os.path.basename(fig)}]({os.path.basename(fig)})")
    return "\n".join(text) + "\n"


def _pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.stderr.write(
            "matplotlib is not installed: no figures (pip install 'sklearn-headmotion[plot]').\n"
        )
        return None
    return plt


def _figures(result, folder):
    plt = _pyplot()
    if plt is None:
        return []
    figures = [_pitch_figure(plt, result, folder), _scores_figure(plt, result, folder)]
    if _has_groups(result):
        figures.append(_group_figure(plt, result, folder))
    return figures


def _save(plt, fig, path):
    with atomic_output(path, overwrite=True) as temporary:
        fig.savefig(temporary, dpi=90, format="png")
    plt.close(fig)
    return path


def _pitch_figure(plt, result, folder):
    from ..visualization import PitchCurvesDisplay

    display = PitchCurvesDisplay.from_comparison(result).plot()
    return _save(plt, display.figure_, folder.claim("pitch_curves.png"))


def _scores_figure(plt, result, folder):
    from ..visualization import ScoresDisplay

    display = ScoresDisplay.from_comparison(result).plot()
    return _save(plt, display.figure_, folder.claim("scores.png"))


def _group_figure(plt, result, folder):
    """Speed synchrony per speaker (or fold) with intervals, a marker per system."""
    by_speaker = result.settings["n_scored_speakers"] > 1
    key, entries = ("speaker", result.per_speaker) if by_speaker else ("fold", result.per_fold)
    systems = _group_systems(result)
    labels = {row["system"]: row["label"] for row in result.rows}
    fig, ax = plt.subplots(figsize=(max(6.0, 0.6 * len(entries) + 3), 4.8))
    width = 0.8 / max(len(systems), 1)
    for j, name in enumerate(systems):
        x, y, low, high = [], [], [], []
        for i, entry in enumerate(entries):
            figure = entry.get(name)
            if figure is None:
                continue
            x.append(i - 0.4 + width * (j + 0.5))
            y.append(figure["value"])
            ci = figure["ci"] or [figure["value"]] * 2
            low.append(figure["value"] - ci[0])
            high.append(ci[1] - figure["value"])
        ax.errorbar(
            x,
            y,
            yerr=[low, high],
            fmt="o",
            ms=4,
            capsize=2,
            color=f"C{j % 10}",
            label=labels[name],
        )
    ax.axhline(0.0, color="k", lw=0.8, ls="--")
    ax.set_xticks(range(len(entries)))
    ax.set_xticklabels([str(e[key]) for e in entries], rotation=45, ha="right", fontsize=7)
    ax.set_ylabel("speed synchrony (0: unrelated to the speech)")
    ax.set_title(f"Speed synchrony per {key}, 95% intervals over its utterances", fontsize=10)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return _save(plt, fig, folder.claim("speed_synchrony_per_speaker.png"))
