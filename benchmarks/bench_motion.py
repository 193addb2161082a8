"""Does the generated motion follow the speech and move like a person?

Two parts, each a table with one row per system (standardized MSE, synchrony above
chance with its 95% bootstrap interval, amplitude ratio, speed-histogram distance,
training seconds) and the targets, each said met or not met:

1. the default split of the synthetic corpus (133 training, 30 test sentences);
2. the real development clips in ../shared/data/real_dev/ (20 clips of 14 speakers),
   leave-one-speaker-out: every clip is predicted by systems trained on the other
   speakers' clips only, so no configuration is ever fitted or chosen on the clips it
   is scored on. Angles are centered per clip (their offsets are not calibrated).

The systems are built by name with ``make_system``; their hyperparameters are fixed in
``sklearn_headmotion/systems/_registry.py``, never chosen on these test clips.

Run: ``python benchmarks/bench_motion.py`` (about 10 minutes on 2 cores).
"""

import argparse
import time
import warnings
from pathlib import Path

import numpy as np
from sklearn.exceptions import UndefinedMetricWarning
from sklearn.model_selection import LeaveOneGroupOut

from sklearn_headmotion import (
    Resampler,
    amplitude_ratio,
    bootstrap_interval,
    cross_val_predict,
    load_corpus,
    make_features,
    make_system,
    make_talking_head_corpus,
    sequence_mse,
    speed_histogram_distance,
    synchrony_above_chance,
)
from sklearn_headmotion.comparison import split_features
from sklearn_headmotion.systems._registry import variant_of_fitted

REAL_DEV = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "real_dev"
SYSTEMS = ["mlp-paper", "mlp-context", "natural", "hmm-graf4", "random-smooth", "mean-pose"]
LEARNED = ["mlp-paper", "mlp-context", "natural", "hmm-graf4"]


def _figures(y_true, pred, scale, seconds):
    sync = bootstrap_interval(synchrony_above_chance, y_true, pred, random_state=0)
    return {
        "mse": sequence_mse(y_true, pred, scale=scale),
        "sync": sync.estimate,
        "sync_ci": (sync.low, sync.high),
        "amplitude": amplitude_ratio(y_true, pred),
        "speed": speed_histogram_distance(y_true, pred),
        "seconds": seconds,
    }


def _table(title, rows):
    print(f"\n{title}")
    print(
        f"{'system':16s} {'std. MSE':>9s} {'synchrony [95% interval]':>26s} "
        f"{'amplitude':>9s} {'speed dist':>10s} {'train s':>8s}"
    )
    for name, r in rows.items():
        low, high = r["sync_ci"]
        print(
            f"{name:16s} {r['mse']:9.3f} {r['sync']:+8.3f} [{low:+.3f}, {high:+.3f}]   "
            f"{r['amplitude']:9.2f} {r['speed']:10.3f} {r['seconds']:8.1f}"
        )


def _verdict(label, value, ok):
    print(f"  {label}: {value} -> {'met' if ok else 'NOT met'}")
    return ok


def _naturalness_verdicts(row, max_speed_distance):
    """The natural configuration's amplitude and speed targets."""
    return [
        _verdict(
            "natural: amplitude ratio in [0.8, 1.2]",
            f"{row['amplitude']:.2f}",
            0.8 <= row["amplitude"] <= 1.2,
        ),
        _verdict(
            f"natural: speed-histogram distance <= {max_speed_distance:.2f}",
            f"{row['speed']:.3f}",
            row["speed"] <= max_speed_distance,
        ),
    ]


def synthetic_part():
    data = split_features(make_talking_head_corpus(random_state=0), n_jobs=2)
    X_train, y_train, X_test, y_test = data.X_train, data.y_train, data.X_test, data.y_test
    scale = np.concatenate(y_train).std(axis=0)
    rows, fitted = {}, {}
    for name in SYSTEMS:
        start = time.perf_counter()
        model = variant_of_fitted(name, fitted)  # natural: mlp-context's network again
        if model is None:
            model = make_system(name, random_state=0, n_jobs=2).fit(X_train, y_train)
        fitted[name] = model
        seconds = time.perf_counter() - start
        rows[name] = _figures(y_test, model.predict(X_test), scale, seconds)
    _table("Synthetic corpus, default split (133 train / 30 test sentences)", rows)
    best = min(LEARNED, key=lambda n: rows[n]["mse"])
    nat, smooth = rows["natural"], rows["random-smooth"]
    print("Targets:")
    return [
        _verdict(
            f"lowest standardized MSE of a learned system <= 0.80 ({best})",
            f"{rows[best]['mse']:.3f}",
            rows[best]["mse"] <= 0.80,
        ),
        *_naturalness_verdicts(nat, max_speed_distance=0.10),
        _verdict("natural: synchrony >= +0.15", f"{nat['sync']:+.3f}", nat["sync"] >= 0.15),
        _verdict(
            "smooth random motion: synchrony within +-0.03",
            f"{smooth['sync']:+.3f}",
            abs(smooth["sync"]) <= 0.03,
        ),
    ]


def real_part():
    if not REAL_DEV.is_dir():
        print(f"\n{REAL_DEV} is not here: the real-recording part is skipped.")
        return []
    audio, head, speakers, sr = [], [], [], None
    for folder in ("hdtf_clips", "cnn_anchor"):
        corpus = load_corpus(REAL_DEV / folder, frame_rate=25, center="utterance")
        audio += corpus.audio
        head += Resampler(source_rate=25, target_rate=100).fit_transform(corpus.head)
        speakers += list(corpus.speakers)
        sr = corpus.sr
    X = make_features(sr=sr, n_jobs=2).fit_transform(audio)
    scale = np.concatenate(head).std(axis=0)
    cv = LeaveOneGroupOut()
    rows, predictions = {}, {}
    for name in SYSTEMS:
        start = time.perf_counter()
        pred = cross_val_predict(
            make_system(name, random_state=0), X, head, groups=speakers, cv=cv
        )
        seconds = (time.perf_counter() - start) / cv.get_n_splits(groups=speakers)
        predictions[name] = pred
        rows[name] = _figures(head, pred, scale, seconds)
    n_speakers = len(set(speakers))
    _table(
        f"Real clips ({len(head)} clips, {n_speakers} speakers), leave-one-speaker-out "
        "(seconds: mean per fold)",
        rows,
    )
    nat = rows["natural"]
    paired = bootstrap_interval(
        synchrony_above_chance,
        head,
        predictions["natural"],
        y_pred_reference=predictions["random-smooth"],
        random_state=0,
    )
    half_width = (nat["sync_ci"][1] - nat["sync_ci"][0]) / 2
    print("Targets:")
    return [
        *_naturalness_verdicts(nat, max_speed_distance=0.15),
        _verdict(
            "natural: synchrony above smooth random motion's by at least its interval's "
            "half-width",
            f"difference {paired.difference:+.3f} (paired 95% interval "
            f"[{paired.difference_low:+.3f}, {paired.difference_high:+.3f}]), half-width "
            f"{half_width:.3f}",
            paired.difference >= half_width,
        ),
    ]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", choices=("synthetic", "real", "both"), default="both")
    args = parser.parse_args()
    warnings.simplefilter("ignore", UndefinedMetricWarning)
    verdicts = []
    if args.part in ("synthetic", "both"):
        verdicts += synthetic_part()
    if args.part in ("real", "both"):
        verdicts += real_part()
    print(f"\n{sum(verdicts)} of {len(verdicts)} targets met.")


if __name__ == "__main__":
    main()
