"""Generation time of the default synthetic corpus, and how much of its motion speech explains.

Prints the time to generate ``make_talking_head_corpus(random_state=0)`` (163 sentences
of 10-15 s; target: under about 10 s on one core), and the scores, over all sentences,
of two reference predictions of the head motion:

- the speech-driven component itself (``head_from_speech``) plus the mean of the rest:
  an upper bound that knows every random choice of the generator;
- the constant mean pose: what knowing nothing about the speech gives.

MSE is standardized by each angle's standard deviation.

Run: python benchmarks/bench_corpus.py
"""

import time
import warnings

import numpy as np

from sklearn_headmotion import canonical_correlation, make_talking_head_corpus, sequence_mse


def main():
    start = time.perf_counter()
    corpus = make_talking_head_corpus(random_state=0)
    elapsed = time.perf_counter() - start
    seconds = sum(len(a) for a in corpus.audio) / corpus.sr
    print(
        f"generated {len(corpus.audio)} sentences ({seconds / 60:.1f} min of audio) in "
        f"{elapsed:.1f} s (target about 10 s: {'met' if elapsed < 10 else 'NOT met'})"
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


if __name__ == "__main__":
    main()
