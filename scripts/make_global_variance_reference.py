"""Write ``tests/data/global_variance_reference.npz``: the stored reference of GV generation.

For each case (per-frame statistics and a global-variance model), it stores:

- ``<case>/previous``: the trajectory of the global-variance solver the package shipped
  until 0.1.0.dev0 (commit 40f7d20: ascent steps preconditioned by ``W'PW`` with a line
  search, at most 100 steps), read from git, run with its defaults;
- ``<case>/maximum``: the maximum of the same criterion by the dense oracle
  (``tests/models/dense_mlpg.py:dense_gv_mlpg``: eigendecomposition and Brent's method);
- ``<case>/previous_steps``: how many steps the previous solver took per dimension.

The cases are small synthetic statistics (the test suite's ``_noisy_statistics``) and the
first 500 frames of statistics decoded by an HMM of graf4 classes (5 states) fitted on 30
utterances of the default synthetic corpus.

Run from the repository's root: ``python scripts/make_global_variance_reference.py``.
"""

import subprocess
import sys
import types
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from sklearn_headmotion import (  # noqa: E402
    AudioFeatures,
    DeltaStacker,
    HeadMotionLabeller,
    Resampler,
    TrajectoryHMMRegressor,
    make_talking_head_corpus,
    mlpg,
)
from tests.models.dense_mlpg import dense_gv_mlpg  # noqa: E402

PREVIOUS_COMMIT = "40f7d20"


def previous_solver():
    """The package's ``_mlpg`` module as of PREVIOUS_COMMIT, with a step counter."""
    source = subprocess.run(
        ["git", "show", f"{PREVIOUS_COMMIT}:sklearn_headmotion/models/_mlpg.py"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    source = source.replace("from .._compat", "from sklearn_headmotion._compat")
    source = source.replace("from ..features", "from sklearn_headmotion.features")
    module = types.ModuleType("previous_mlpg")
    exec(compile(source, "previous_mlpg", "exec"), module.__dict__)
    steps = []
    solve = module._solve

    def counting(*args):
        if steps:  # inside the global-variance search: one solve per step
            steps[-1] += 1
        return solve(*args)

    module._solve = counting
    generate = module._generate_with_gv

    def generate_counting(*args):
        steps.append(0)
        return generate(*args)

    # Plain MLPG's solves come before the first search, when ``steps`` is empty.

    module._generate_with_gv = generate_counting
    return module, steps


def noisy_statistics(n_frames=300, n_dims=3, seed=0):
    rng = np.random.default_rng(seed)
    static = np.cumsum(rng.normal(size=(n_frames, n_dims)), axis=0) * 0.2
    means = np.hstack([static, np.zeros((n_frames, 2 * n_dims))])
    variances = np.hstack(
        [np.full((n_frames, n_dims), 4.0), np.full((n_frames, 2 * n_dims), 0.01)]
    )
    return means, variances


def decoded_statistics():
    corpus = make_talking_head_corpus(n_utterances=31, random_state=0)
    features = AudioFeatures(sr=corpus.sr).fit_transform(corpus.audio)
    X = DeltaStacker(order=2).fit_transform(features)
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    model = TrajectoryHMMRegressor(
        labeller=HeadMotionLabeller(scheme="graf4"), n_states=5, random_state=0
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # hmmlearn's convergence chatter
        model.fit(X[:30], y[:30])
    means, variances = model._trajectory_statistics(X[30:])[0]
    return means[:500], variances[:500], model.gv_mean_, model.gv_variance_


def cases():
    rng = np.random.default_rng(0)
    white = np.column_stack([rng.normal(size=200), np.zeros((200, 2))])
    yield "white_noise", white, np.ones((200, 3)), np.array([2.0]), None, 100.0
    means, variances = noisy_statistics()
    target = 3.0 * mlpg(means, variances).var(axis=0)
    yield "dominant", means, variances, target, 0.01 * target**2, 1e4
    means, variances = noisy_statistics(seed=1)
    plain = mlpg(means, variances).var(axis=0)
    for weight in (0.01, 1.0, 100.0):
        yield f"weight_{weight:g}", means, variances, 4.0 * plain, None, weight
    yield "shrinking", means, variances, 0.3 * plain, None, 1.0
    yield "hmm_graf4", *decoded_statistics(), 1.0


def main():
    previous, steps = previous_solver()
    arrays = {}
    for name, means, variances, gv_mean, gv_variance, gv_weight in cases():
        steps.clear()
        arrays[f"{name}/previous"] = previous.mlpg(
            means, variances, gv_mean=gv_mean, gv_variance=gv_variance, gv_weight=gv_weight
        )
        arrays[f"{name}/previous_steps"] = np.array(steps)
        arrays[f"{name}/maximum"] = dense_gv_mlpg(
            means, variances, gv_mean, gv_variance, gv_weight
        )
        arrays[f"{name}/means"] = means
        arrays[f"{name}/variances"] = variances
        arrays[f"{name}/gv_mean"] = np.atleast_1d(gv_mean)
        arrays[f"{name}/gv_variance"] = (
            np.atleast_1d(gv_mean) ** 2 if gv_variance is None else gv_variance
        )
        arrays[f"{name}/gv_weight"] = np.array(gv_weight)
        print(f"{name}: {means.shape[0]} frames, previous solver's steps {steps}")
    np.savez_compressed(ROOT / "tests" / "data" / "global_variance_reference.npz", **arrays)


if __name__ == "__main__":
    main()
