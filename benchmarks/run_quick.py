"""Run every benchmark's ``--quick`` mode and fail if any of them fails (CI runs this).

Each ``bench_*.py`` runs in its own process with ``--quick`` (small inputs, in seconds),
two at a time; a benchmark passes when it exits with 0 (a quick run reports its targets
but does not fail on them: its inputs are too small to test them). The output of a
failing benchmark is printed whole.

Run: ``python benchmarks/run_quick.py [--jobs 2] [NAME ...]``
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
    parser.add_argument("names", nargs="*", help="benchmarks to run (default: all)")
    args = parser.parse_args()
    paths = sorted(HERE.glob("bench_*.py"))
    if args.names:
        paths = [p for p in paths if p.stem in args.names or p.name in args.names]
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
