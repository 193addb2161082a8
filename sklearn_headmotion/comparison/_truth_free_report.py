"""The truth-free table as a command prints and writes it: Markdown, CSV, JSON, a figure."""

import csv
import io
import json
import math

from .._files import OutputFolder, atomic_output
from ..metrics._truth_free import FIGURES

__all__ = [
    "TRUTH_FREE_FILES",
    "format_truth_free",
    "truth_free_files",
    "write_truth_free_report",
]

#: The files a truth-free report writes (beside a report against a truth, its JSON is
#: ``truth_free.json``: ``results.json`` is that report's).
TRUTH_FREE_FILES = ("truth_free.md", "truth_free.csv", "results.json", "coupling_amplitude.png")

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


def format_truth_free(result):
    """The table (Markdown) of every system and the reference population, with notes.

    Parameters
    ----------
    result : Bunch
        From :func:`~sklearn_headmotion.comparison.truth_free_scores`.

    Returns
    -------
    str
    """
    titles = [title for title, _, _ in COLUMNS.values()]
    lines = ["| system | clips | " + " | ".join(titles) + " |"]
    lines.append("|---|---:|" + "---:|" * len(titles))
    for row in result.rows:
        cells = [_cell(row[f], row[f"{f}_ci"], COLUMNS[f][1]) for f in FIGURES]
        lines.append(f"| {row['system']} | {row['n_clips']} | " + " | ".join(cells) + " |")
    reference = result.reference
    cells = [_cell(reference.get(f), None, COLUMNS[f][1]) for f in FIGURES]
    lines.append(f"| reference population | {reference['n_clips']} | " + " | ".join(cells) + " |")
    if result.differences:
        lines += ["", "Paired differences on the clips of the same speech (95% intervals):", ""]
        lines.append("| systems | clips | " + " | ".join(titles) + " |")
        lines.append("|---|---:|" + "---:|" * len(titles))
        for pair, difference in result.differences.items():
            cells = []
            for f in FIGURES:
                value, low, high = difference[f]
                digits = COLUMNS[f][1]
                cell = _cell(value, [low, high], digits)
                beyond = not (math.isnan(low) or low <= 0 <= high)
                cells.append(f"**{cell}**" if beyond else cell)
            lines.append(f"| {pair} | {difference['n_clips']} | " + " | ".join(cells) + " |")
        lines.append("")
        lines.append("Bold: the interval excludes zero.")
    lines += [
        "",
        f"Figures at {result.frame_rate:g} frames/s; the reference population: "
        f"{reference['source']}.",
        "",
    ]
    lines += [f"- {title}: {what}" for title, _, what in COLUMNS.values()]
    return "\n".join(lines)


def _csv_text(result):
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(
        ["system", "n_clips", *[c for f in FIGURES for c in (f, f"{f}_low", f"{f}_high")]]
    )
    for row in result.rows:
        values = [v for f in FIGURES for v in (row[f], *row[f"{f}_ci"])]
        writer.writerow([row["system"], row["n_clips"], *values])
    return out.getvalue()


def _figure(result, path):
    """Every system and the reference population on coupling against amplitude."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..visualization import CouplingAmplitudeDisplay

    display = CouplingAmplitudeDisplay.from_scores(result).plot()
    display.figure_.savefig(path, dpi=120, format="png")
    plt.close(display.figure_)


def _json_ready(value):
    """``value`` with NaN as null (JSON has no NaN)."""
    if isinstance(value, float):
        return None if math.isnan(value) else value
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    return value


def truth_free_files(beside_a_truth=False):
    """The names :func:`write_truth_free_report` writes."""
    if not beside_a_truth:
        return TRUTH_FREE_FILES
    return tuple("truth_free.json" if n == "results.json" else n for n in TRUTH_FREE_FILES)


def write_truth_free_report(result, folder, *, overwrite=False, inputs=(), beside_a_truth=False):
    """Write the truth-free report into ``folder``: table, CSV, JSON and the figure.

    Parameters
    ----------
    result : Bunch
        From :func:`~sklearn_headmotion.comparison.truth_free_scores`.
    folder : str or path-like
        The output folder (the package's rules of :class:`~sklearn_headmotion._files.
        OutputFolder`: a new, empty or package-written folder).
    overwrite : bool, default=False
        Replace the files a previous report wrote there.
    inputs : iterable of path-like, default=()
        The folders read (never written into).
    beside_a_truth : bool, default=False
        The folder also holds a report against a truth (its ``results.json``): the JSON
        is then ``truth_free.json``.

    Returns
    -------
    list of str
        The files written (the figure only where matplotlib is installed).
    """
    output = OutputFolder(folder, overwrite=overwrite, inputs=inputs)
    names = truth_free_files(beside_a_truth)
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        names = names[:-1]
    output.check(names)
    texts = {
        "truth_free.md": format_truth_free(result) + "\n",
        "truth_free.csv": _csv_text(result),
        names[2]: json.dumps(
            _json_ready(
                {
                    "rows": result.rows,
                    "reference": result.reference,
                    "differences": result.differences,
                    "frame_rate": result.frame_rate,
                    "omitted": result.get("omitted", {}),
                }
            ),
            indent=1,
        )
        + "\n",
    }
    written = []
    for name in names:
        path = output.claim(name)
        with atomic_output(path, overwrite=True) as temporary:
            if name in texts:
                with open(temporary, "w") as out:
                    out.write(texts[name])
            else:
                _figure(result, temporary)
        written.append(path)
    return written
