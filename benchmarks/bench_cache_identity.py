"""The cost of identifying the cache's inputs by their content, against the features.

The package's cache keys each input file by a hash of its bytes (so that a file changed
in place with its size and time kept, as ``cp -p`` and ``rsync -t`` leave it, is
computed again), unless ``HEADMOTION_CACHE_BY_CONTENT=0``. Here the hashing of a
folder of speech files is timed against computing their features (the baseline, the
work the cache saves), one core, in the same run: utterances of 1 s and of 10 s.
Target: hashing under 10% of the features' time (the condition for it to be on by
default).

Run: ``python benchmarks/bench_cache_identity.py`` (about a minute; ``--quick``: a few
files).
"""

import tempfile
from pathlib import Path

import soundfile
from _bench import benchmark_parser, median_seconds, quick_note, verdict

from sklearn_headmotion import make_features, make_talking_head_corpus
from sklearn_headmotion._disk_cache import identity

TARGET = 0.10


def _speech_files(folder, n_files, seconds):
    # The synthetic corpus's shortest utterances last 2 s: shorter ones are cut from them.
    corpus = make_talking_head_corpus(
        n_utterances=n_files, duration=(max(seconds, 2.0),) * 2, random_state=0
    )
    paths = []
    for uid, audio in zip(corpus.utterance_ids, corpus.audio):
        paths.append(folder / f"{uid}.wav")
        soundfile.write(paths[-1], audio[: int(seconds * corpus.sr)], corpus.sr)
    return paths, corpus.sr


def measure(folder, n_files, seconds):
    paths, sr = _speech_files(folder, n_files, seconds)
    features = make_features(sr=sr)
    featurise, _ = median_seconds(lambda: features.fit_transform([str(p) for p in paths]))
    hashing, _ = median_seconds(lambda: [identity(p) for p in paths])
    ratio = hashing / featurise
    print(
        f"{n_files} files of {seconds:g} s: features {featurise:.3f} s, content hashes "
        f"{hashing * 1e3:.1f} ms: {ratio:.1%} of the features' time (under {TARGET:.0%}): "
        f"{verdict(ratio < TARGET)}"
    )


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        for n_files, seconds in ((4, 1.0), (2, 10.0)) if args.quick else ((200, 1.0), (30, 10.0)):
            sub = folder / f"{n_files}x{seconds:g}"
            sub.mkdir()
            measure(sub, n_files, seconds)


if __name__ == "__main__":
    main()
