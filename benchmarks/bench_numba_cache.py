"""Processes that compile librosa's numba code at once, then one that loads the cache.

Each trial starts with an empty numba cache (its own ``NUMBA_CACHE_DIR``), runs four
processes at once that compute F0 with YIN and pYIN and the speech's onsets, in two
different orders and on float32 then float64 waveforms or the other way round (later
calls in the same process with new argument types, as the comparison's workers and a
user's program do), then a fifth process that loads the cache and runs bare librosa's
``onset.onset_detect`` (float32 and float64) and ``pyin`` on a 150 Hz tone. A trial
fails when that process crashes (a segmentation fault: the cache's index and code came
from different processes) or finds the wrong F0.

Two conditions, in the same run:
- ``bare librosa``: the four processes call librosa directly (the baseline);
- ``AudioFeatures``: they compute the package's features and onsets, whose default
  path runs no numba-compiled code and whose every pYIN call holds an inter-process
  lock (``features/_numba_cache.py``).

Target: no failed trial with AudioFeatures. The baseline's failures show that the test
reproduces the crash on this machine's numba.

Run: python benchmarks/bench_numba_cache.py [--trials N] [--quick] (one trial, with
AudioFeatures only, two processes at once)
"""

import os
import subprocess
import sys
import tempfile
from pathlib import Path

from _bench import benchmark_parser, quick_note, verdict

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from tests.features.test_numba_cache import WRITER  # noqa: E402  (the tests' writer)

BARE = """
import sys, numpy as np, librosa
y = np.random.default_rng(int(sys.argv[2])).uniform(-0.5, 0.5, 16000)
first = sys.argv[1] == "a"
for dtype in (np.float32, np.float64) if first else (np.float64, np.float32):
    x = y.astype(dtype)
    if first:
        librosa.feature.mfcc(y=x, sr=16000); librosa.yin(x, fmin=60, fmax=400, sr=16000)
        librosa.pyin(x, fmin=60, fmax=400, sr=16000); librosa.onset.onset_detect(y=x, sr=16000)
    else:
        librosa.onset.onset_detect(y=x, sr=16000); librosa.pyin(x, fmin=60, fmax=400, sr=16000)
        librosa.yin(x, fmin=60, fmax=400, sr=16000)
"""

# The package's first uses of numba (features and onsets, two orders, two dtypes): the
# tests' writer process.
PACKAGE = WRITER

LOADER = """
import numpy as np, librosa
t = np.arange(16000) / 16000
y = 0.5 * np.sin(2 * np.pi * 150 * t) * (t % 0.5 < 0.25)
for dtype in (np.float32, np.float64):
    assert len(librosa.onset.onset_detect(y=y.astype(dtype), sr=16000)) >= 1
f0, _, _ = librosa.pyin(y.astype(np.float32), fmin=60, fmax=400, sr=16000)
assert abs(np.nanmedian(f0) - 150) < 5, np.nanmedian(f0)
"""


def run_trial(writer_code, n_writers=4):
    """One trial on an empty cache; returns the loader's exit code and its last line."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        writers = [
            subprocess.Popen(
                [sys.executable, "-c", writer_code, "ab"[k % 2], str(k)],
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
            for k in range(n_writers)
        ]
        for writer in writers:
            writer.wait()
        loader = subprocess.run(
            [sys.executable, "-X", "faulthandler", "-c", LOADER],
            env=env,
            capture_output=True,
            text=True,
        )
    lines = (loader.stderr or "").strip().splitlines()
    return loader.returncode, (lines[-1] if lines else "")


def main():
    parser = benchmark_parser(__doc__)
    parser.add_argument("--trials", type=int, default=8)  # --quick: one, AudioFeatures only
    args = parser.parse_args()
    quick_note(args.quick)
    trials = 1 if args.quick else args.trials
    n_writers = 2 if args.quick else 4
    import numba

    print(f"numba {numba.__version__}, {trials} trials per condition, {n_writers} writers each")
    failures = {}
    conditions = (("bare librosa", BARE), ("AudioFeatures", PACKAGE))
    for name, code in conditions[1:] if args.quick else conditions:  # quick: the target's
        failed = 0
        for k in range(trials):
            code_k, last = run_trial(code, n_writers)
            status = "ok" if code_k == 0 else f"FAILED (exit {code_k}: {last[:80]})"
            print(f"  {name:>14s} trial {k + 1}: loader {status}", flush=True)
            failed += code_k != 0
        failures[name] = failed
        print(f"{name}: {failed}/{trials} trials left a cache that crashes or misleads")
    met = failures["AudioFeatures"] == 0
    print(f"AudioFeatures: {failures['AudioFeatures']} failed trials (target 0): {verdict(met)}")
    return 0 if met or args.quick else 1


if __name__ == "__main__":
    sys.exit(main())
