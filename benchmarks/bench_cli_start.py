"""How fast the command line starts: ``headmotion --help`` and every sub-command's.

Each ``--help`` runs in a fresh process, as a user types it; the baseline is the same
interpreter starting and exiting (``python -c pass``), measured in the same run. The
medians of 5 runs are printed. Target: every ``--help`` in at most 1 s.

Run: ``python benchmarks/bench_cli_start.py`` (under a minute; ``--quick``: one run of
each).
"""

import statistics
import subprocess
import sys
import time

from _bench import benchmark_parser, quick_note, verdict

TARGET_SECONDS = 1.0
RUNS = 5


def _seconds(argv, runs):
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    from sklearn_headmotion.cli._examples import EXAMPLES

    runs = 1 if args.quick else RUNS
    command = [sys.executable, "-m", "sklearn_headmotion.cli"]
    baseline = _seconds([sys.executable, "-c", "pass"], runs)
    print(f"python -c pass (baseline): {baseline:.3f} s, median of {runs}")
    worst = 0.0
    for name in [None, *EXAMPLES]:
        argv = command + ([] if name is None else [name]) + ["--help"]
        seconds = _seconds(argv, runs)
        worst = max(worst, seconds)
        label = "headmotion --help" if name is None else f"headmotion {name} --help"
        print(f"{label:36s} {seconds:.3f} s  ({seconds / baseline:.1f} x the baseline)")
    print(
        f"slowest --help: {worst:.3f} s (target <= {TARGET_SECONDS:g} s) -> "
        f"{verdict(worst <= TARGET_SECONDS)}"
    )


if __name__ == "__main__":
    main()
