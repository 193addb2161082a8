"""Speed of AudioFeatures on 60 s of speech, against librosa's bare MFCC in the same run.

Targets: the default AudioFeatures runs at least 300 times faster than real time on one
core and costs at most 3 times librosa's bare MFCC of the same signal (frames of the same
hop and window); its features equal the reference stored in the test data (computed
before the F0 tracker was made faster): MFCC and log energy within 1e-3 of each column's
spread, log F0 within 0.02 on at least 98% of the frames. The pYIN variant's speed is
printed for users choosing between the two F0 trackers.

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


def reference_agreement():
    """The worst agreement with the stored reference features over its recordings.

    Returns
    -------
    mfcc_energy : float
        The largest error of an MFCC or log-energy column, in units of its spread.
    log_f0 : float
        The smallest share of frames whose log F0 is within 0.02 of the reference.
    """
    reference = np.load(RECORDINGS / "audio_features_reference.npz")
    mfcc_energy, log_f0 = 0.0, 1.0
    for stem in reference.files:
        expected = reference[stem]
        audio = read_audio(RECORDINGS / f"{stem}.wav", SR)
        features = AudioFeatures(sr=SR, include_voicing=True).fit_transform([audio])[0]
        error = np.abs(features[:, :13] - expected[:, :13]).max(axis=0)
        mfcc_energy = max(mfcc_energy, float((error / expected[:, :13].std(axis=0)).max()))
        close = np.abs(features[:, 13] - expected[:, 13]) <= 0.02
        log_f0 = min(log_f0, float(close.mean()))
    return mfcc_energy, log_f0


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
    print(f"target >= 300x real time: {verdict(args.seconds / default >= 300)}")
    print(f"target <= 3x bare MFCC: {default / bare:.2f}x -> {verdict(default / bare <= 3)}")
    mfcc_energy, log_f0 = reference_agreement()
    print(
        f"the stored reference features: MFCC and log energy within {mfcc_energy:.1e} of "
        f"their spread (target <= 1e-3), log F0 within 0.02 on {100 * log_f0:.1f}% of "
        f"frames (target >= 98%) -> {verdict(mfcc_energy <= 1e-3 and log_f0 >= 0.98)}"
    )


if __name__ == "__main__":
    main()
