"""Does --n-jobs 2 pay on two cores? The default comparison with one job and with two.

Runs ``headmotion compare`` in fresh processes, as a user does, after one warm-up run
(imports and caches warm, so that the first timed run pays no cold start):

1. the default synthetic comparison with ``--n-jobs 1`` (the baseline), with
   ``--n-jobs 2``, and with ``--n-jobs 2`` on the code of ``--baseline REV`` (a git
   worktree of that commit, default the code before mlp-context trained by
   mini-batches), in turn, each the median of 3 runs. Targets: two jobs take at
   most 0.55 of one job's time, and at most 60 s (a new user's first command in about a
   minute; the earlier targets were 0.6 and 100 s);
2. ``compare --quick --n-jobs 2``, the median of 3. Target: at most 15 s.

The figures of the two full runs must be the same (``results.json`` without the wall
times); the benchmark fails if they differ. Inside the comparison every system is fitted
in its own task on one BLAS thread, the longest first (``comparison/_run.py``).

With ``--quick``: one ``compare --quick`` with each count of jobs, no warm-up; the
figures are not the targets'.

Run: ``python benchmarks/bench_threads.py [--baseline REV]`` (about 15 minutes on 2 cores, idle).
"""

import contextlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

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
#: The code before mlp-context trained by mini-batches (the A/B's other side).
BASELINE = "ffd393f"
ROOT = Path(__file__).resolve().parents[1]


def _compare_seconds(n_jobs, quick, out, source=None):
    """Wall time of one ``headmotion compare`` in a fresh process.

    ``source``: a folder holding another version of the package, imported instead of
    the installed one (a worktree of the baseline commit).
    """
    command = [sys.executable, "-m", "sklearn_headmotion.cli", "compare", "--quiet"]
    command += ["--n-jobs", str(n_jobs), "--out", out, "--overwrite"]
    command += ["--quick"] if quick else []
    env = dict(os.environ, PYTHONPATH=source) if source else None
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, env=env)
    return time.perf_counter() - start


@contextlib.contextmanager
def _baseline_source(revision):
    """A worktree of ``revision`` (None without git or a revision), removed after."""
    if revision is None:
        yield None
        return
    folder = tempfile.mkdtemp(prefix="headmotion-baseline-")
    add = ["git", "-C", str(ROOT), "worktree", "add", "--detach", folder, revision]
    if subprocess.run(add, capture_output=True).returncode != 0:
        print(f"baseline {revision}: not a commit of a git checkout here; not timed")
        os.rmdir(folder)
        yield None
        return
    try:
        found = subprocess.run(
            [sys.executable, "-c", "import sklearn_headmotion as s; print(s.__file__)"],
            env=dict(os.environ, PYTHONPATH=folder),
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        if not found.startswith(os.path.realpath(folder)):
            sys.exit(f"the baseline's processes import the package from {found.strip()}")
        yield folder
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", folder])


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


def _alternating(quick, repeats, folder, baseline):
    """Seconds of ``repeats`` runs with one job, with two, and the baseline's with two,
    taken in turn: medians, and whether one job's figures and two jobs' are the same."""
    runs = {"one": (1, None), "two": (2, None)}
    if baseline:
        runs["baseline"] = (2, baseline)
    seconds = {name: [] for name in runs}
    for _ in range(repeats):
        for name, (n_jobs, source) in runs.items():
            out = os.path.join(folder, name)
            seconds[name].append(_compare_seconds(n_jobs, quick, out, source))
    same = _figures(os.path.join(folder, "one")) == _figures(os.path.join(folder, "two"))
    return {name: statistics.median(values) for name, values in seconds.items()}, same


def main():
    parser = benchmark_parser(__doc__)
    parser.add_argument(
        "--baseline",
        metavar="REV",
        default=BASELINE,
        help=f"the commit timed in turn with --n-jobs 2 (default {BASELINE}; 'none': "
        "not timed; never in a quick run)",
    )
    args = parser.parse_args()
    quick_note(args.quick)
    print(f"CPUs: {os.cpu_count()}; load average: {os.getloadavg()[0]:.2f}")
    revision = None if args.quick or args.baseline == "none" else args.baseline
    with tempfile.TemporaryDirectory() as folder, _baseline_source(revision) as baseline:
        if not args.quick:
            _compare_seconds(2, True, os.path.join(folder, "warm-up"))
            if baseline:
                _compare_seconds(2, True, os.path.join(folder, "warm-up"), baseline)
        repeats = 1 if args.quick else REPEATS
        seconds, same = _alternating(args.quick, repeats, folder, baseline)
        one, two = seconds["one"], seconds["two"]
        label = "compare --quick" if args.quick else "compare"
        print(f"{label}: --n-jobs 1 {one:.1f} s (baseline), --n-jobs 2 {two:.1f} s")
        if baseline:
            print(
                f"{label} --n-jobs 2 of {revision}: {seconds['baseline']:.1f} s; this code "
                f"takes {two / seconds['baseline']:.2f} of its time"
            )
        print(f"figures identical for both counts of jobs: {same}")
        if not same:
            sys.exit("the two runs' figures differ")
        record_data("comparison", _kept_figures(os.path.join(folder, "two")))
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
