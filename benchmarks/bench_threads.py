"""Does --n-jobs 2 pay on two cores? The default comparison with one job and with two.

Runs ``headmotion compare`` (the default synthetic comparison; ``--quick`` for the small
one) twice in fresh processes, first with ``--n-jobs 1`` (the baseline) then with
``--n-jobs 2``, and prints both wall times and their ratio. Target: two jobs take at
most 0.65 of one job's time. Inside the package's parallel loops every worker uses one
BLAS thread (``sklearn_headmotion/utils/_parallel.py``), so two workers do not start
four threads on two cores.

Each is the median of 3 runs (1 with ``--quick``, which runs ``compare --quick``).

Run: ``python benchmarks/bench_threads.py`` (about 18 minutes on 2 cores).
"""

import os
import subprocess
import sys
import tempfile
import time

from _bench import REPEATS, benchmark_parser, median_seconds, quick_note, verdict

TARGET = 0.65


def _compare_seconds(n_jobs, quick, folder):
    command = [sys.executable, "-m", "sklearn_headmotion.cli", "compare", "--quiet"]
    command += ["--n-jobs", str(n_jobs), "--out", os.path.join(folder, f"jobs{n_jobs}")]
    command += ["--quick"] if quick else []
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    print(f"CPUs: {os.cpu_count()}; load average: {os.getloadavg()[0]:.2f}")
    repeats = 1 if args.quick else REPEATS
    with tempfile.TemporaryDirectory() as folder:
        # Each run is a fresh process: BLAS threads are the package's own choice there.
        one, _ = median_seconds(
            lambda: _compare_seconds(1, args.quick, folder), repeats=repeats, threads=None
        )
        two, _ = median_seconds(
            lambda: _compare_seconds(2, args.quick, folder), repeats=repeats, threads=None
        )
    ratio = two / one
    print(
        f"compare{' --quick' if args.quick else ''}: --n-jobs 1 {one:.0f} s (baseline), "
        f"--n-jobs 2 {two:.0f} s"
    )
    print(f"ratio {ratio:.2f} (target <= {TARGET}) -> {verdict(ratio <= TARGET)}")


if __name__ == "__main__":
    main()
