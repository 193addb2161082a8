"""The comparison on a real corpus: cross-validated, anyone's predictions scored, adaptation.

Three targets, on the real development clips in ../shared/data/real_dev/ (skipped when
they are not there):

1. The 20 clips together (both folders, 14 speakers; poses at 25 frames/s, each clip
   centred on its own mean), ``run_comparison`` with 5 folds grouped by speaker and
   ``n_jobs=2``: every clip scored exactly once, and the time at most 6 times that of
   the same run on one split (``evaluation="split"``), measured in the same process.
2. The truth given as predictions (``score_predictions``) scores speed synchrony
   >= 0.9; the truth shifted by half a clip (rolled) within +-0.15 of zero.
3. On the speaker with the most clips (cnn_anchor, 7 clips, 5 contiguous folds): the
   adapted built-in model against the model as shipped and against the energy-timed rule,
   paired speed synchrony differences with their 95% intervals (printed; the intervals
   rest on 7 recordings).

Run: python benchmarks/bench_compare_corpus.py (about 5 minutes on 2 cores);
``--quick``: a small synthetic corpus of three speakers and the references alone.
"""

import time
import warnings

import numpy as np
from _bench import benchmark_parser, quick_note, verdict
from _real_clips import REAL_DEV

from sklearn_headmotion import load_corpus, make_talking_head_corpus
from sklearn_headmotion.comparison import format_table, run_comparison, score_predictions

REFERENCES = ["mean-pose", "random-smooth", "energy-timed"]


def _corpora(quick):
    """The corpus of all clips and the single speaker's, or small synthetic stand-ins."""
    if quick or not REAL_DEV.is_dir():
        if not quick:
            print(f"no development clips at {REAL_DEV}: the targets are not measured")
        corpus = make_talking_head_corpus(n_utterances=9, duration=(3.0, 4.0), random_state=5)
        corpus.speakers = np.array(["ann", "bob", "cy"] * 3)
        one = make_talking_head_corpus(n_utterances=5, duration=(3.0, 4.0), random_state=6)
        return corpus, one
    options = {"frame_rate": 25, "center": "utterance"}
    every = load_corpus(REAL_DEV, layout="flat", recursive=True, **options)
    return every, load_corpus(REAL_DEV / "cnn_anchor", **options)


def _timed(**kwargs):
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # HMM classes without segments, reported in notes
        result = run_comparison(verbose=0, **kwargs)
    return time.perf_counter() - start, result


def cross_validation_time(corpus, quick):
    systems = REFERENCES if quick else None
    split_seconds, _ = _timed(corpus=corpus, systems=systems, evaluation="split", n_jobs=2)
    folds = None if quick else 5
    cv_seconds, result = _timed(corpus=corpus, systems=systems, folds=folds, n_jobs=2)
    ids = sorted(map(str, corpus.utterance_ids))
    once = sorted(result.test_ids) == ids
    n_speakers = len(set(corpus.speakers))
    print(
        f"{len(ids)} clips of {n_speakers} speakers, {result.settings['evaluation_description']}"
    )
    print(f"every clip scored exactly once: {once} -> {verdict(once)}")
    ratio = cv_seconds / split_seconds
    print(
        f"time: cross-validated {cv_seconds:.1f} s, one split {split_seconds:.1f} s "
        f"(baseline), ratio {ratio:.2f} (target <= 6) -> {verdict(ratio <= 6)}"
    )
    print("The cross-validated comparison's main table:")
    print(format_table(result))
    return result


def truth_as_predictions(corpus, quick):
    shifted = [np.roll(h, len(h) // 2, axis=0) for h in corpus.head]
    result = score_predictions(
        corpus, {"truth": corpus.head, "shifted": shifted}, folds=None if quick else 5
    )
    rows = {row["system"]: row for row in result.rows}
    truth, half = rows["truth"]["speed_synchrony"], rows["shifted"]["speed_synchrony"]
    print(
        f"the truth as predictions: speed synchrony {truth:.3f} (target >= 0.9) -> "
        f"{verdict(truth >= 0.9)}"
    )
    print(
        f"the truth shifted by half a clip: {half:+.3f} (target within +-0.15) -> "
        f"{verdict(abs(half) <= 0.15)}"
    )


def adaptation(corpus):
    systems = [*REFERENCES, "builtin-natural", "builtin-natural-adapted"]
    _, result = _timed(corpus=corpus, systems=systems, n_jobs=2)
    rows = {row["system"]: row for row in result.rows}
    adapted = rows["builtin-natural-adapted"]
    print(f"{len(corpus.audio)} clips of one speaker, {result.settings['evaluation_description']}")
    for name in ("builtin-natural", "builtin-natural-adapted", "energy-timed"):
        row = rows[name]
        low, high = row["speed_synchrony_ci"]
        print(
            f"  {row['label']}: speed synchrony {row['speed_synchrony']:+.3f} "
            f"[{low:+.3f}, {high:+.3f}]"
        )
    for ref in ("builtin-natural", "energy-timed"):
        d, low, high = adapted["differences"][ref]["speed_synchrony"]
        print(
            f"  adapted - {ref}: {d:+.3f} [{low:+.3f}, {high:+.3f}] (paired, over "
            f"{result.settings['n_interval_units']} {result.settings['intervals_over']})"
        )


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    every, one = _corpora(args.quick)
    print("== 1. cross-validation over speakers")
    cross_validation_time(every, args.quick)
    print("== 2. the truth as predictions")
    truth_as_predictions(every, args.quick)
    print("== 3. adapting the built-in model to one speaker")
    adaptation(one)


if __name__ == "__main__":
    main()
