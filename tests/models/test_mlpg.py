import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sklearn_headmotion import DeltaStacker, mlpg
from sklearn_headmotion.features import HTS_WINDOWS
from tests.models.dense_mlpg import dense_mlpg


@settings(deadline=None, max_examples=40)
@given(n_frames=st.integers(1, 60), n_dims=st.integers(1, 3), seed=st.integers(0, 10_000))
def test_banded_solution_equals_the_dense_solve(n_frames, n_dims, seed):
    rng = np.random.default_rng(seed)
    means = rng.normal(scale=5, size=(n_frames, 3 * n_dims))
    variances = rng.uniform(0.05, 3.0, size=(n_frames, 3 * n_dims))
    np.testing.assert_allclose(
        mlpg(means, variances), dense_mlpg(means, variances, HTS_WINDOWS), atol=1e-8, rtol=1e-8
    )


def test_custom_and_wide_windows_equal_the_dense_solve():
    rng = np.random.default_rng(0)
    windows = [np.array([-0.2, -0.1, 0.0, 0.1, 0.2]), np.array([1.0, -2.0, 1.0])]
    means = rng.normal(size=(40, 6))
    variances = rng.uniform(0.1, 1.0, size=(40, 6))
    np.testing.assert_allclose(
        mlpg(means, variances, windows), dense_mlpg(means, variances, windows), atol=1e-8
    )


@pytest.mark.parametrize("n_frames", [1, 2, 7, 300])
def test_constant_means_give_the_constant(n_frames):
    means = np.zeros((n_frames, 6))
    means[:, :2] = [3.5, -1.0]
    variances = np.random.default_rng(1).uniform(0.1, 2.0, size=(n_frames, 6))
    np.testing.assert_allclose(mlpg(means, variances), np.tile([3.5, -1.0], (n_frames, 1)))


def test_recovers_a_trajectory_from_its_own_features_including_the_edges():
    t = np.linspace(0, 3, 200)
    trajectory = np.column_stack([np.sin(2 * t), t**2])
    features = DeltaStacker(order=2).fit_transform([trajectory])[0]
    # Exact statistics (any variance) reproduce the trajectory exactly, edges too,
    # because the edge rule of the windows is the one the features were computed with.
    np.testing.assert_allclose(mlpg(features, np.full_like(features, 0.3)), trajectory, atol=1e-9)


def test_small_dynamic_variances_smooth_noisy_static_means():
    rng = np.random.default_rng(2)
    means = np.zeros((500, 3))
    means[:, 0] = rng.normal(size=500)
    variances = np.column_stack([np.ones(500), np.full(500, 1e-3), np.full(500, 1e-3)])
    out = mlpg(means, variances)[:, 0]
    assert np.std(np.diff(out)) < 0.05 * np.std(np.diff(means[:, 0]))


def test_bad_input():
    with pytest.raises(ValueError, match="one shape"):
        mlpg(np.zeros((5, 3)), np.ones((5, 6)))
    with pytest.raises(ValueError, match="multiple of 3"):
        mlpg(np.zeros((5, 4)), np.ones((5, 4)))
    with pytest.raises(ValueError, match="finite"):
        mlpg(np.full((5, 3), np.nan), np.ones((5, 3)))
    with pytest.raises(ValueError, match="non-negative"):
        mlpg(np.zeros((5, 3)), -np.ones((5, 3)))
    # Zero variances are floored: finite output.
    assert np.all(np.isfinite(mlpg(np.zeros((5, 3)), np.zeros((5, 3)))))


def _noisy_statistics(n_frames=300, n_dims=3, seed=0):
    rng = np.random.default_rng(seed)
    static = np.cumsum(rng.normal(size=(n_frames, n_dims)), axis=0) * 0.2
    means = np.hstack([static, np.zeros((n_frames, n_dims)), np.zeros((n_frames, n_dims))])
    variances = np.hstack(
        [np.full((n_frames, n_dims), 4.0), np.full((n_frames, 2 * n_dims), 0.01)]
    )
    return means, variances


def test_gv_matches_the_target_variance_when_it_dominates():
    means, variances = _noisy_statistics()
    plain = mlpg(means, variances)
    target = 3.0 * plain.var(axis=0)
    gv = mlpg(means, variances, gv_mean=target, gv_variance=0.01 * target**2, gv_weight=1e4)
    np.testing.assert_allclose(gv.var(axis=0), target, rtol=0.05)
    # Still smooth: the delta statistics keep counting.
    assert np.abs(np.diff(gv, axis=0)).max() < 5 * np.abs(np.diff(plain, axis=0)).max()


def test_gv_weight_zero_is_plain_mlpg_and_the_weight_moves_towards_the_target():
    means, variances = _noisy_statistics(seed=1)
    plain = mlpg(means, variances)
    target = 4.0 * plain.var(axis=0)
    np.testing.assert_array_equal(mlpg(means, variances, gv_mean=target, gv_weight=0.0), plain)
    spreads = [
        mlpg(means, variances, gv_mean=target, gv_weight=w).var(axis=0).mean()
        for w in (0.01, 1.0, 100.0)
    ]
    assert plain.var(axis=0).mean() < spreads[0] < spreads[1] < spreads[2]


def test_gv_never_returns_nan():
    n = 50
    constant = np.zeros((n, 3))
    constant[:, 0] = 5.0
    for gv_mean, gv_variance in [(1.0, 1.0), (0.0, 0.0), (1.0, 0.0)]:
        out = mlpg(constant, np.ones((n, 3)), gv_mean=[gv_mean], gv_variance=[gv_variance])
        assert np.all(np.isfinite(out))
        np.testing.assert_allclose(out, 5.0)
    means, variances = _noisy_statistics(n_frames=2)
    assert np.all(np.isfinite(mlpg(means, variances, gv_mean=[1.0, 1.0, 1.0])))
    with pytest.raises(ValueError, match="non-negative"):
        mlpg(means, variances, gv_mean=[-1.0, 1.0, 1.0])
