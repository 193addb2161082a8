"""Print the user guide's tables of the paper beside a comparison's figures (RST).

Reads the ``results.json`` and ``utterances.csv`` of ``headmotion compare`` runs and
prints, per run: the paper's Table 1 (MSE / CCA) beside the package's figures without
and with global variance, the paper's Table 2 (mean opinion scores) beside the
package's measures of natural motion (amplitude, speed distance), and the paired
differences of the paper's BP network against each HMM system (MSE and CCA, 95%
percentile bootstrap over the scored utterances, 1000 resamples, seed 0).

Run: ``python scripts/paper_tables.py RUN_DIR [RUN_DIR ...]``
"""

import csv
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from sklearn_headmotion.comparison import PAPER_TABLE  # noqa: E402
from sklearn_headmotion.systems import GLOBAL_VARIANCE_TWINS, PAPER_MOS  # noqa: E402

PAPER_ROWS = (
    "hmm-graf4",
    "hmm-graf4:true-labels",
    "hmm-fine6",
    "hmm-fine6:true-labels",
    "hmm-kmeans8",
    "hmm-kmeans8:true-labels",
    "mlp-paper",
    "random-uniform",
)
VARIANT = {twin: variant for variant, twin in GLOBAL_VARIANCE_TWINS.items()}


def _variant(name):
    base, _, condition = name.partition(":")
    if base not in VARIANT:
        return None
    return VARIANT[base] + (":" + condition if condition else "")


def _ci(row, figure, digits=3):
    if row is None or row.get(figure) is None:
        return "\\-"
    low, high = row[f"{figure}_ci"]
    return f"{row[figure]:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def _table(header, rows):
    widths = [max(len(str(c)) for c in column) for column in zip(header, *rows)]
    rule = "  ".join("=" * w for w in widths)
    line = lambda cells: "  ".join(str(c).ljust(w) for c, w in zip(cells, widths))  # noqa: E731
    return "\n".join([rule, line(header), rule, *map(line, rows), rule])


def table_1(rows):
    body = []
    for name in PAPER_ROWS:
        paper = PAPER_TABLE.get(name)
        variant = rows.get(_variant(name))
        body.append(
            [
                rows[name]["label"] if name in rows else name,
                f"{paper[0]:.4f} / {paper[1]:.4f}" if paper else "\\-",
                _ci(rows.get(name), "mse_standardised"),
                _ci(rows.get(name), "cca"),
                _ci(variant, "mse_standardised"),
                _ci(variant, "cca"),
            ]
        )
    header = ["system", "paper MSE / CCA", "MSE", "CCA", "MSE with GV", "CCA with GV"]
    return _table(header, body)


def table_2(rows):
    body = []
    for name, score in PAPER_MOS.items():
        if name == "truth":
            body.append(["the recorded motion", f"{score:.2f}", "1", "0", "\\-", "\\-"])
            continue
        variant = rows.get(_variant(name))
        body.append(
            [
                rows[name]["label"],
                f"{score:.2f}",
                _ci(rows[name], "amplitude", 2),
                _ci(rows[name], "speed_distance", 2),
                _ci(variant, "amplitude", 2),
                _ci(variant, "speed_distance", 2),
            ]
        )
    header = ["system", "paper MOS", "amplitude", "speed distance", "with GV", "with GV"]
    return _table(header, body)


def network_against_hmms(utterances):
    by_system = {}
    for row in utterances:
        by_system.setdefault(row["system"], {})[row["utterance"]] = row
    network = by_system["mlp-paper"]
    ids = sorted(network)
    rng = np.random.default_rng(0)
    draws = rng.integers(0, len(ids), size=(1000, len(ids)))
    lines = []
    for name in ("hmm-graf4", "hmm-fine6", "hmm-kmeans8", *GLOBAL_VARIANCE_TWINS):
        if name not in by_system or name == "mlp-context-gv":
            continue
        cells = []
        for figure in ("mse_standardised", "cca"):
            diff = np.array(
                [float(network[u][figure]) - float(by_system[name][u][figure]) for u in ids]
            )
            means = diff[draws].mean(axis=1)
            low, high = np.percentile(means, [2.5, 97.5])
            cells.append(f"{figure} {diff.mean():+.3f} [{low:+.3f}, {high:+.3f}]")
        lines.append(f"- BP network - {name}: " + "; ".join(cells))
    return "\n".join(lines)


def run_tables(folder):
    """The three tables of one ``headmotion compare`` run's folder, as text."""
    result = json.loads(Path(folder, "results.json").read_text())
    rows = {row["system"]: row for row in result["results"] if not row.get("omitted")}
    with open(Path(folder, "utterances.csv"), newline="") as f:
        utterances = list(csv.DictReader(f))
    return "\n\n".join([table_1(rows), table_2(rows), network_against_hmms(utterances)])


def main():
    for folder in sys.argv[1:]:
        s = json.loads(Path(folder, "results.json").read_text())["settings"]
        print(f"## {folder}: {s['corpus']}, {s.get('evaluation')}, {s.get('date')}\n")
        print(run_tables(folder), "\n")


if __name__ == "__main__":
    main()
