"""Recognising head-motion classes from speech: better than always guessing the commonest?

1. Selection, on the 133 training sentences of the default synthetic corpus only:
   3-fold cross-validation over utterances (one speaker, so utterance-grouped folds).
   For each class scheme and each number of Gaussians per state (1, 3) the class HMMs
   are trained on two folds and the third is recognised with every combination of
   ``audio_weight`` and stream weights (MFCC, energy, F0) in the grid below; recognition
   weights act at decoding time, so one training per fold serves the whole grid. The
   chosen setting has the best mean Cohen's kappa among those whose frame accuracy is
   at least the always-commonest-class accuracy on the held-out folds (the best kappa
   overall if none is).
2. Test: the chosen settings trained on all 133 sentences, scored on the 30 test
   sentences, with the targets said met or not met:
   graf4 kappa >= 0.25 with frame accuracy at least the commonest-class rate;
   fine6 kappa >= 0.15; kmeans8 accuracy above its commonest-class rate; the recognised
   graf4 system's synchrony above chance above zero beyond its 95% interval.

The chosen settings are the defaults of ``make_system("hmm-graf4")`` and its siblings
(``sklearn_headmotion/systems.py``); run this script to reproduce them (about 10 minutes
on 2 cores).
"""

import itertools
import time
import warnings

import numpy as np
from sklearn.model_selection import KFold

from sklearn_headmotion import (
    bootstrap_interval,
    make_system,
    make_talking_head_corpus,
    paper_stream_weights,
    recognition_rate,
    synchrony_above_chance,
)
from sklearn_headmotion.comparison import split_features

SCHEMES = ("hmm-graf4", "hmm-fine6", "hmm-kmeans8")
N_MIX = (1, 3)
AUDIO_WEIGHTS = (1.0, 0.3, 0.1, 0.03)
STREAMS = ((1, 1, 1), (0.2, 1, 1), (0, 1, 1), (0.1, 1, 3), (0, 1, 3), (0.05, 0.5, 2))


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


def select(name, X, y):
    """Mean (accuracy, kappa, baseline) of every setting over folds of the training set."""
    results = {}
    for n_mix in N_MIX:
        for train, valid in KFold(3, shuffle=True, random_state=0).split(X):
            model = make_system(name, random_state=0, n_jobs=2).set_params(n_mix=n_mix)
            model.fit([X[i] for i in train], [y[i] for i in train])
            train_labels = model.motion_labels([y[i] for i in train])
            X_valid, y_valid = [X[i] for i in valid], [y[i] for i in valid]
            for audio_weight, streams in itertools.product(AUDIO_WEIGHTS, STREAMS):
                weights = paper_stream_weights(mfcc=streams[0], energy=streams[1], f0=streams[2])
                model.set_params(audio_weight=audio_weight, stream_weights=weights)
                key = (n_mix, audio_weight, streams)
                results.setdefault(key, []).append(_scores(model, X_valid, y_valid, train_labels))
    means = {key: np.mean(values, axis=0) for key, values in results.items()}
    beating = {k: v for k, v in means.items() if v[0] >= v[2]}
    pool = beating or means
    best = max(pool, key=lambda k: pool[k][1])
    return best, means[best], bool(beating)


def main():
    warnings.simplefilter("ignore")
    data = split_features(make_talking_head_corpus(random_state=0), n_jobs=2)
    X_train, y_train, X_test, y_test = data.X_train, data.y_train, data.X_test, data.y_test
    print("1. Selection by 3-fold cross-validation on the 133 training sentences")
    chosen = {}
    for name in SCHEMES:
        start = time.perf_counter()
        best, (acc, kappa, base), beats = select(name, X_train, y_train)
        chosen[name] = best
        n_mix, audio_weight, streams = best
        print(
            f"  {name}: n_mix={n_mix}, audio_weight={audio_weight}, stream weights "
            f"(mfcc, energy, f0)={streams}; held-out accuracy {acc:.1%} (always-commonest "
            f"{base:.1%}), kappa {kappa:.3f}{'' if beats else ' (none beat the baseline)'}"
            f" [{time.perf_counter() - start:.0f} s]"
        )
    print("\n2. Test sentences (30), chosen settings trained on all 133")
    print(f"  {'scheme':12s} {'accuracy':>9s} {'commonest':>10s} {'kappa':>7s}  default?")
    verdicts, results = [], {}
    for name in SCHEMES:
        n_mix, audio_weight, streams = chosen[name]
        default = make_system(name)
        model = make_system(name, random_state=0, n_jobs=2).set_params(
            n_mix=n_mix,
            audio_weight=audio_weight,
            stream_weights=paper_stream_weights(mfcc=streams[0], energy=streams[1], f0=streams[2]),
        )
        model.fit(X_train, y_train)
        acc, kappa, base = _scores(model, X_test, y_test, model.motion_labels(y_train))
        same = (
            default.n_mix == n_mix
            and default.audio_weight == audio_weight
            and np.allclose(default.stream_weights, model.stream_weights)
        )
        results[name] = (acc, kappa, base, model)
        print(f"  {name:12s} {acc:9.1%} {base:10.1%} {kappa:7.3f}  {'yes' if same else 'NO'}")
    acc, kappa, base, graf4 = results["hmm-graf4"]
    sync = bootstrap_interval(
        synchrony_above_chance, y_test, graf4.predict(X_test), random_state=0
    )
    checks = [
        ("graf4 kappa >= 0.25", f"{kappa:.3f}", kappa >= 0.25),
        ("graf4 accuracy >= commonest-class rate", f"{acc:.1%} vs {base:.1%}", acc >= base),
        ("fine6 kappa >= 0.15", f"{results['hmm-fine6'][1]:.3f}", results["hmm-fine6"][1] >= 0.15),
        (
            "kmeans8 accuracy > commonest-class rate",
            f"{results['hmm-kmeans8'][0]:.1%} vs {results['hmm-kmeans8'][2]:.1%}",
            results["hmm-kmeans8"][0] > results["hmm-kmeans8"][2],
        ),
        (
            "recognised graf4: synchrony above zero beyond its interval",
            f"{sync.estimate:+.3f} [{sync.low:+.3f}, {sync.high:+.3f}]",
            sync.low > 0,
        ),
    ]
    print("Targets:")
    for label, value, ok in checks:
        print(f"  {label}: {value} -> {'met' if ok else 'NOT met'}")
        verdicts.append(ok)
    print(f"\n{sum(verdicts)} of {len(verdicts)} targets met.")


if __name__ == "__main__":
    main()
