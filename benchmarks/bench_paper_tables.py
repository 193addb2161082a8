"""The paper's Table 1 and Table 2 beside the package's figures, and the network's test.

Runs ``headmotion compare --n-jobs 2`` as a user does, on the default synthetic corpus
(the paper's split: 133 training and 30 test sentences) and, where the real development
clips are beside the project, on the news anchor (7 clips of one speaker, 5 folds of
contiguous clips, poses at 25 frames/s centred per clip). From each run's folder it
prints what ``scripts/paper_tables.py`` prints: the paper's Table 1 (MSE / CCA) beside
the package's MSE and CCA without and with global variance, the paper's Table 2 (mean
opinion scores) beside the package's amplitude and speed distance, and the paired
differences of the paper's BP network against each HMM system. Intervals are 95%
bootstrap intervals over the scored sentences: 30 on the synthetic corpus, only 7 on
the anchor, where nothing beyond noise is claimed. The paper's MSE is in its own units;
the package's is standardized by the training motion's spread, so compare the shapes,
not the values. The documentation's Performance page shows this run's output; there
are no targets, only the tables.

With ``--quick``: ``compare --quick`` alone (40 short utterances), the tables of that.
"""

import importlib.util
import subprocess
import sys
import tempfile
from pathlib import Path

from _bench import benchmark_parser, quick_note
from _real_clips import REAL_DEV

HERE = Path(__file__).resolve().parent
ANCHOR = REAL_DEV / "cnn_anchor"


def _paper_tables():
    """``scripts/paper_tables.py`` as a module (the script prints the tables)."""
    path = HERE.parent / "scripts" / "paper_tables.py"
    spec = importlib.util.spec_from_file_location("paper_tables", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _compare(out, extra):
    command = [sys.executable, "-m", "sklearn_headmotion.cli", "compare", "--quiet"]
    command += ["--n-jobs", "2", "-o", str(out), *extra]
    subprocess.run(command, check=True)
    return out


def main():
    parser = benchmark_parser(__doc__)
    args = parser.parse_args()
    quick_note(args.quick)
    runs = {"the synthetic corpus (the paper's split)": ["--quick"] if args.quick else []}
    if not args.quick and ANCHOR.is_dir():
        runs["the news anchor (real speech, 7 clips, 5 folds)"] = [
            "--corpus", str(ANCHOR), "--frame-rate", "25", "--center", "utterance",
        ]  # fmt: skip
    elif not args.quick:
        print(f"The real development clips are not here ({ANCHOR}): the synthetic corpus only.")
    tables = _paper_tables()
    with tempfile.TemporaryDirectory() as folder:
        for index, (title, extra) in enumerate(runs.items()):
            out = _compare(Path(folder) / f"run{index}", extra)
            print(f"\n## {title}: headmotion compare {' '.join(extra)}\n")
            print(tables.run_tables(out))


if __name__ == "__main__":
    main()
