"""Does the generated motion move when the speech says so, and like a person?

Two parts, each a table with one row per system and the targets, each said met or not:

1. the default split of the synthetic corpus (133 training, 30 test sentences);
2. the real development clips in ../shared/data/real_dev/ (20 clips of 14 speakers),
   leave-one-speaker-out: every clip is predicted by systems trained on the other
   speakers' clips only, so no setting is ever fitted or chosen on the clips it is
   scored on (each system chooses its own hyperparameters inside its training clips).
   Angles are centred per clip (their offsets are not calibrated).

Columns: speed synchrony (the head's speed against the truth's, above chance) and angle
synchrony (``synchrony_above_chance``), each with its 95% bootstrap interval over
utterances; beat alignment with the speech onsets (the recorded motion's own score on
the first line); the lag of the peak of head speed against log energy (s; positive: the
head leads); amplitude ratio; speed-histogram distance; standardized MSE; the rhythm:
velocity-spectrum and angle-coupling distances (the recorded motion's own split-half
figures on the first line, their floors). ``natural``
is scored as ``predict`` returns it and as two more takes from ``sample`` (random_state
0 and 1); the HMM system as its MLPG trajectory and as a sampled take.

The real-clip targets, all for ``natural`` (and for each of its takes):
speed synchrony >= +0.20 and above ``energy-timed``'s beyond the paired 95% interval;
beat alignment closer to the truth's than smooth random motion's is; peak lag within
100 ms of the truth's; amplitude ratio in [0.8, 1.2]; speed-histogram distance at most
smooth random motion's; angle synchrony above smooth random motion's beyond the paired
interval; two takes differ (standard deviation of their difference at least half the
truth's); and the rhythm: spectrum distance at most 1.5x the truth's split-half floor
and below energy-timed's and smooth random motion's beyond the paired interval,
coupling distance below smooth random motion's.

Run: ``python benchmarks/bench_motion.py`` (about 8 minutes on 2 cores; ``--quick``: a
small synthetic corpus and the first 6 real clips, three of their speakers' folds, with
the systems' small settings).
"""

import time
import warnings

import numpy as np
from _bench import benchmark_parser, quick_note, verdict
from _real_clips import load_real_clips
from sklearn.exceptions import UndefinedMetricWarning
from sklearn.model_selection import LeaveOneGroupOut

from sklearn_headmotion import (
    amplitude_ratio,
    angle_coupling_distance,
    beat_alignment,
    bootstrap_interval,
    make_system,
    make_talking_head_corpus,
    sequence_mse,
    speech_motion_lag,
    speech_onsets,
    speed_histogram_distance,
    speed_synchrony,
    split_half_distance,
    synchrony_above_chance,
    velocity_spectrum_distance,
)
from sklearn_headmotion.comparison import split_features
from sklearn_headmotion.models._loudness import PAPER_ENERGY_COLUMN

SYNTHETIC_SYSTEMS = ["mlp-context", "natural", "energy-timed", "hmm-graf4", "random-smooth"]
REAL_SYSTEMS = [
    "natural",
    "energy-timed",
    "random-smooth",
    "mlp-context",
    "hmm-graf4",
    "mean-pose",
]
#: Systems scored on sampled takes too: name -> random states of the takes.
SAMPLED = {"natural": (0, 1), "hmm-graf4": (0,)}


def _interval(metric, y, pred):
    result = bootstrap_interval(metric, y, pred, random_state=0)
    return result.estimate, (result.low, result.high)


def _figures(y, pred, timing, scale):
    onsets, energy = timing
    speed, speed_ci = _interval(speed_synchrony, y, pred)
    sync, sync_ci = _interval(synchrony_above_chance, y, pred)
    try:
        lag = speech_motion_lag(pred, energy).peak_lag
        beat = beat_alignment(onsets, pred)
    except ValueError:  # a still head has no lag and no beat
        lag = beat = float("nan")
    return {
        "speed": speed,
        "speed_ci": speed_ci,
        "sync": sync,
        "sync_ci": sync_ci,
        "beat": beat,
        "lag": lag,
        "amplitude": amplitude_ratio(y, pred),
        "speed_distance": speed_histogram_distance(y, pred),
        "mse": sequence_mse(y, pred, scale=scale),
        "spectrum": velocity_spectrum_distance(y, pred),
        "coupling": angle_coupling_distance(y, pred),
    }


def _truth_figures(y, timing):
    """The recorded motion's own beat alignment and lag, and its split-half rhythm."""
    onsets, energy = timing
    return {
        "beat": beat_alignment(onsets, y),
        "lag": speech_motion_lag(y, energy).peak_lag,
        "spectrum": split_half_distance(y, random_state=0),
        "coupling": split_half_distance(y, metric="angle_coupling_distance", random_state=0),
    }


def _table(title, rows, truth):
    print(f"\n{title}")
    print(
        f"{'system':22s} {'speed synchrony':>24s} {'angle synchrony':>24s} {'beat':>6s} "
        f"{'lag s':>6s} {'ampl.':>6s} {'speed d.':>8s} {'std MSE':>8s} {'spectrum':>8s} "
        f"{'coupling':>8s}"
    )
    print(
        f"{'recorded motion':22s} {'':>24s} {'':>24s} {truth['beat']:6.3f} {truth['lag']:+6.2f} "
        f"{'':>6s} {'':>8s} {'':>8s} {truth['spectrum']:8.3f} {truth['coupling']:8.3f} "
        "(split half)"
    )
    for name, r in rows.items():
        print(
            f"{name:22s} {r['speed']:+7.3f} [{r['speed_ci'][0]:+.3f}, {r['speed_ci'][1]:+.3f}] "
            f"{r['sync']:+7.3f} [{r['sync_ci'][0]:+.3f}, {r['sync_ci'][1]:+.3f}] "
            f"{r['beat']:6.3f} {r['lag']:+6.2f} {r['amplitude']:6.2f} "
            f"{r['speed_distance']:8.3f} {r['mse']:8.3f} {r['spectrum']:8.3f} "
            f"{r['coupling']:8.3f}"
        )


def _verdict(label, value, ok, indent="  "):
    print(f"{indent}{label}: {value} -> {verdict(ok)}")
    return ok


#: ``--quick``: small inputs and the systems' small settings.
QUICK = False


def _fit_predict(name, X_train, y_train, X_test):
    """Predictions of one system, and its sampled takes where it has them."""
    model = make_system(name, random_state=0, n_jobs=2, quick=QUICK).fit(X_train, y_train)
    out = {name: model.predict(X_test)}
    for seed in SAMPLED.get(name, ()):
        out[f"{name} take {seed}"] = [t[0] for t in model.sample(X_test, random_state=seed)]
    return out


def synthetic_part():
    corpus = make_talking_head_corpus(random_state=0, **({"n_utterances": 16} if QUICK else {}))
    data = split_features(corpus, n_jobs=2)
    scale = np.concatenate(data.y_train).std(axis=0)
    energy = [x[:, PAPER_ENERGY_COLUMN] for x in data.X_test]
    timing = (speech_onsets([corpus.audio[i] for i in data.test], sr=corpus.sr), energy)
    predictions = {}
    for name in SYNTHETIC_SYSTEMS:
        predictions.update(_fit_predict(name, data.X_train, data.y_train, data.X_test))
    rows = {k: _figures(data.y_test, p, timing, scale) for k, p in predictions.items()}
    truth = _truth_figures(data.y_test, timing)
    n_train, n_test = len(data.X_train), len(data.X_test)
    _table(f"Synthetic corpus, default split ({n_train} train / {n_test} test)", rows, truth)
    nat, smooth = rows["natural"], rows["random-smooth"]
    print("Targets:")
    return [
        _verdict(
            "mlp-context: standardized MSE <= 0.80",
            f"{rows['mlp-context']['mse']:.3f}",
            rows["mlp-context"]["mse"] <= 0.80,
        ),
        _verdict(
            "natural: amplitude ratio in [0.8, 1.2]",
            f"{nat['amplitude']:.2f}",
            0.8 <= nat["amplitude"] <= 1.2,
        ),
        _verdict(
            "natural: speed-histogram distance <= 0.10",
            f"{nat['speed_distance']:.3f}",
            nat["speed_distance"] <= 0.10,
        ),
        _verdict("natural: angle synchrony >= +0.15", f"{nat['sync']:+.3f}", nat["sync"] >= 0.15),
        _verdict(
            "smooth random motion: angle synchrony within +-0.03",
            f"{smooth['sync']:+.3f}",
            abs(smooth["sync"]) <= 0.03,
        ),
    ]


def _leave_one_speaker_out(real):
    """Every system's predictions of every clip, from the other speakers' clips."""
    predictions = {}
    seconds = {}
    folds = list(LeaveOneGroupOut().split(real.X, groups=real.speakers))
    for name in REAL_SYSTEMS:
        start = time.perf_counter()
        for train, test in folds[:3] if QUICK else folds:
            fold = _fit_predict(
                name,
                [real.X[i] for i in train],
                [real.head[i] for i in train],
                [real.X[i] for i in test],
            )
            for key, pred in fold.items():
                predictions.setdefault(key, [None] * len(real.X))
                for i, p in zip(test, pred):
                    predictions[key][i] = p
        seconds[name] = time.perf_counter() - start
        print(f"  {name}: {seconds[name]:.0f} s for {len(set(real.speakers))} folds", flush=True)
    return predictions


def _paired(metric, y, pred, reference):
    result = bootstrap_interval(metric, y, pred, y_pred_reference=reference, random_state=0)
    return result.difference, result.difference_low, result.difference_high


def _real_targets(label, row, pred, rows, predictions, truth, head, indent="  "):
    """The targets of one scored motion of the recommended system; list of booleans."""
    rule, smooth = rows["energy-timed"], rows["random-smooth"]
    speed_diff = _paired(speed_synchrony, head, pred, predictions["energy-timed"])
    sync_diff = _paired(synchrony_above_chance, head, pred, predictions["random-smooth"])
    beat_gap, smooth_gap = abs(row["beat"] - truth["beat"]), abs(smooth["beat"] - truth["beat"])
    return [
        _verdict(
            f"{label}: speed synchrony >= +0.20",
            f"{row['speed']:+.3f}",
            row["speed"] >= 0.20,
            indent,
        ),
        _verdict(
            f"{label}: speed synchrony above energy-timed's ({rule['speed']:+.3f}) beyond the "
            "paired interval",
            f"difference {speed_diff[0]:+.3f} [{speed_diff[1]:+.3f}, {speed_diff[2]:+.3f}]",
            speed_diff[1] > 0,
            indent,
        ),
        _verdict(
            f"{label}: beat alignment closer to the truth's ({truth['beat']:.3f}) than smooth "
            f"random motion's ({smooth['beat']:.3f})",
            f"{row['beat']:.3f} (gap {beat_gap:.3f} vs {smooth_gap:.3f})",
            beat_gap < smooth_gap,
            indent,
        ),
        _verdict(
            f"{label}: speed/energy peak lag within 0.1 s of the truth's ({truth['lag']:+.2f} s)",
            f"{row['lag']:+.2f} s",
            abs(row["lag"] - truth["lag"]) <= 0.1 + 1e-9,
            indent,
        ),
        _verdict(
            f"{label}: amplitude ratio in [0.8, 1.2]",
            f"{row['amplitude']:.2f}",
            0.8 <= row["amplitude"] <= 1.2,
            indent,
        ),
        _verdict(
            f"{label}: speed-histogram distance <= smooth random motion's "
            f"({smooth['speed_distance']:.3f})",
            f"{row['speed_distance']:.3f}",
            row["speed_distance"] <= smooth["speed_distance"],
            indent,
        ),
        _verdict(
            f"{label}: angle synchrony above smooth random motion's beyond the paired interval",
            f"difference {sync_diff[0]:+.3f} [{sync_diff[1]:+.3f}, {sync_diff[2]:+.3f}]",
            sync_diff[1] > 0,
            indent,
        ),
    ]


def _rhythm_targets(rows, predictions, truth, head):
    """The rhythm targets of ``natural`` on the real clips."""
    nat = rows["natural"]
    verdicts = [
        _verdict(
            f"natural: velocity-spectrum distance at most 1.5x the truth's split-half floor "
            f"({truth['spectrum']:.3f})",
            f"{nat['spectrum']:.3f} ({nat['spectrum'] / truth['spectrum']:.2f}x)",
            nat["spectrum"] <= 1.5 * truth["spectrum"],
        )
    ]
    for reference in ("energy-timed", "random-smooth"):
        diff = _paired(
            velocity_spectrum_distance, head, predictions["natural"], predictions[reference]
        )
        verdicts.append(
            _verdict(
                f"natural: spectrum distance below {reference}'s "
                f"({rows[reference]['spectrum']:.3f}) beyond the paired interval",
                f"difference {diff[0]:+.3f} [{diff[1]:+.3f}, {diff[2]:+.3f}]",
                diff[2] < 0,
            )
        )
    verdicts.append(
        _verdict(
            f"natural: angle-coupling distance below smooth random motion's "
            f"({rows['random-smooth']['coupling']:.3f}; floor {truth['coupling']:.3f})",
            f"{nat['coupling']:.3f}",
            nat["coupling"] < rows["random-smooth"]["coupling"],
        )
    )
    return verdicts


def real_part():
    real = load_real_clips(max_clips=6 if QUICK else None)
    if real is None:
        print("\nThe real development clips are not here: the real-recording part is skipped.")
        return []
    print(f"\nReal clips: leave-one-speaker-out over {len(set(real.speakers))} speakers")
    predictions = _leave_one_speaker_out(real)
    if QUICK:  # only the clips the three folds predicted
        scored = [i for i, p in enumerate(predictions["natural"]) if p is not None]
        predictions = {k: [p[i] for i in scored] for k, p in predictions.items()}
        real.update(
            audio=[real.audio[i] for i in scored],
            head=[real.head[i] for i in scored],
            energy=[real.energy[i] for i in scored],
        )
    head = real.head
    scale = np.concatenate(head).std(axis=0)
    timing = (speech_onsets(real.audio, sr=real.sr), real.energy)
    rows = {k: _figures(head, p, timing, scale) for k, p in predictions.items()}
    truth = _truth_figures(head, timing)
    _table(f"Real clips ({len(head)} clips), leave-one-speaker-out", rows, truth)
    print("Targets:")
    verdicts = _real_targets(
        "natural", rows["natural"], predictions["natural"], rows, predictions, truth, head
    )
    takes = [predictions[f"natural take {seed}"] for seed in SAMPLED["natural"]]
    difference = np.concatenate([a - b for a, b in zip(*takes)]).std()
    verdicts.append(
        _verdict(
            "natural: two takes (random_state 0 and 1) differ: std of their difference >= half "
            "the truth's",
            f"{difference:.2f} vs {0.5 * np.concatenate(head).std():.2f} degrees",
            difference >= 0.5 * np.concatenate(head).std(),
        )
    )
    verdicts += _rhythm_targets(rows, predictions, truth, head)
    for seed in SAMPLED["natural"]:
        key = f"natural take {seed}"
        print(f"  {key}:")
        each = _real_targets(
            key, rows[key], predictions[key], rows, predictions, truth, head, "    "
        )
        verdicts.append(
            _verdict(f"{key} meets every target above", f"{sum(each)} of {len(each)}", all(each))
        )
    return verdicts


def main():
    global QUICK
    parser = benchmark_parser(__doc__)
    parser.add_argument("--part", choices=("synthetic", "real", "both"), default="both")
    args = parser.parse_args()
    QUICK = args.quick
    quick_note(QUICK)
    warnings.simplefilter("ignore", UndefinedMetricWarning)
    verdicts = []
    if args.part in ("synthetic", "both"):
        verdicts += synthetic_part()
    if args.part in ("real", "both"):
        verdicts += real_part()
    print(f"\n{sum(verdicts)} of {len(verdicts)} targets met.")


if __name__ == "__main__":
    main()
