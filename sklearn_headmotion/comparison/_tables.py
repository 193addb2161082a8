"""The reports' tables: Markdown, CSV and JSON, for the comparison and the truth-free scores.

Every table a command prints or a report writes is made here, as text; the report
modules (``_report``) write these texts into files, beside the figures that
:mod:`sklearn_headmotion.visualization`'s displays draw.
"""

import csv
import io
import json
import math

from sklearn.utils import Bunch

from .._compat import validate_params
from ..metrics._truth_free import FIGURES as TRUTH_FREE_FIGURES
from ..metrics._truth_free import RANGED_FIGURES
from ._scoring import COMPARED_FIGURES, REFERENCES, beyond_noise

__all__ = [
    "PAPER_TABLE",
    "format_table",
    "format_truth_free",
    "group_breakdown",
    "results_csv",
    "results_json",
    "truth_free_csv",
    "truth_free_json",
]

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


def fmt(value, digits=3):
    return "-" if value is None else f"{value:.{digits}f}"


def with_ci(row, name, digits=3):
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
                f"| {row['label']} | {with_ci(row, 'speed_synchrony')} "
                f"| {with_ci(row, 'synchrony')} | {with_ci(row, 'amplitude', 2)} "
                f"| {with_ci(row, 'speed_distance', 2)} | {with_ci(row, 'mse_standardised')} "
                f"| {with_ci(row, 'cca')} | {marks} | {_recognition(row)} |"
            )
        if paper_setting:
            paper = PAPER_TABLE.get(row["system"])
            line += f" {paper[0]:.4f} / {paper[1]:.4f} |" if paper else " - |"
        lines.append(line)
    return "\n".join(lines)


def group_breakdown(result):
    """Speed synchrony per speaker (or per fold, for one speaker) of a comparison.

    Returns
    -------
    key : {"speaker", "fold"}
    entries : list of dict
        One per speaker (or fold): ``key``, ``n_utterances`` and, per system,
        ``{"value": ..., "ci": [low, high] or None}``.
    systems : list of str
        The systems of the entries, in order.
    labels : dict
        Each system's label.
    """
    by_speaker = result.settings["n_scored_speakers"] > 1
    key, entries = ("speaker", result.per_speaker) if by_speaker else ("fold", result.per_fold)
    labels = {row["system"]: row["label"] for row in result.rows}
    return key, entries, _group_systems(result), labels


def group_table(result):
    """Speed synchrony per speaker (or per fold, for one speaker), with intervals."""
    key, entries, systems, labels = group_breakdown(result)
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


def has_groups(result):
    """Whether a per-speaker (or per-fold) breakdown says more than the main table."""
    s = result.settings
    return s.get("n_scored_speakers", 1) > 1 or len(s.get("folds", ())) > 1


def _group_systems(result):
    entries = result.per_speaker or result.per_fold
    return [n for n in dict.fromkeys(k for e in entries for k in e) if n not in _GROUP_KEYS]


_GROUP_KEYS = ("speaker", "fold", "n_utterances")


def details_table(result):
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
            f"| recorded motion | - | {fmt(truth['beat_alignment_truth'])} "
            f"| {fmt(truth['speed_energy_lag_truth'], 2)} | - | - | - | - | - | - | - "
            f"| {fmt(truth['spectrum_distance_truth'], 2)} (split half) "
            f"| {fmt(truth['coupling_distance_truth'], 2)} (split half) | - |"
        )
    for row in result.rows:
        if row.get("omitted"):
            continue
        lines.append(
            f"| {row['label']} | {with_ci(row, 'speed_synchrony')} "
            f"| {fmt(row['beat_alignment'])} | {fmt(row['speed_energy_lag'], 2)} "
            f"| {with_ci(row, 'mse_deg2', 2)} | {with_ci(row, 'global_cca')} "
            f"| {fmt(row['pitch_r'])} | {fmt(row['yaw_r'])} | {fmt(row['roll_r'])} "
            f"| {with_ci(row, 'acceleration_distance', 2)} | {with_ci(row, 'jerk', 2)} "
            f"| {with_ci(row, 'spectrum_distance', 2)} "
            f"| {with_ci(row, 'coupling_distance', 2)} | {fmt(row['seconds'], 1)} |"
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


#: Figure -> (column title, digits, what it says).
COLUMNS = {
    "coupling": (
        "speech coupling",
        3,
        "peak correlation of head speed with the speech's "
        "loudness 0-0.5 s later, minus the same with the other clips' speech",
    ),
    "lag": ("lag (s)", 2, "how far the head moves before the voice at that peak"),
    "amplitude": ("amplitude (deg)", 2, "within-clip standard deviation, averaged over angles"),
    "mean_frequency": ("velocity mean frequency (Hz)", 2, "centroid of the velocity spectrum"),
    "stillness": ("stillness", 3, "share of frames slower than 5 degrees/s"),
    "diversity": (
        "take diversity (deg)",
        2,
        "standard deviation across a system's takes of "
        "the same speech (<id>~<k> files), where it gave several",
    ),
    "spectrum_distance": (
        "spectrum distance",
        2,
        "L1 distance of the velocity spectrum to the reference population's (0 to 2)",
    ),
    "speed_distance": (
        "speed distance",
        2,
        "Hellinger distance of the speed histogram to the reference population's (0 to 1)",
    ),
}


def _cell(value, interval, digits):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    text = f"{value:+.{digits}f}" if digits == 3 and value < 0 else f"{value:.{digits}f}"
    if interval and not any(math.isnan(v) for v in interval):
        text += f" [{interval[0]:.{digits}f}, {interval[1]:.{digits}f}]"
    return text


def _verdict_cell(row, figure):
    """A system's figure with its interval and verdict; bold when its whole interval agrees."""
    text = _cell(row[figure], row[f"{figure}_ci"], COLUMNS[figure][1])
    verdict = row.get("verdicts", {}).get(figure)
    if text == "-" or not verdict or verdict["position"] is None:
        return text
    word = verdict["position"]
    return f"{text} **{word}**" if verdict["whole_interval"] else f"{text} {word}"


def _range_cell(reference, figure):
    real = reference.get("range", {}).get(figure)
    if not real or real["median"] is None or math.isnan(real["median"]):
        return _cell(reference.get(figure), None, COLUMNS[figure][1])
    digits = COLUMNS[figure][1]
    return f"{real['median']:.{digits}f} ({real['low']:.{digits}f} to {real['high']:.{digits}f})"


#: The "measured from" column: how each row's motion was measured.
_MEASURED_AS = {
    "video": "tracked video",
    "pose": "pose file",
    "as tracked": "pose file, as tracked",
    "video and pose": "tracked video and pose file",
}


def _measured_as(row):
    return _MEASURED_AS.get(row.get("measured"), "-")


def format_truth_free(result):
    """The table (Markdown) of every system and the real people's range, with notes.

    Parameters
    ----------
    result : Bunch
        From :func:`~sklearn_headmotion.comparison.truth_free_scores`.

    Returns
    -------
    str
    """
    titles = [title for title, _, _ in COLUMNS.values()]
    lines = ["| system | measured from | clips | " + " | ".join(titles) + " |"]
    lines.append("|---|---|---:|" + "---:|" * len(titles))
    for row in result.rows:
        cells = [_verdict_cell(row, f) for f in TRUTH_FREE_FIGURES]
        lines.append(
            f"| {row['system']} | {_measured_as(row)} | {row['n_clips']} | "
            + " | ".join(cells)
            + " |"
        )
    reference = result.reference
    cells = [_range_cell(reference, f) for f in TRUTH_FREE_FIGURES]
    speakers = reference.get("n_speakers")
    lines.append(
        f"| real people: median (range) of {speakers} speakers | tracked video | "
        f"{reference['n_clips']} | " + " | ".join(cells) + " |"
    )
    if result.differences:
        lines += ["", "Paired differences on the clips of the same speech (95% intervals):", ""]
        lines.append("| systems | clips | " + " | ".join(titles) + " |")
        lines.append("|---|---:|" + "---:|" * len(titles))
        for pair, difference in result.differences.items():
            cells = []
            for f in TRUTH_FREE_FIGURES:
                value, low, high = difference[f]
                digits = COLUMNS[f][1]
                cell = _cell(value, [low, high], digits)
                beyond = not (math.isnan(low) or low <= 0 <= high)
                cells.append(f"**{cell}**" if beyond else cell)
            lines.append(f"| {pair} | {difference['n_clips']} | " + " | ".join(cells) + " |")
        lines.append("")
        lines.append("Bold: the interval excludes zero.")
    kinds = sorted({r["kind"] for r in reference.get("range", {}).values()})
    lines += [
        "",
        "inside, below, above: each system's figure against real people's range (one "
        f"value per speaker, their clips pooled; the range is the {', '.join(kinds)}); "
        "bold: the system's whole 95% interval is there too. The real people were "
        "measured through the video tracker, so compare a pose file's row with its "
        '"as tracked" row (the tracker\'s measured effect applied) as well.',
        "",
        f"Figures at {result.frame_rate:g} frames/s; the reference population: "
        f"{reference['source']}.",
        "",
    ]
    lines += [f"- {title}: {what}" for title, _, what in COLUMNS.values()]
    return "\n".join(lines)


def truth_free_csv(result):
    """The truth-free report's CSV: one row per system, each figure, interval and verdict."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    columns = [c for f in TRUTH_FREE_FIGURES for c in (f, f"{f}_low", f"{f}_high")]
    verdicts = [c for f in RANGED_FIGURES for c in (f"{f}_verdict", f"{f}_whole_interval")]
    writer.writerow(["system", "measured", "n_clips", *columns, *verdicts])
    for row in result.rows:
        values = [v for f in TRUTH_FREE_FIGURES for v in (row[f], *row[f"{f}_ci"])]
        judged = [
            v
            for f in RANGED_FIGURES
            for v in (row["verdicts"][f]["position"], row["verdicts"][f]["whole_interval"])
        ]
        writer.writerow([row["system"], row.get("measured"), row["n_clips"], *values, *judged])
    return out.getvalue()


def json_ready(value):
    """``value`` with NaN as null (JSON has no NaN)."""
    if isinstance(value, float):
        return None if math.isnan(value) else value
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    return value


def csv_text(rows):
    """A table (a list of dicts with the same keys) as CSV text."""
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=list(rows[0]) if rows else [])
    writer.writeheader()
    writer.writerows(rows)
    return out.getvalue()


def results_csv(result):
    """The comparison's results.csv: one row per system, every figure and interval."""
    return csv_text([_csv_row(row) for row in result.rows])


def results_json(result):
    """The comparison's results.json: settings, rows, breakdowns, notes and timings."""
    document = {
        "settings": result.settings,
        "cca_chance": result.cca_chance,
        "timings": result.timings,
        "notes": result.notes,
        "results": result.rows,
        "per_speaker": result.per_speaker,
        "per_fold": result.per_fold,
    }
    return json.dumps(document, indent=2) + "\n"


def truth_free_json(result):
    """The truth-free report's JSON: rows, reference, differences, rate, omitted clips."""
    document = {
        "rows": result.rows,
        "reference": result.reference,
        "differences": result.differences,
        "frame_rate": result.frame_rate,
        "omitted": result.get("omitted", {}),
    }
    return json.dumps(json_ready(document), indent=1) + "\n"
