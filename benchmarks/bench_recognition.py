"""Recognizing head-motion classes from speech: better than always guessing the commonest?

1. Selection, on the 133 training sentences of the default synthetic corpus only:
   3-fold cross-validation over utterances (one speaker, so utterance-grouped folds).
   For each class scheme and each number of Gaussians per state (1, 3) the class HMMs
   are trained on two folds and the third is recognized with every combination of
   ``audio_weight`` and stream weights (MFCC, energy, F0) in the grid below; recognition
   weights act at decoding time, so one training per fold serves the whole grid. The
   chosen setting has the best mean Cohen's kappa among those whose frame accuracy is
   at least the always-commonest-class accuracy on the held-out folds (the best kappa
   overall if none is).
2. Test: the chosen settings trained on all 133 sentences, scored on the 30 test
   sentences, with the targets said met or not met:
   graf4 kappa >= 0.25 with frame accuracy at least the commonest-class rate;
   fine6 kappa >= 0.15; kmeans8 accuracy above its commonest-class rate; the recognized
   graf4 system's synchrony above chance above zero beyond its 95% interval.

The chosen settings (42 features) are the defaults of ``make_system("hmm-graf4")`` and
its siblings (``sklearn_headmotion/systems/_registry.py``). The same selection and test run again
with the voicing-aware F0 (``make_features(include_voicing=True)`` and
``paper_voicing_columns()``: F0 unobserved in unvoiced frames, the voicing probability a
stream of its own). Run this script to reproduce them (about 20 minutes on 2 cores;
``--quick``: 16 sentences, two grid points, in seconds).
"""

import itertools
import time
import warnings

import numpy as np
from _bench import benchmark_parser, quick_note, verdict
from sklearn.model_selection import KFold
from sklearn.utils import Bunch

from sklearn_headmotion import (
    bootstrap_interval,
    make_system,
    make_talking_head_corpus,
    paper_stream_weights,
    paper_voicing_columns,
    recognition_rate,
    synchrony_above_chance,
)
from sklearn_headmotion.comparison import split_features

SCHEMES = ("hmm-graf4", "hmm-fine6", "hmm-kmeans8")
N_MIX = (1, 3)
AUDIO_WEIGHTS = (1.0, 0.3, 0.1, 0.03)
STREAMS = ((1, 1, 1), (0.2, 1, 1), (0, 1, 1), (0.1, 1, 3), (0, 1, 3), (0.05, 0.5, 2))
# With the voicing column: (mfcc, energy, f0, voicing).
VOICED_STREAMS = ((0, 1, 1, 1), (0, 1, 3, 1), (0.05, 1, 2, 1), (0, 1, 1, 0.3), (0, 1, 2, 2))
#: ``--quick``: 16 sentences, the systems' small settings and a grid of two points.
QUICK = False


def _scores(model, X, y, train_labels):
    """Accuracy, kappa and the commonest training class's accuracy on (X, y)."""
    true = model.motion_labels(y)
    recognised = model.recognize(X)
    commonest = np.bincount(np.concatenate(train_labels)).argmax()
    frames = np.concatenate(true)
    return (
        recognition_rate(true, recognised),
        recognition_rate(true, recognised, score="kappa"),
        float(np.mean(frames == commonest)),
    )


def _stream_weights(streams):
    mfcc, energy, f0, *voicing = streams
    return paper_stream_weights(
        mfcc=mfcc, energy=energy, f0=f0, voicing=voicing[0] if voicing else None
    )


def _model(name, voiced, **params):
    model = make_system(name, random_state=0, n_jobs=2, quick=QUICK).set_params(**params)
    return model.set_params(**paper_voicing_columns()) if voiced else model


def select(name, X, y, voiced=False):
    """Mean (accuracy, kappa, baseline) of every setting over folds of the training set."""
    results = {}
    for n_mix in N_MIX:
        for train, valid in KFold(3, shuffle=True, random_state=0).split(X):
            model = _model(name, voiced, n_mix=n_mix, stream_weights=None)
            model.fit([X[i] for i in train], [y[i] for i in train])
            train_labels = model.motion_labels([y[i] for i in train])
            X_valid, y_valid = [X[i] for i in valid], [y[i] for i in valid]
            grid = itertools.product(AUDIO_WEIGHTS, VOICED_STREAMS if voiced else STREAMS)
            for audio_weight, streams in grid:
                model.set_params(
                    audio_weight=audio_weight, stream_weights=_stream_weights(streams)
                )
                key = (n_mix, audio_weight, streams)
                results.setdefault(key, []).append(_scores(model, X_valid, y_valid, train_labels))
    means = {key: np.mean(values, axis=0) for key, values in results.items()}
    beating = {k: v for k, v in means.items() if v[0] >= v[2]}
    pool = beating or means
    best = max(pool, key=lambda k: pool[k][1])
    return best, means[best], bool(beating)


def _test(name, chosen, data, voiced):
    n_mix, audio_weight, streams = chosen
    model = _model(
        name,
        voiced,
        n_mix=n_mix,
        audio_weight=audio_weight,
        stream_weights=_stream_weights(streams),
    )
    model.fit(data.X_train, data.y_train)
    acc, kappa, base = _scores(model, data.X_test, data.y_test, model.motion_labels(data.y_train))
    return acc, kappa, base, model


def main():
    global QUICK, N_MIX, AUDIO_WEIGHTS, STREAMS, VOICED_STREAMS
    QUICK = benchmark_parser(__doc__).parse_args().quick
    quick_note(QUICK)
    if QUICK:
        N_MIX, AUDIO_WEIGHTS = (1,), (0.3,)
        STREAMS, VOICED_STREAMS = STREAMS[:2], VOICED_STREAMS[:2]
    warnings.simplefilter("ignore")
    corpus = make_talking_head_corpus(random_state=0, **({"n_utterances": 16} if QUICK else {}))
    voiced = split_features(corpus, include_voicing=True, n_jobs=2)
    variants = {
        "42 features": (_without_voicing(voiced), False),
        "45 with voicing-aware F0": (voiced, True),
    }
    print("1. Selection by 3-fold cross-validation on the 133 training sentences")
    chosen = {}
    for variant, (data, voiced) in variants.items():
        for name in SCHEMES:
            start = time.perf_counter()
            best, (acc, kappa, base), beats = select(name, data.X_train, data.y_train, voiced)
            chosen[variant, name] = best
            n_mix, audio_weight, streams = best
            print(
                f"  {name} ({variant}): n_mix={n_mix}, audio_weight={audio_weight}, stream "
                f"weights {streams}; held-out accuracy {acc:.1%} (always-commonest "
                f"{base:.1%}), kappa {kappa:.3f}{'' if beats else ' (none beat the baseline)'}"
                f" [{time.perf_counter() - start:.0f} s]"
            )
    print("\n2. Test sentences (30), chosen settings trained on all 133")
    print(f"  {'scheme':12s} {'features':26s} {'accuracy':>9s} {'commonest':>10s} {'kappa':>7s}")
    results = {}
    for variant, (data, voiced) in variants.items():
        for name in SCHEMES:
            results[variant, name] = _test(name, chosen[variant, name], data, voiced)
            acc, kappa, base, _ = results[variant, name]
            print(f"  {name:12s} {variant:26s} {acc:9.1%} {base:10.1%} {kappa:7.3f}")
    default = make_system("hmm-graf4")
    graf4_choice = chosen["42 features", "hmm-graf4"]
    print(
        "  make_system('hmm-graf4') uses the 42-feature choice: "
        f"{'yes' if (default.n_mix, default.audio_weight) == graf4_choice[:2] else 'NO'}"
    )
    data = variants["42 features"][0]
    acc, kappa, base, graf4 = results["42 features", "hmm-graf4"]
    fine6, kmeans8 = results["42 features", "hmm-fine6"], results["42 features", "hmm-kmeans8"]
    sync = bootstrap_interval(
        synchrony_above_chance, data.y_test, graf4.predict(data.X_test), random_state=0
    )
    checks = [
        ("graf4 kappa >= 0.25", f"{kappa:.3f}", kappa >= 0.25),
        ("graf4 accuracy >= commonest-class rate", f"{acc:.1%} vs {base:.1%}", acc >= base),
        ("fine6 kappa >= 0.15", f"{fine6[1]:.3f}", fine6[1] >= 0.15),
        (
            "kmeans8 accuracy > commonest-class rate",
            f"{kmeans8[0]:.1%} vs {kmeans8[2]:.1%}",
            kmeans8[0] > kmeans8[2],
        ),
        (
            "recognized graf4: synchrony above zero beyond its interval",
            f"{sync.estimate:+.3f} [{sync.low:+.3f}, {sync.high:+.3f}]",
            sync.low > 0,
        ),
    ]
    print("Targets (the named systems, 42 features):")
    verdicts = []
    for label, value, ok in checks:
        print(f"  {label}: {value} -> {verdict(ok)}")
        verdicts.append(ok)
    print(f"\n{sum(verdicts)} of {len(verdicts)} targets met.")


def _without_voicing(data):
    """The 42 features: the 45 less the voicing column and its two deltas."""
    layout = paper_voicing_columns()
    stride = layout["f0_columns"][1] - layout["f0_columns"][0]  # columns per delta block
    columns = [layout["voicing_column"] + k * stride for k in range(3)]
    return Bunch(
        **{
            **data,
            "X_train": [np.delete(x, columns, axis=1) for x in data.X_train],
            "X_test": [np.delete(x, columns, axis=1) for x in data.X_test],
        }
    )


if __name__ == "__main__":
    main()
