"""Shared by the benchmarks: the ``--quick`` option, timings and verdicts.

Every benchmark has a ``--quick`` mode that runs all of its code on small inputs in
seconds (CI runs it, so that no benchmark breaks unseen; its figures are not the
targets'), and times what it measures with one BLAS thread (unless it measures
threads), reporting the median of at least :data:`REPEATS` runs.
"""

import argparse
import statistics
import time

from threadpoolctl import threadpool_limits

#: Timed runs of every measurement; the median is reported.
REPEATS = 3
# Set by quick_note: a quick run times everything once (its figures test nothing).
_quick = False


def benchmark_parser(doc):
    """An argument parser described by the first line of ``doc``, with ``--quick``."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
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
