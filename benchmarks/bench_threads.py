"""Does --n-jobs 2 pay on two cores? The default comparison with one job and with two.

Runs ``headmotion compare`` (the default synthetic comparison; ``--quick`` for the small
one) twice in fresh processes, first with ``--n-jobs 1`` (the baseline) then with
``--n-jobs 2``, and prints both wall times and their ratio. Target: two jobs take at
most 0.65 of one job's time. Inside the package's parallel loops every worker uses one
BLAS thread (``sklearn_headmotion/utils/_parallel.py``), so two workers do not start
four threads on two cores.

Run: ``python benchmarks/bench_threads.py`` (about 6 minutes on 2 cores).
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

TARGET = 0.65


def _compare_seconds(n_jobs, quick, folder):
    command = [sys.executable, "-m", "sklearn_headmotion.cli", "compare", "--quiet"]
    command += ["--n-jobs", str(n_jobs), "--out", os.path.join(folder, f"jobs{n_jobs}")]
    command += ["--quick"] if quick else []
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the small comparison")
    args = parser.parse_args()
    print(f"CPUs: {os.cpu_count()}; load average: {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as folder:
        one = _compare_seconds(1, args.quick, folder)
        two = _compare_seconds(2, args.quick, folder)
    ratio = two / one
    print(
        f"compare{' --quick' if args.quick else ''}: --n-jobs 1 {one:.0f} s (baseline), "
        f"--n-jobs 2 {two:.0f} s"
    )
    verdict = "met" if ratio <= TARGET else "NOT met"
    print(f"ratio {ratio:.2f} (target <= {TARGET}) -> {verdict}")


if __name__ == "__main__":
    main()
