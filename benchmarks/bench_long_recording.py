"""Peak memory of AudioFeatures on a long recording, against the waveform's own size.

A long WAV file (mostly silence with a tone every few seconds, as a long recording
session is) is featurized from its path; Python's allocation peak during
``AudioFeatures().transform([path])`` (tracemalloc: NumPy's arrays included) is printed
as a multiple of the waveform's float32 size. The front end works in blocks of 4096
frames, so the spectrogram of the whole recording never exists at once.

Target: peak at most 2x the float32 waveform (it was 7.9x on a 2-hour file before
the blocks).

Run: python benchmarks/bench_long_recording.py [--minutes 30] [--quick]
"""

import os
import tempfile
import time
import tracemalloc

import numpy as np
import soundfile
from _bench import benchmark_parser

from sklearn_headmotion import AudioFeatures

SR = 16000


def write_long_wav(path, minutes):
    """Mostly silence, a 200 Hz tone of 0.5 s every 5 s; written in pieces."""
    n = int(minutes * 60 * SR)
    t = np.arange(5 * SR) / SR
    piece = np.where(t < 0.5, 0.3 * np.sin(2 * np.pi * 200 * t), 0.0).astype(np.float32)
    with soundfile.SoundFile(path, "w", SR, 1, subtype="PCM_16") as out:
        for start in range(0, n, len(piece)):
            out.write(piece[: min(len(piece), n - start)])
    return n


def main():
    parser = benchmark_parser(__doc__)  # --quick: a 3-minute recording
    parser.add_argument("--minutes", type=float, default=30.0)
    args = parser.parse_args()
    minutes = 3.0 if args.quick else args.minutes
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "long.wav")
        n = write_long_wav(path, minutes)
        AudioFeatures().transform([np.zeros(SR, dtype=np.float32)])  # librosa warm-up
        tracemalloc.start()
        start = time.perf_counter()
        (features,) = AudioFeatures().transform([path])
        seconds = time.perf_counter() - start
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
    waveform = n * 4
    ratio = peak / waveform
    print(
        f"{minutes:g} min at {SR} Hz ({waveform / 2**20:.0f} MiB as float32): features "
        f"{features.shape} in {seconds:.1f} s; peak {peak / 2**20:.0f} MiB"
    )
    verdict = "met" if ratio <= 2 else "NOT met"
    print(f"peak / float32 waveform: {ratio:.2f}x (target <= 2x): {verdict}")


if __name__ == "__main__":
    main()
