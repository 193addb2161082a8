"""Generation time of the default synthetic corpus, and how much of its motion speech explains.

Prints the time to generate ``make_talking_head_corpus(random_state=0)`` (163 sentences
of 10-15 s; target: under about 10 s on one core), and the scores, over all sentences,
of two reference predictions of the head motion:

- the speech-driven component itself (``head_from_speech``) plus the mean of the rest:
  an upper bound that knows every random choice of the generator;
- the constant mean pose: what knowing nothing about the speech gives.

MSE is standardized by each angle's standard deviation.

Then the statistics the corpus is calibrated to, for the default corpus and for the
real development clips in ../shared/data/real_dev/ side by side (both at 100 frames/s,
every utterance centred on its own mean): amplitude per angle, the median and 90th
percentile of the head speed, the posture drift, and the lag and height of the peak of
the speed/log-energy cross-correlation. Target: every one within 20% of the real
clips' value (skipped when the clips are not there).

The generation time is the median of 3 runs, with one BLAS thread.

Run: python benchmarks/bench_corpus.py (about 2 minutes on 2 cores); ``--quick``: 10
sentences, no calibration check.
"""

import warnings

import numpy as np
from _bench import benchmark_parser, median_seconds, quick_note, verdict
from _real_clips import FRAME_RATE, load_real_clips, motion_statistics

from sklearn_headmotion import (
    Resampler,
    canonical_correlation,
    make_features,
    make_talking_head_corpus,
    sequence_mse,
)
from sklearn_headmotion.models._loudness import PAPER_ENERGY_COLUMN

#: Largest relative difference from the real clips' value of a calibrated statistic.
TOLERANCE = 0.2


def calibration(corpus):
    """The calibrated statistics of ``corpus`` and of the real clips, side by side."""
    real = load_real_clips()
    if real is None:
        print("\nThe real development clips are not here: the calibration check is skipped.")
        return
    X = make_features(sr=corpus.sr, n_jobs=2).fit_transform(corpus.audio)
    head = Resampler(source_rate=corpus.frame_rate, target_rate=FRAME_RATE).fit_transform(
        corpus.head
    )
    synthetic = motion_statistics(head, [x[:, PAPER_ENERGY_COLUMN] for x in X])
    measured = motion_statistics(real.head, real.energy)
    print(f"\n{'statistic':28s}{'real clips':>12s}{'synthetic':>12s}{'difference':>12s}")
    met = 0
    for name, value in measured.items():
        difference = synthetic[name] / value - 1.0
        ok = abs(difference) <= TOLERANCE
        met += ok
        print(
            f"{name:28s}{value:12.3f}{synthetic[name]:12.3f}{difference:+11.0%} "
            f"{'met' if ok else 'NOT met'}"
        )
    print(f"{met} of {len(measured)} statistics within {TOLERANCE:.0%} of the real clips'.")


def main():
    quick = benchmark_parser(__doc__).parse_args().quick
    quick_note(quick)
    size = {"n_utterances": 10} if quick else {}
    elapsed, corpus = median_seconds(lambda: make_talking_head_corpus(random_state=0, **size))
    seconds = sum(len(a) for a in corpus.audio) / corpus.sr
    print(
        f"generated {len(corpus.audio)} sentences ({seconds / 60:.1f} min of audio) in "
        f"{elapsed:.1f} s, median of 3 (target about 10 s: {verdict(elapsed < 10)})"
    )
    head, speech = corpus.head, corpus.head_from_speech
    rest_mean = np.concatenate([h - s for h, s in zip(head, speech)]).mean(axis=0)
    upper_bound = [s + rest_mean for s in speech]
    frames = np.concatenate(head)
    scale = frames.std(axis=0)
    mean_pose = [np.tile(frames.mean(axis=0), (len(h), 1)) for h in head]
    print(f"{'reference':36s}{'MSE (standardized)':>20s}{'CCA':>11s}")
    print(
        f"{'speech-driven component (bound)':36s}"
        f"{sequence_mse(head, upper_bound, scale=scale):20.3f}"
        f"{canonical_correlation(head, upper_bound, zero_variance=np.nan):11.3f}"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mse = sequence_mse(head, mean_pose, scale=scale)
        print(f"{'mean pose':36s}{mse:20.3f}{'undefined':>11s}")
    if not quick:
        calibration(corpus)


if __name__ == "__main__":
    main()
