"""The Performance page, built from the benchmarks' results files.

Each full benchmark run writes ``benchmarks/results/<benchmark>.json`` (see
``benchmarks/_bench.py``): its date, machine, command, every line that states a target
with its verdict, and its whole output. :func:`write_performance_page` turns those files
into ``performance.rst`` when the documentation builds, one section and one table per
benchmark, so that no measured figure is copied into the documentation by hand.
"""

import json
import re
from pathlib import Path

__all__ = ["output_section", "performance_page", "worked_run", "write_performance_page"]

HERE = Path(__file__).resolve().parent
RESULTS = HERE.parent / "benchmarks" / "results"
#: Characters with a meaning in reStructuredText's inline markup.
_INLINE = re.compile(r"([\\`*|_\[\]])")

_INTRODUCTION = """\
.. _performance:

Performance
===========

Every figure of speed, memory and quality that the package states is measured by a
script in ``benchmarks/``, against a baseline measured in the same run, and each script
says of each of its targets whether it is met. A full run writes what it measured to
``benchmarks/results/<benchmark>.json`` (date, machine, command, the targets and the
whole output); this page is built from those files when the documentation builds.
Timings are medians of 3 runs on one BLAS thread unless a benchmark says otherwise;
these machines are shared, so the load average at the start and the end of each run is
shown beside it. Run one again with the command shown (``--quick`` checks that it runs
and writes nothing).
"""


def _escaped(text):
    return _INLINE.sub(r"\\\1", text)


def _indented(text, prefix="   "):
    return "\n".join(prefix + line if line.strip() else "" for line in text.splitlines())


def _run_line(record):
    machine = record["machine"]
    libraries = ", ".join(f"{name} {v}" for name, v in machine["libraries"].items())
    start, end = machine["load_average_at_start"][0], record["load_average_at_end"][0]
    commit = f", commit {record['commit']}" if record.get("commit") else ""
    return (
        f"``{record['command']}``, started {record['started']}{commit}, took "
        f"{record['seconds']:.0f} s on {machine['cpu']} ({machine['cores']} cores, "
        f"{machine['memory_gib']} GiB), load average {start:.2f} at the start and "
        f"{end:.2f} at the end; {machine['system']}, Python {machine['python']}, "
        f"{libraries}."
    )


def _section(record):
    title = f"{record['title'].rstrip('.')} (``{record['benchmark']}.py``)"
    lines = [title, "-" * len(title), "", _run_line(record), ""]
    if record["targets"]:
        met = sum(target["met"] for target in record["targets"])
        lines += [
            f"Targets met: {met} of {len(record['targets'])}.",
            "",
            ".. list-table::",
            "   :header-rows: 1",
            "   :widths: 85 15",
            "",
            "   * - measured (as the benchmark printed it)",
            "     - verdict",
        ]
        for target in record["targets"]:
            lines += [
                f"   * - {_escaped(target['line'])}",
                f"     - {'met' if target['met'] else '**not met**'}",
            ]
        lines.append("")
    lines += ["Its whole output:", "", ".. code-block:: text", "", _indented(record["output"]), ""]
    return "\n".join(lines)


def performance_page(results=RESULTS, benchmarks=None):
    """The Performance page's reStructuredText.

    Parameters
    ----------
    results : path-like
        Folder of the results files.
    benchmarks : list of str, default=None
        Every benchmark's name, so that the page lists those without a results file;
        None for the ``bench_*.py`` scripts beside ``results``.

    Returns
    -------
    str
    """
    results = Path(results)
    if benchmarks is None:
        benchmarks = sorted(p.stem for p in results.parent.glob("bench_*.py"))
    records = []
    for path in sorted(results.glob("*.json")):
        try:
            records.append(json.loads(path.read_text()))
        except (OSError, ValueError) as err:
            raise ValueError(f"{path}: not a benchmark's results file ({err})") from err
    parts = [_INTRODUCTION]
    parts += [_section(record) for record in records]
    missing = sorted(set(benchmarks) - {record["benchmark"] for record in records})
    if missing:
        heading = "Not measured at full size yet"
        parts.append(
            f"{heading}\n{'-' * len(heading)}\n\nThese benchmarks have no results file "
            "yet; ``python benchmarks/NAME.py`` writes one: "
            + ", ".join(f"``{name}``" for name in missing)
            + ".\n"
        )
    return "\n".join(parts)


def worked_run(results=RESULTS):
    """The truth-free scoring's worked run, as ``bench_truth_free.py`` last ran it."""
    path = Path(results) / "bench_truth_free.json"
    run = (
        json.loads(path.read_text()).get("data", {}).get("worked_run") if path.is_file() else None
    )
    if not run:
        return "(not run yet: python benchmarks/bench_truth_free.py writes it)\n"
    return f"$ {run['command']}\n\n{run['output']}"


def output_section(benchmark, heading, results=RESULTS):
    """The table of a benchmark's last recorded output under ``heading``: the lines from
    ``heading`` to a blank line or its ``Targets:``."""
    path = Path(results) / f"{benchmark}.json"
    if not path.is_file():
        return f"(not run yet: python benchmarks/{benchmark}.py writes it)\n"
    lines = json.loads(path.read_text())["output"].splitlines()
    starts = [i for i, line in enumerate(lines) if line.strip() == heading]
    if not starts:
        raise ValueError(f"{path}: its output has no line {heading!r}")
    section = []
    for line in lines[starts[0] :]:
        if not line.strip() or line.strip() == "Targets:":
            break
        section.append(line)
    return "\n".join(section) + "\n"


def write_performance_page(target=HERE / "performance.rst"):
    """Write the page (``performance.rst`` beside this file) from the results files, the
    worked run of the page on scoring a generator (``truth_free_run.txt``) and the model
    card's evaluation tables (``model_card_evaluation.txt``, ``model_card_refit.txt``)."""
    Path(target).write_text(performance_page())
    (HERE / "truth_free_run.txt").write_text(worked_run())
    evaluation = output_section("bench_motion", "Real clips (20 clips), leave-one-speaker-out")
    (HERE / "model_card_evaluation.txt").write_text(evaluation)
    refit = output_section("bench_real_range", "4. The built-ins refit, leave speakers out")
    (HERE / "model_card_refit.txt").write_text(refit)
