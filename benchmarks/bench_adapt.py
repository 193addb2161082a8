"""Does a minute of one speaker adapt the multi-speaker model to move like them?

``natural`` is fitted on the 13 hdtf clips (13 speakers), the prior. It is adapted
(``TimedMotionRegressor.adapt``, prior strength 30 s) on 2 consecutive clips of the
cnn anchor (about 20 s) and scored on the anchor's other 5 clips, for each of the 7
choices of the first clip. The 35 scored (choice, clip) predictions are pooled, and the
adapted model is compared with the unadapted one on the same clips by paired bootstrap
intervals.

Targets: the adapted model's amplitude error (``|log amplitude ratio|``), velocity-
spectrum distance and speed-histogram distance are below the unadapted model's beyond
the paired 95% interval; its speed synchrony is not lower beyond it, and is above the
energy-timed rule's (fitted on the same hdtf clips) beyond it. Then the curve of
these figures against the adaptation data: 1, 2, 4 and 6 clips (about 10, 20, 40 and
60 s), every rotation.

Run: ``python benchmarks/bench_adapt.py`` (about 2 minutes on 2 cores; ``--quick``: the
first 3 choices of 2 clips, no curve).
"""

import sys

import numpy as np
from _bench import benchmark_parser, quick_note, verdict
from _real_clips import load_real_clips

from sklearn_headmotion import (
    amplitude_ratio,
    bootstrap_interval,
    make_system,
    speed_histogram_distance,
    speed_synchrony,
    velocity_spectrum_distance,
)
from sklearn_headmotion.metrics import _log_ratio_error

#: ``|log amplitude ratio|``: 0 for the truth's amplitude, as far for half as for twice
#: (the metric of ``amplitude_scorer``).
amplitude_error = _log_ratio_error(amplitude_ratio)


#: Figure -> (metric, whether greater is better).
FIGURES = {
    "amplitude error": (amplitude_error, False),
    "spectrum distance": (velocity_spectrum_distance, False),
    "speed distance": (speed_histogram_distance, False),
    "speed synchrony": (speed_synchrony, True),
}


def _split(real):
    hdtf = [i for i, s in enumerate(real.speakers) if s.startswith("hdtf_clips/")]
    anchor = [i for i, s in enumerate(real.speakers) if s.startswith("cnn_anchor/")]
    return hdtf, anchor


def _rotations(anchor, n_clips, n_choices):
    """(adaptation clips, test clips) for each choice of the first adaptation clip."""
    out = []
    for first in range(n_choices):
        chosen = [anchor[(first + k) % len(anchor)] for k in range(n_clips)]
        out.append((chosen, [i for i in anchor if i not in chosen]))
    return out


def _rule_predictions(rule, real, rotations):
    """The energy-timed rule's predictions of the same (rotation, test clip) pairs."""
    return [p for _, test in rotations for p in rule.predict([real.X[i] for i in test])]


def _pooled_predictions(prior, real, rotations):
    """Truths, unadapted and adapted predictions of every (rotation, test clip)."""
    truth, unadapted, adapted, seconds = [], [], [], []
    for k, (train, test) in enumerate(rotations):
        model = prior.adapt(
            [real.X[i] for i in train], [real.head[i] for i in train], random_state=k
        )
        seconds.append(model.adaptation_seconds_)
        X_test = [real.X[i] for i in test]
        truth += [real.head[i] for i in test]
        unadapted += prior.predict(X_test)
        adapted += model.predict(X_test)
    return truth, unadapted, adapted, float(np.mean(seconds))


def _paired(metric, truth, pred, reference):
    result = bootstrap_interval(
        metric, truth, pred, y_pred_reference=reference, n_resamples=1000, random_state=0
    )
    return result


def main():
    parser = benchmark_parser(__doc__)
    args = parser.parse_args()
    quick_note(args.quick)
    real = load_real_clips()
    if real is None:
        print("The real development clips are not here: nothing to measure.")
        return 0
    hdtf, anchor = _split(real)
    prior = make_system("natural", random_state=0, quick=args.quick)
    prior.fit([real.X[i] for i in hdtf], [real.head[i] for i in hdtf])
    print(f"prior: natural on {len(hdtf)} hdtf clips; speaker: {len(anchor)} cnn_anchor clips")
    n_choices = 3 if args.quick else len(anchor)
    rotations = _rotations(anchor, 2, n_choices)
    truth, unadapted, adapted, seconds = _pooled_predictions(prior, real, rotations)
    print(f"\nAdapted on 2 clips ({seconds:.1f} s on average), {len(truth)} scored predictions")
    met = []
    for name, (metric, greater) in FIGURES.items():
        result = _paired(metric, truth, adapted, unadapted)
        before = metric(truth, unadapted)
        line = (
            f"{name}: unadapted {before:.3f}, adapted {result.estimate:.3f}, difference "
            f"{result.difference:+.3f} [{result.difference_low:+.3f}, "
            f"{result.difference_high:+.3f}]"
        )
        if greater:  # not lower beyond the interval
            ok = result.difference_high >= 0
            print(f"  {line}: not lower beyond the paired interval -> {verdict(ok)}")
        else:
            ok = result.difference_high < 0
            print(f"  {line}: lower beyond the paired interval -> {verdict(ok)}")
        met.append(ok)
    rule = make_system("energy-timed", random_state=0)
    rule.fit([real.X[i] for i in hdtf], [real.head[i] for i in hdtf])
    by_rule = _rule_predictions(rule, real, rotations)
    versus = _paired(speed_synchrony, truth, adapted, by_rule)
    ok = versus.difference_low > 0
    print(
        f"  speed synchrony above the energy-timed rule's ({speed_synchrony(truth, by_rule):.3f})"
        f" beyond the paired interval: difference {versus.difference:+.3f} "
        f"[{versus.difference_low:+.3f}, {versus.difference_high:+.3f}] -> {verdict(ok)}"
    )
    met.append(ok)
    if not args.quick:
        print("\nCurve: figures against the adaptation data (every rotation, pooled)")
        print(f"{'clips':>5s} {'seconds':>8s}  " + "  ".join(f"{n:>17s}" for n in FIGURES))
        base = "  ".join(f"{FIGURES[n][0](truth, unadapted):17.3f}" for n in FIGURES)
        print(f"{0:5d} {0.0:8.1f}  {base}   (unadapted, on the 2-clip test sets)")
        for n_clips in (1, 2, 4, 6):
            t, _, a, s = _pooled_predictions(prior, real, _rotations(anchor, n_clips, len(anchor)))
            row = "  ".join(f"{FIGURES[n][0](t, a):17.3f}" for n in FIGURES)
            print(f"{n_clips:5d} {s:8.1f}  {row}")
    print(f"\n{sum(met)} of {len(met)} targets met.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
