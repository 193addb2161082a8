"""Speed of maximum-likelihood parameter generation: banded solver against a dense solve.

Prints, for 3 dimensions (pitch, yaw, roll) with static, delta and delta-delta
statistics, the time of ``sklearn_headmotion.mlpg`` (banded Cholesky) and of a dense
solve of the same normal equations (scipy.linalg.solve, positive definite) at T = 1e3 and
1e4 frames, then the banded solver alone at 1e5 and 1e6 frames. The banded time should
grow linearly with T. Target: at least 5 million frame-dimensions per second. Then
generation with global variance against plain MLPG at 1e3, 1e4 and 1e5 frames. Target:
at most 5 times plain MLPG at each of them.

Run: python benchmarks/bench_mlpg.py (``--quick``: 1e3 and 3e3 frames)
"""

import sys
from functools import partial
from pathlib import Path

import numpy as np
from _bench import REPEATS, benchmark_parser, median_seconds, quick_note, verdict

from sklearn_headmotion import mlpg

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from tests.models.dense_mlpg import dense_mlpg  # noqa: E402  (the tests' oracle)

N_DIMS = 3


def random_statistics(n_frames, seed=0):
    rng = np.random.default_rng(seed)
    means = rng.normal(size=(n_frames, 3 * N_DIMS))
    variances = rng.uniform(0.1, 2.0, size=(n_frames, 3 * N_DIMS))
    return means, variances


def median_time(func, repeats=REPEATS):
    func()  # warm-up
    return median_seconds(func, repeats=repeats)[0]


def main():
    quick = benchmark_parser(__doc__).parse_args().quick
    quick_note(quick)
    sizes = (1_000, 3_000) if quick else (1_000, 10_000, 100_000, 1_000_000)
    print(f"one BLAS thread, medians of {REPEATS} runs")
    print(
        f"{'frames':>9s}{'banded s':>12s}{'dense s':>12s}{'dense/banded':>14s}"
        f"{'M frame-dims/s':>16s}"
    )
    rates = []
    for n_frames in sizes:
        means, variances = random_statistics(n_frames)
        banded = median_time(partial(mlpg, means, variances))
        rate = n_frames * N_DIMS / banded / 1e6
        rates.append(rate)
        if n_frames <= 10_000:
            dense, reference = median_seconds(partial(dense_mlpg, means, variances))
            np.testing.assert_allclose(mlpg(means, variances), reference, atol=1e-8)
            print(f"{n_frames:9d}{banded:12.4f}{dense:12.4f}{dense / banded:14.0f}{rate:16.1f}")
        else:
            print(f"{n_frames:9d}{banded:12.4f}{'-':>12s}{'-':>14s}{rate:16.1f}")
    print(
        f"throughput at {sizes[-1]:.0e} frames: {rates[-1]:.1f} M frame-dims/s "
        f"(target at 1e6 >= 5: {verdict(rates[-1] >= 5)})"
    )
    global_variance_rows(sizes[:3])


def global_variance_rows(sizes):
    """GV generation against plain MLPG on the same statistics (smooth means).

    The GV target is three times the plain trajectory's variance (the model asks for
    more motion than MLPG gives). Target: at most 5 times plain MLPG at every length.
    """
    print(f"\n{'frames':>9s}{'plain s':>12s}{'GV s':>12s}{'GV/plain':>10s}")
    rng = np.random.default_rng(0)
    ratios = {}
    for n_frames in sizes:
        means = np.cumsum(rng.normal(size=(n_frames, 3 * N_DIMS)), axis=0) * 0.1
        means[:, N_DIMS:] = rng.normal(size=(n_frames, 2 * N_DIMS)) * 0.01
        variances = np.column_stack(
            [np.full((n_frames, N_DIMS), 4.0), np.full((n_frames, 2 * N_DIMS), 0.01)]
        )
        plain = median_time(partial(mlpg, means, variances))
        target = 3.0 * mlpg(means, variances).var(axis=0)
        gv = median_time(partial(mlpg, means, variances, gv_mean=target))
        ratios[n_frames] = gv / plain
        print(f"{n_frames:9d}{plain:12.4f}{gv:12.4f}{ratios[n_frames]:10.1f}")
    for n_frames, ratio in ratios.items():
        print(
            f"GV at {n_frames:.0e} frames: {ratio:.2f} x plain (target <= 5): "
            f"{verdict(ratio <= 5)}"
        )


if __name__ == "__main__":
    main()
