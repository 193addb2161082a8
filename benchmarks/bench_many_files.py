"""Writing n files into one folder: the cost of each file against the folder's size.

``extract`` writes two files per clip into a corpus folder, ``predict`` one per speech
file; each goes through the package's output folder (its manifest lists what the
package wrote there, so that nothing else is ever replaced) and its atomic write. Here
n empty-ish files are written into a new folder, as those commands do
(:class:`~sklearn_headmotion._files.OutputFolder`'s ``claim``, then an atomic write),
at two sizes, and the time per file compared.

Target (#58): writing n files into one folder costs O(n): the time per file at 10,000
files at most 1.5 times that at 1,000 (the named baseline, in the same run).

Run: ``python benchmarks/bench_many_files.py`` (about 15 s; ``--quick``: 100 and 1,000).
"""

import tempfile
import time
from pathlib import Path

from _bench import benchmark_parser, quick_note, record_data, verdict

from sklearn_headmotion._files import OutputFolder, atomic_output

LIMIT = 1.5


def per_file(folder, n):
    """Seconds per file to write ``n`` files into the new folder ``folder``."""
    out = OutputFolder(folder)
    start = time.perf_counter()
    for i in range(n):
        with atomic_output(out.claim(f"clip_{i:06d}.csv"), overwrite=True) as temporary:
            Path(temporary).write_text("time,pitch,yaw,roll\n")
    return (time.perf_counter() - start) / n


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    small, large = (100, 1000) if args.quick else (1000, 10000)
    with tempfile.TemporaryDirectory() as work:
        baseline = per_file(Path(work) / "small", small)
        measured = per_file(Path(work) / "large", large)
    ratio = measured / baseline
    print(f"{small} files into one folder: {baseline * 1e3:.2f} ms per file (the baseline)")
    print(f"{large} files into one folder: {measured * 1e3:.2f} ms per file")
    print(
        f"time per file at {large} / at {small}: {ratio:.2f} (target <= {LIMIT}): "
        f"{verdict(ratio <= LIMIT)}"
    )
    record_data("seconds_per_file", {str(small): baseline, str(large): measured})


if __name__ == "__main__":
    main()
