"""Write the README's measured tables from the benchmarks' results files.

The README shows two tables of measured figures: the default comparison's main rows
(from ``results/bench_threads.json``, the run with ``--n-jobs 2``) and what each install
weighs (from ``results/bench_install.json``). Each sits between marker comments; this
script rewrites what is between them, so that no figure is copied by hand, and
``--check`` fails when the README differs from what the results files give (a test runs
that check).

Run: ``python benchmarks/readme_tables.py [--check]``
"""

import argparse
import json
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
README = HERE.parent / "README.md"
RESULTS = HERE / "results"

#: The comparison's rows in the README: the paper's systems, the built-in model and the
#: references; the full table is in the report.
README_SYSTEMS = (
    "hmm-graf4",
    "hmm-fine6",
    "hmm-kmeans8",
    "mlp-paper",
    "builtin-natural",
    "energy-timed",
    "random-smooth",
    "mean-pose",
)
#: Column title -> (figure, digits).
COLUMNS = {
    "speed synchrony": ("speed_synchrony", 2),
    "synchrony above chance": ("synchrony", 3),
    "amplitude": ("amplitude", 2),
    "MSE (standardized)": ("mse_standardised", 2),
    "CCA": ("cca", 2),
}


def _record(name, results):
    path = Path(results) / f"{name}.json"
    return json.loads(path.read_text()) if path.is_file() else None


def _figure(row, key, digits):
    value, interval = row.get(key), row.get(f"{key}_ci")
    if value is None:
        return "undefined"
    if not interval:
        return f"{value:.{digits}f}"
    low, high = interval
    return f"{value:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def comparison_table(results=RESULTS):
    """The README's table of the default comparison, as Markdown lines."""
    record = _record("bench_threads", results)
    if record is None or "comparison" not in record.get("data", {}):
        return ["(not measured yet: `python benchmarks/bench_threads.py` writes it)"]
    rows = {row["system"]: row for row in record["data"]["comparison"]}
    lines = [
        "| system | " + " | ".join(COLUMNS) + " |",
        "|---|" + "---:|" * len(COLUMNS),
    ]
    for name in README_SYSTEMS:
        if name in rows:
            row = rows[name]
            cells = [_figure(row, key, digits) for key, digits in COLUMNS.values()]
            lines.append(f"| {row['label']} | " + " | ".join(cells) + " |")
    lines.append(
        f"| *`bench_threads.py`'s run, commit {record.get('commit') or '?'}; 95% intervals* |"
        + " |" * len(COLUMNS)
    )
    return lines


def install_table(results=RESULTS):
    """The README's table of install sizes, as Markdown lines."""
    record = _record("bench_install", results)
    if record is None or "sizes" not in record.get("data", {}):
        return ["(not measured yet: `python benchmarks/bench_install.py` writes it)"]
    lines = ["| install | for | Python | adds |", "|---|---|---|---:|"]
    for size in record["data"]["sizes"]:
        install = size["install"]
        name = "`pip install sklearn-headmotion`" if install == "core" else f"`[{install}]`"
        weight = f"{size['mb']:.0f} MB" if size["mb"] >= 1 else "< 1 MB"
        pythons = PYTHONS.get(install, PYTHONS["core"])
        lines.append(f"| {name} | {PURPOSES.get(install, '')} | {pythons} | {weight} |")
    lines.append("| *`bench_install.py`, fresh environment, each on top of the above* | | | |")
    return lines


#: What each install is for, in the README's table.
PURPOSES = {
    "core": "the estimators, metrics and every command but those below",
    "plot": "the comparison's figures (matplotlib)",
    "secure": "model files that load safely (skops)",
    "render": "rendered heads; speech from videos, M4A, AAC, Opus (PyAV)",
    "video": "head pose from talking videos (MediaPipe)",
    "cluster": "a Dask cluster as the parallel backend",
    "avatar": "poses to avatar software over VMC (python-osc)",
    "microphone": "live speech from the microphone (sounddevice; PortAudio)",
}

#: The Pythons each install supports (CI tests 3.10, 3.11 and 3.13): mediapipe 0.10.14,
#: the last release whose wheel ships the face mesh model, has no wheel for 3.13.
PYTHONS = {"core": "3.10-3.13", "video": "3.10-3.12"}

TABLES = {"comparison": comparison_table, "install": install_table}


def _pattern(name):
    return re.compile(
        rf"(<!-- {name} table: written by benchmarks/readme_tables.py -->\n)(.*?)"
        rf"(<!-- end of {name} table -->)",
        flags=re.S,
    )


def updated_readme(text, results=RESULTS):
    """``text`` (the README) with every table rewritten from the results files."""
    for name, table in TABLES.items():
        pattern = _pattern(name)
        if not pattern.search(text):
            raise ValueError(f"README.md has no markers for the {name} table")
        body = "\n".join(table(results)) + "\n"
        text = pattern.sub(lambda m, body=body: m.group(1) + body + m.group(3), text)
    return text


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="fail if README.md is stale")
    args = parser.parse_args()
    text = README.read_text()
    new = updated_readme(text)
    if args.check:
        if new != text:
            sys.exit("README.md's tables differ from benchmarks/results/: run readme_tables.py")
        return
    README.write_text(new)


if __name__ == "__main__":
    main()
