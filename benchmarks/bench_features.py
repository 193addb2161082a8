"""Speed of AudioFeatures on 60 s of speech, against librosa's bare MFCC in the same run.

Targets: the default AudioFeatures runs at least 300 times faster than real time on one
core, and costs at most 10 times librosa's bare MFCC of the same signal. The pYIN variant's
speed is printed for users choosing between the two F0 trackers.

Run: python benchmarks/bench_features.py [--seconds 60] [--repeats 5] [--quick]
"""

from pathlib import Path

import librosa
import numpy as np
from _bench import benchmark_parser, median_seconds, quick_note, verdict
from threadpoolctl import threadpool_limits

from sklearn_headmotion import AudioFeatures
from sklearn_headmotion.features import read_audio

SR = 16000
RECORDINGS = Path(__file__).parents[1] / "tests/data"


def speech_signal(seconds):
    """Real speech (the ARCTIC test recordings) repeated to the requested duration."""
    parts = [read_audio(p, SR) for p in sorted(RECORDINGS.glob("*.wav"))]
    speech = np.concatenate(parts)
    reps = int(np.ceil(seconds * SR / len(speech)))
    return np.tile(speech, reps)[: int(seconds * SR)]


def median_time(func, repeats):
    func()  # warm-up: imports, filter banks, caches
    return median_seconds(func, repeats=repeats)[0]


def main():
    parser = benchmark_parser(__doc__)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    quick_note(args.quick)
    if args.quick:
        args.seconds = 5.0
    y = speech_signal(args.seconds)

    with threadpool_limits(limits=1):  # one core: BLAS and FFT threads off
        bare = median_time(
            lambda: librosa.feature.mfcc(
                y=y, sr=SR, n_mfcc=13, n_fft=512, win_length=400, hop_length=160
            ),
            args.repeats,
        )
        default = median_time(lambda: AudioFeatures(sr=SR).fit_transform([y]), args.repeats)
        pyin = median_time(
            lambda: AudioFeatures(sr=SR, f0_method="pyin").fit_transform([y]),
            max(3, args.repeats // 2),
        )

    print(f"signal: {args.seconds:.0f} s of speech at {SR} Hz, one core, median of runs")
    print(f"{'':32s}{'seconds':>10s}{'x real time':>14s}{'x bare MFCC':>14s}")
    for name, t in [
        ("librosa.feature.mfcc (baseline)", bare),
        ("AudioFeatures (yin, default)", default),
        ("AudioFeatures (pyin)", pyin),
    ]:
        print(f"{name:32s}{t:10.3f}{args.seconds / t:14.0f}{t / bare:14.1f}")
    realtime_ok = args.seconds / default >= 300
    ratio_ok = default / bare <= 10
    print(f"target >= 300x real time: {verdict(realtime_ok)}")
    print(f"target <= 10x bare MFCC: {verdict(ratio_ok)}")


if __name__ == "__main__":
    main()
