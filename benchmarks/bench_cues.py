"""Which cues beyond loudness tell when a head moves? Chosen by nested cross-validation.

Candidates for ``natural``'s intensity model (``TimedMotionRegressor(intensity_cues=)``):
the loudness alone, with pitch (log F0 and its rate of change), with pauses, and with
every feature column. Outer folds leave one speaker of the 20 real development clips
out; inside each, the candidate is chosen by its deterministic ceiling (the speed
synchrony of the intensity itself, a head whose speed is exactly the prediction) in
leave-one-speaker-out folds over the training speakers only, so the outer speaker is
never seen by the choice. Then the chosen candidate is fitted on all training speakers
and its sampled motion scored on the outer speaker.

Printed: each candidate's outer ceiling and sampled speed synchrony with 95% bootstrap
intervals over clips, the choices of the nested CV, and the nested-CV system's sampled
speed synchrony against the loudness alone (paired). What is shipped is what the choice
says; there is no target.

Run: ``python benchmarks/bench_cues.py`` (about 6 minutes on 2 cores; ``--quick``: the
first 8 clips, two candidates).
"""

import sys
from collections import Counter

import numpy as np
from _bench import benchmark_parser, quick_note
from _real_clips import load_real_clips
from sklearn.model_selection import LeaveOneGroupOut

from sklearn_headmotion import TimedMotionRegressor, bootstrap_interval, speed_synchrony
from sklearn_headmotion.models._rhythm import fit_velocity_rhythm, max_rhythm_order, rhythm_delay

CANDIDATES = {
    "loudness": None,
    "loudness + pitch": ("pitch",),
    "loudness + pauses": ("pauses",),
    "loudness + all features": ("features",),
}


def _intensity_model(cues, X, y):
    """The intensity model alone (no generation): what the ceiling needs, quickly."""
    model = TimedMotionRegressor(intensity_cues=cues, random_state=0)
    model.rhythm_delay_ = rhythm_delay(*fit_velocity_rhythm(y, max_rhythm_order(100.0)))
    model._learn_intensity(X, y)
    return model


def _ceiling_motion(model, X):
    """Heads whose speed is exactly the predicted intensity (one angle moving)."""
    out = []
    for x in X:
        angle = np.cumsum(model._intensity(x)) / model.frame_rate
        out.append(np.column_stack([angle, np.zeros_like(angle), np.zeros_like(angle)]))
    return out


def _ceiling(cues, X, y, train, test):
    model = _intensity_model(cues, [X[i] for i in train], [y[i] for i in train])
    return _ceiling_motion(model, [X[i] for i in test])


def _choose(candidates, X, y, groups):
    """The candidate with the best inner leave-one-speaker-out ceiling."""
    scores = {}
    for name, cues in candidates.items():
        pred = [None] * len(X)
        for train, test in LeaveOneGroupOut().split(X, groups=groups):
            for i, p in zip(test, _ceiling(cues, X, y, train, test)):
                pred[i] = p
        scores[name] = speed_synchrony(y, pred)
    return max(scores, key=scores.get)


def _interval(y, pred, reference=None):
    return bootstrap_interval(
        speed_synchrony, y, pred, y_pred_reference=reference, n_resamples=1000, random_state=0
    )


def main():
    parser = benchmark_parser(__doc__)
    args = parser.parse_args()
    quick_note(args.quick)
    real = load_real_clips(max_clips=5 if args.quick else None)
    if real is None:
        print("The real development clips are not here: nothing to measure.")
        return 0
    candidates = dict(list(CANDIDATES.items())[:2]) if args.quick else CANDIDATES
    X, y, groups = real.X, real.head, real.speakers
    n = len(X)
    ceilings = {name: [None] * n for name in candidates}
    sampled = {name: [None] * n for name in candidates}
    nested, chosen = [None] * n, []
    for train, test in LeaveOneGroupOut().split(X, groups=groups):
        inner = _choose(candidates, [X[i] for i in train], [y[i] for i in train], groups[train])
        chosen.append(inner)
        for name, cues in candidates.items():
            for i, p in zip(test, _ceiling(cues, X, y, train, test)):
                ceilings[name][i] = p
            model = TimedMotionRegressor(intensity_cues=cues, random_state=0)
            model.fit([X[i] for i in train], [y[i] for i in train])
            for i, p in zip(test, model.predict([X[i] for i in test])):
                sampled[name][i] = p
                if name == inner:
                    nested[i] = p
    print(f"{n} real clips of {len(set(groups))} speakers, leave-one-speaker-out")
    print(f"{'candidate':26s} {'ceiling (deterministic)':>26s} {'sampled speed synchrony':>26s}")
    for name in candidates:
        c, s = _interval(y, ceilings[name]), _interval(y, sampled[name])
        print(
            f"{name:26s} {c.estimate:+.3f} [{c.low:+.3f}, {c.high:+.3f}]      "
            f"{s.estimate:+.3f} [{s.low:+.3f}, {s.high:+.3f}]"
        )
    counts = Counter(chosen)
    print(
        "nested CV chose: "
        + ", ".join(f"{k} in {v} of {len(chosen)} folds" for k, v in counts.items())
    )
    versus = _interval(y, nested, sampled["loudness"])
    low, high = versus.difference_low, versus.difference_high
    print(
        f"nested-CV system: sampled speed synchrony {versus.estimate:+.3f}; against the "
        f"loudness alone {versus.difference:+.3f} [{low:+.3f}, {high:+.3f}]"
    )
    print(f"shipped: {counts.most_common(1)[0][0]} (the choice of most folds)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
