"""The commands whose figures are held to results stored from earlier code.

``tests/test_behaviour_kept.py`` runs each case of :data:`CASES` and compares its
results.json with ``tests/data/behaviour_kept/<case>.json``, which this module made
from the code whose behaviour is kept (a checkout of it, this file beside)::

    python -m tests.behaviour_kept tests/data/behaviour_kept [CASE ...]

A case whose behaviour changes on purpose is stored again, alone, by naming it:
``score_truth_free`` was, when the reference population came to hold every real
development recording with its range, and pose files gained rows "as tracked".

``versions.json`` there names the numeric libraries the stored results were made with.
"""

import json
import math
import shutil
import sys
import tempfile
from importlib.metadata import version
from pathlib import Path

import soundfile

from sklearn_headmotion import make_talking_head_corpus
from sklearn_headmotion.cli import main
from sklearn_headmotion.datasets import write_head_csv

#: The stored results.
STORED = Path(__file__).parent / "data" / "behaviour_kept"
#: Each case: the command's arguments before ``--out``, given the folder of the data.
CASES = ("compare_quick", "compare_default", "score_truth", "score_truth_free")
#: The libraries whose releases may move the last digits of a result.
NUMERIC_LIBRARIES = ("numpy", "scipy", "scikit-learn", "hmmlearn", "librosa")
#: What differs from run to run, or with the folders: not compared.
NOT_COMPARED = frozenset({"date", "machine", "timings", "seconds", "cache", "out", "command"})


def write_small_corpus(folder):
    """The ten-utterance corpus of ``compare --quick`` (the tests' ``corpus_dir``)."""
    folder.mkdir(parents=True, exist_ok=True)
    small = make_talking_head_corpus(n_utterances=10, duration=(4, 5), random_state=4)
    for uid, audio, head in zip(small.utterance_ids, small.audio, small.head):
        soundfile.write(folder / f"{uid}.wav", audio, small.sr)
        write_head_csv(folder / f"{uid}.csv", head, small.frame_rate)


def write_systems(root):
    """A truth and two systems' pose files, each file with its speech beside it."""
    corpus = make_talking_head_corpus(
        n_utterances=8, n_speakers=2, duration=(3, 4), random_state=3
    )
    changes = {
        "truth": lambda h: h,
        "reversed": lambda h: h[::-1].copy(),
        "halved": lambda h: h / 2,
    }
    for name, change in changes.items():
        folder = root / name
        folder.mkdir(parents=True, exist_ok=True)
        for uid, audio, head in zip(corpus.utterance_ids, corpus.audio, corpus.head):
            write_head_csv(folder / f"{uid}.csv", change(head), corpus.frame_rate)
            soundfile.write(folder / f"{uid}.wav", audio, corpus.sr)


def command_line(case, root):
    """The arguments of ``case`` before ``--out``, its data under ``root``."""
    systems = ["--predictions", f"reversed={root / 'reversed'}"]
    systems += ["--predictions", f"halved={root / 'halved'}"]
    return {
        "compare_quick": ["compare", "--corpus", str(root / "small"), "--quick"],
        "compare_default": ["compare"],
        "score_truth": ["score", "--truth", str(root / "truth"), *systems],
        "score_truth_free": ["score", *systems, "--builtin"],
    }[case]


def run_case(case, root):
    """Run ``case`` on the data under ``root`` and return its results.json, parsed."""
    out = root / "out" / case
    argv = [*command_line(case, root), "--out", str(out), "--quiet"]
    if main(argv) != 0:
        raise RuntimeError(f"headmotion {' '.join(argv)} failed")
    return json.loads((out / "results.json").read_text())


def differences(stored, new, rtol, where="results"):
    """Where two parsed results.json differ: ``(place, stored value, new value)`` each.

    Numbers agree within ``rtol`` relative (absolute below 1); NaN agrees with NaN.
    """
    if isinstance(stored, dict) and isinstance(new, dict):
        if set(stored) != set(new):
            return [(where, sorted(stored), sorted(new))]
        found = []
        for key in stored:
            if key not in NOT_COMPARED:
                found += differences(stored[key], new[key], rtol, f"{where}.{key}")
        return found
    if isinstance(stored, list) and isinstance(new, list):
        if len(stored) != len(new):
            return [(where, f"{len(stored)} items", f"{len(new)} items")]
        found = []
        for i, (a, b) in enumerate(zip(stored, new)):
            found += differences(a, b, rtol, f"{where}[{i}]")
        return found
    numbers = (int, float)
    if isinstance(stored, numbers) and isinstance(new, numbers) and not isinstance(new, bool):
        if math.isnan(stored) and math.isnan(new):
            return []
        return [] if abs(stored - new) <= rtol * max(1.0, abs(stored)) else [(where, stored, new)]
    return [] if stored == new else [(where, stored, new)]


def library_versions():
    """The installed versions of :data:`NUMERIC_LIBRARIES`."""
    return {name: version(name) for name in NUMERIC_LIBRARIES}


def make_data(root):
    """Every case's data under ``root``."""
    write_small_corpus(root / "small")
    write_systems(root)


if __name__ == "__main__":
    target = Path(sys.argv[1])
    target.mkdir(parents=True, exist_ok=True)
    root = Path(tempfile.mkdtemp())
    try:
        make_data(root)
        for case in sys.argv[2:] or CASES:
            results = run_case(case, root)
            (target / f"{case}.json").write_text(json.dumps(results, indent=1) + "\n")
        (target / "versions.json").write_text(json.dumps(library_versions(), indent=1) + "\n")
    finally:
        shutil.rmtree(root)
