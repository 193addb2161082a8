"""Does --n-jobs 2 pay on two cores? The default comparison with one job and with two.

Runs ``headmotion compare`` in fresh processes, as a user does, after one warm-up run
(imports and caches warm, so that the first timed run pays no cold start):

1. the default synthetic comparison with ``--n-jobs 1`` (the baseline) and with
   ``--n-jobs 2``, alternately, each the median of 3 runs. Targets: two jobs take at
   most 0.55 of one job's time, and at most 60 s (a new user's first command in about a
   minute; the earlier targets were 0.6 and 100 s);
2. ``compare --quick --n-jobs 2``, the median of 3. Target: at most 15 s.

The figures of the two full runs must be the same (``results.json`` without the wall
times); the benchmark fails if they differ. Inside the comparison every system is fitted
in its own task on one BLAS thread, the longest first (``comparison/_run.py``).

With ``--quick``: one ``compare --quick`` with each count of jobs, no warm-up; the
figures are not the targets'.

Run: ``python benchmarks/bench_threads.py`` (about 13 minutes on 2 cores, idle).
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from _bench import REPEATS, benchmark_parser, quick_note, record_data, verdict

#: The figures of the two-job run kept in the results file (the README's table).
KEPT_FIGURES = (
    "speed_synchrony",
    "synchrony",
    "amplitude",
    "speed_distance",
    "mse_standardised",
    "cca",
)
RATIO_TARGET = 0.55
SECONDS_TARGET = 60.0
QUICK_SECONDS_TARGET = 15.0


def _compare_seconds(n_jobs, quick, out):
    """Wall time of one ``headmotion compare`` in a fresh process."""
    command = [sys.executable, "-m", "sklearn_headmotion.cli", "compare", "--quiet"]
    command += ["--n-jobs", str(n_jobs), "--out", out, "--overwrite"]
    command += ["--quick"] if quick else []
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def _figures(out):
    with open(os.path.join(out, "results.json")) as file:
        rows = json.load(file)["results"]
    return [{k: v for k, v in row.items() if k != "seconds"} for row in rows]


def _kept_figures(out):
    """Every system's main figures with their intervals, for the results file."""
    kept = []
    for row in _figures(out):
        figures = {key: row.get(key) for key in KEPT_FIGURES}
        intervals = {f"{key}_ci": row.get(f"{key}_ci") for key in KEPT_FIGURES}
        kept.append({"system": row["system"], "label": row["label"], **figures, **intervals})
    return kept


def _alternating(quick, repeats, folder):
    """Seconds of ``repeats`` runs with one job and with two, taken in turn."""
    seconds = {1: [], 2: []}
    for _ in range(repeats):
        for n_jobs in (1, 2):
            out = os.path.join(folder, f"jobs{n_jobs}")
            seconds[n_jobs].append(_compare_seconds(n_jobs, quick, out))
    same = _figures(os.path.join(folder, "jobs1")) == _figures(os.path.join(folder, "jobs2"))
    return statistics.median(seconds[1]), statistics.median(seconds[2]), same


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    print(f"CPUs: {os.cpu_count()}; load average: {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as folder:
        if not args.quick:
            _compare_seconds(2, True, os.path.join(folder, "warm-up"))
        repeats = 1 if args.quick else REPEATS
        one, two, same = _alternating(args.quick, repeats, folder)
        label = "compare --quick" if args.quick else "compare"
        print(f"{label}: --n-jobs 1 {one:.1f} s (baseline), --n-jobs 2 {two:.1f} s")
        print(f"figures identical for both counts of jobs: {same}")
        if not same:
            sys.exit("the two runs' figures differ")
        record_data("comparison", _kept_figures(os.path.join(folder, "jobs2")))
        ratio = two / one
        print(f"ratio {ratio:.2f} (target <= {RATIO_TARGET}) -> {verdict(ratio <= RATIO_TARGET)}")
        print(
            f"--n-jobs 2: {two:.1f} s (target <= {SECONDS_TARGET:.0f} s) -> "
            f"{verdict(two <= SECONDS_TARGET)}"
        )
        if args.quick:
            return
        quick_runs = [
            _compare_seconds(2, True, os.path.join(folder, "quick")) for _ in range(REPEATS)
        ]
        quick = statistics.median(quick_runs)
        print(
            f"compare --quick --n-jobs 2: {quick:.1f} s (target <= {QUICK_SECONDS_TARGET:.0f} "
            f"s) -> {verdict(quick <= QUICK_SECONDS_TARGET)}"
        )


if __name__ == "__main__":
    main()
