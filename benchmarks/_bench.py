"""Shared by the benchmarks: the ``--quick`` option, timings, verdicts and results files.

Every benchmark has a ``--quick`` mode that runs all of its code on small inputs in
seconds (CI runs it, so that no benchmark breaks unseen; its figures are not the
targets'), and times what it measures with one BLAS thread (unless it measures
threads), reporting the median of at least :data:`REPEATS` runs.

A full run (not ``--quick``) writes what it printed to ``results/<benchmark>.json``,
with its date, machine, command and every target line with its verdict; the
documentation's Performance page is built from these files, so that no figure is
copied by hand. ``HEADMOTION_BENCH_RESULTS=DIR`` writes quick runs' files to ``DIR``
(the tests of this mechanism use it).
"""

import argparse
import atexit
import datetime
import io
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

from threadpoolctl import threadpool_limits

#: Timed runs of every measurement; the median is reported.
REPEATS = 3
# Set by quick_note: a quick run times everything once (its figures test nothing).
_quick = False


#: Where full runs write their results.
RESULTS = Path(__file__).resolve().parent / "results"
#: Named data a run adds to its results file (:func:`record_data`).
_DATA = {}
#: A verdict in a printed line (what :func:`verdict` returns); not a count of them
#: ("12 of 19 targets met.").
_VERDICT = re.compile(r"(?<![\w-])(?<!targets )(NOT met|met)(?![\w-])")


class _RecordingParser(argparse.ArgumentParser):
    """The benchmarks' parser: parsing the arguments starts the run's results record."""

    def parse_args(self, args=None, namespace=None):
        parsed = super().parse_args(args, namespace)
        _start_record(self.description, parsed)
        return parsed


class _Tee(io.TextIOBase):
    """Standard output that also keeps what was printed."""

    def __init__(self, stream):
        self.stream = stream
        self.kept = io.StringIO()

    def write(self, text):
        self.kept.write(text)
        return self.stream.write(text)

    def flush(self):
        self.stream.flush()


def target_lines(output):
    """Every line of ``output`` that states a target's verdict, and whether it is met."""
    return [
        {"line": line.strip(), "met": _VERDICT.search(line).group(1) == "met"}
        for line in output.splitlines()
        if _VERDICT.search(line)
    ]


def _machine():
    """The machine a run measured: system, CPU, cores, memory, load, libraries."""
    cpu = platform.processor()
    try:
        with open("/proc/cpuinfo") as handle:
            cpu = next(line.split(":", 1)[1].strip() for line in handle if "model name" in line)
    except (OSError, StopIteration):
        pass
    libraries = {}
    for name in ("numpy", "scipy", "sklearn", "sklearn_headmotion"):
        module = sys.modules.get(name) or __import__(name)
        libraries[name] = getattr(module, "__version__", "?")
    return {
        "system": platform.platform(),
        "python": platform.python_version(),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "memory_gib": round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30, 1),
        "load_average_at_start": [round(x, 2) for x in os.getloadavg()],
        "libraries": libraries,
    }


def _commit():
    """The checkout's commit, if the benchmarks run from one."""
    try:
        done = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=RESULTS.parent,
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() or None


def _start_record(title, args):
    """Keep what this run prints; write it to its results file when the run ends."""
    folder = os.environ.get("HEADMOTION_BENCH_RESULTS")
    if getattr(args, "quick", False) and not folder:
        return  # a quick run's figures test nothing: they replace no results
    name = Path(sys.argv[0]).stem
    record = {
        "benchmark": name,
        "title": title,
        "command": " ".join(["python", f"benchmarks/{name}.py", *sys.argv[1:]]),
        "quick": bool(getattr(args, "quick", False)),
        "started": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "commit": _commit(),
        "machine": _machine(),
    }
    tee = _Tee(sys.stdout)
    sys.stdout = tee
    start = time.perf_counter()
    crashed = []
    previous_hook = sys.excepthook

    def on_crash(kind, value, traceback):
        crashed.append(kind.__name__)
        previous_hook(kind, value, traceback)

    sys.excepthook = on_crash

    def write():
        if crashed:  # a crash is not a result: the last good one stays
            print(f"(crashed: no results written for {name})", file=sys.stderr)
            return
        output = tee.kept.getvalue()
        record["seconds"] = round(time.perf_counter() - start, 1)
        record["load_average_at_end"] = [round(x, 2) for x in os.getloadavg()]
        record["targets"] = target_lines(output)
        record["output"] = output
        record["data"] = _DATA
        target = Path(folder) if folder else RESULTS
        target.mkdir(parents=True, exist_ok=True)
        path = target / f"{name}.json"
        partial = path.with_suffix(".json.partial")
        partial.write_text(json.dumps(record, indent=1) + "\n")
        partial.replace(path)  # whole or not at all
        print(f"(results written to {path})", file=sys.__stdout__)

    atexit.register(write)


def record_data(key, value):
    """Add ``value`` (JSON-serializable) under ``key`` to this run's results file."""
    _DATA[key] = value


def benchmark_parser(doc):
    """An argument parser described by the first line of ``doc``, with ``--quick``.

    Parsing its arguments starts the run's results record (see the module's docstring).
    """
    parser = _RecordingParser(description=doc.splitlines()[0])
    parser.add_argument(
        "--quick",
        action="store_true",
        help="small inputs, in seconds: checks that the benchmark runs (CI); its figures "
        "are not the targets'",
    )
    return parser


def median_seconds(function, *, repeats=REPEATS, threads=1):
    """Median wall time of ``repeats`` calls of ``function()``, and the last result.

    BLAS is limited to ``threads`` threads while it runs (None: the library's default).
    A quick run (:func:`quick_note`) calls ``function`` once.
    """
    repeats = 1 if _quick else repeats
    times = []
    with threadpool_limits(threads):
        for _ in range(repeats):
            start = time.perf_counter()
            result = function()
            times.append(time.perf_counter() - start)
    return statistics.median(times), result


def verdict(ok):
    """``met`` or ``NOT met``."""
    return "met" if ok else "NOT met"


def quick_note(quick):
    """A line saying that a quick run's figures are not the targets'; quick timings once."""
    global _quick
    _quick = bool(quick)
    if quick:
        print("(quick run: small inputs; the figures do not test the targets)")
