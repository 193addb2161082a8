"""Features of many short utterances: the fixed cost of each, against the kernel's speed.

A corpus of 1-s utterances (BEAT's and IEMOCAP's sizes in files) pays, for every
utterance, whatever the package does around the features themselves: reading the file,
checking it, hashing it for the cache's key, limiting the thread pools, writing the
entry. Measured on one core (``n_jobs=1``, one BLAS thread), medians of 3:

- the baseline: the default features of the same speech as one recording of as many
  seconds (the kernel's own speed, no per-utterance cost);
- :func:`~sklearn_headmotion.features.cached_features` of the utterances, each a WAV file,
  into an empty cache (the entries written), and again from the filled cache.

Target (#58): the features of 1-s utterances, cache written, at least 300 times faster than
real time. The fixed cost per utterance is printed (ms), and what it is made of (the
largest parts of a profile).

Run: ``python benchmarks/bench_short_utterances.py`` (a minute; ``--quick``: 40 utterances).
"""

import cProfile
import pstats
import shutil
import tempfile
from pathlib import Path

import numpy as np
import soundfile
from _bench import benchmark_parser, median_seconds, quick_note, record_data, verdict

from sklearn_headmotion import make_features
from sklearn_headmotion.features import cached_features

SR = 16000
TARGET = 300.0


def _utterances(folder, n):
    """``n`` WAV files of 1 s of speech-like noise (a loudness that changes every 0.1 s)."""
    rng = np.random.default_rng(0)
    paths = []
    for i in range(n):
        loudness = np.repeat(rng.random(10), SR // 10)
        path = folder / f"u{i:05d}.wav"
        soundfile.write(path, (rng.normal(size=SR) * loudness * 0.1).astype("float32"), SR)
        paths.append(str(path))
    return paths


def _cached_once(paths, cache):
    shutil.rmtree(cache, ignore_errors=True)
    cached_features(make_features(sr=SR), paths, cache, n_jobs=1)


def _largest_parts(paths, cache, count=6):
    shutil.rmtree(cache, ignore_errors=True)
    profile = cProfile.Profile()
    profile.enable()
    cached_features(make_features(sr=SR), paths, cache, n_jobs=1)
    profile.disable()
    stats = pstats.Stats(profile).sort_stats("tottime")
    rows = sorted(stats.stats.items(), key=lambda item: -item[1][2])[:count]
    return [
        (f"{Path(f).name}:{line}({name})", tottime)
        for (f, line, name), (_, _, tottime, *_) in rows
    ]


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    n = 40 if args.quick else 600
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        paths = _utterances(work, n)
        joined = np.concatenate([soundfile.read(p, dtype="float32")[0] for p in paths])
        features = make_features(sr=SR)
        kernel, _ = median_seconds(lambda: features.fit_transform([joined]), threads=1)
        cold, _ = median_seconds(lambda: _cached_once(paths, work / "cache"), threads=1)
        warm, _ = median_seconds(
            lambda: cached_features(make_features(sr=SR), paths, work / "cache", n_jobs=1),
            threads=1,
        )
        parts = _largest_parts(paths, work / "cache")
    seconds = float(n)
    fixed = (cold - kernel) / n * 1000
    print(f"{n} utterances of 1 s, one core, medians of 3:")
    print(f"  baseline, the same {seconds:.0f} s as one recording: {kernel:.2f} s "
          f"({seconds / kernel:.0f}x real time)")  # fmt: skip
    print(f"  cached_features, cache written: {cold:.2f} s ({seconds / cold:.0f}x real time); "
          f"fixed cost per utterance {fixed:.1f} ms")  # fmt: skip
    print(f"  cached_features, from the filled cache: {warm:.2f} s ({seconds / warm:.0f}x)")
    print("  the largest parts of a written run (seconds in the function itself):")
    for where, tottime in parts:
        print(f"    {tottime:6.3f}  {where}")
    print(f"features of 1-s utterances, cache written: {seconds / cold:.0f}x real time "
          f"(target >= {TARGET:.0f}x): {verdict(seconds / cold >= TARGET)}")  # fmt: skip
    record_data("real_time_factor", {"kernel": seconds / kernel, "written": seconds / cold,
                                     "read": seconds / warm})  # fmt: skip


if __name__ == "__main__":
    main()
