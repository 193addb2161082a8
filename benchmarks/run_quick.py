"""Run every benchmark's ``--quick`` mode and fail if any of them fails (CI runs this).

Each ``bench_*.py`` runs in its own process with ``--quick`` (small inputs, in seconds),
two at a time; a benchmark passes when it exits with 0 (a quick run reports its targets
but does not fail on them: its inputs are too small to test them). The output of a
failing benchmark is printed whole.

``--skip-tested`` leaves out the benchmarks whose quick run repeats a slow test that CI
runs anyway (:data:`TESTED`, printed with the test that covers each): CI runs each such
check once.

Run: ``python benchmarks/run_quick.py [--jobs 2] [--skip-tested] [NAME ...]``
"""

import argparse
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: Longest a quick run may take (s).
TIMEOUT = 600
#: The quick runs that take longest (tens of seconds), started first so that the two
#: at a time end together; the others follow in name order.
LONGEST = (
    "bench_corpus_scale",
    "bench_truth_free",
    "bench_real_range",
    "bench_context",
    "bench_recognition",
    "bench_stopping",
    "bench_context_solver",
)
#: Benchmarks whose quick run is the same check as a slow test: name -> that test.
TESTED = {
    "bench_numba_cache": "tests/features/test_numba_cache.py::"
    "test_concurrent_first_uses_leave_a_cache_that_loads (two processes compiling at "
    "once, then one loading their cache)",
    "bench_threads": "tests/comparison/test_compare_parallel.py::"
    "test_compare_quick_gives_the_same_figures_with_one_and_two_jobs (compare --quick "
    "with one job and with two, the same figures)",
}


def run(path):
    start = time.perf_counter()
    try:
        done = subprocess.run(
            [sys.executable, str(path), "--quick"],
            cwd=HERE,
            capture_output=True,
            text=True,
            timeout=TIMEOUT,
        )
        status, output = done.returncode, done.stdout + done.stderr
    except subprocess.TimeoutExpired as err:
        status, output = "timeout", f"{err.stdout or ''}{err.stderr or ''}"
    return path.name, status, time.perf_counter() - start, output


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument(
        "--skip-tested", action="store_true", help="leave out what a slow test checks (CI)"
    )
    parser.add_argument("names", nargs="*", help="benchmarks to run (default: all)")
    args = parser.parse_args()
    paths = sorted(
        HERE.glob("bench_*.py"),
        key=lambda p: (LONGEST.index(p.stem) if p.stem in LONGEST else len(LONGEST), p.name),
    )
    if args.names:
        paths = [p for p in paths if p.stem in args.names or p.name in args.names]
    if args.skip_tested:
        for path in paths:
            if path.stem in TESTED:
                print(f"{path.name:28s} {'left out':>14s}: the same check as {TESTED[path.stem]}")
        paths = [p for p in paths if p.stem not in TESTED]
    failed = []
    with ThreadPoolExecutor(args.jobs) as pool:
        for name, status, seconds, output in pool.map(run, paths):
            print(
                f"{name:28s} {'ok' if status == 0 else f'FAILED ({status})':>14s} {seconds:6.0f} s"
            )
            if status != 0:
                failed.append(name)
                print(output)
    print(f"{len(paths) - len(failed)} of {len(paths)} benchmarks ran")
    return 1 if failed or not paths else 0


if __name__ == "__main__":
    sys.exit(main())
