import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sklearn_headmotion import DeltaStacker, mlpg
from sklearn_headmotion.features import HTS_WINDOWS
from sklearn_headmotion.models._mlpg import _dense_mlpg


@settings(deadline=None, max_examples=40)
@given(n_frames=st.integers(1, 60), n_dims=st.integers(1, 3), seed=st.integers(0, 10_000))
def test_banded_solution_equals_the_dense_solve(n_frames, n_dims, seed):
    rng = np.random.default_rng(seed)
    means = rng.normal(scale=5, size=(n_frames, 3 * n_dims))
    variances = rng.uniform(0.05, 3.0, size=(n_frames, 3 * n_dims))
    np.testing.assert_allclose(
        mlpg(means, variances), _dense_mlpg(means, variances, HTS_WINDOWS), atol=1e-8, rtol=1e-8
    )


def test_custom_and_wide_windows_equal_the_dense_solve():
    rng = np.random.default_rng(0)
    windows = [np.array([-0.2, -0.1, 0.0, 0.1, 0.2]), np.array([1.0, -2.0, 1.0])]
    means = rng.normal(size=(40, 6))
    variances = rng.uniform(0.1, 1.0, size=(40, 6))
    np.testing.assert_allclose(
        mlpg(means, variances, windows), _dense_mlpg(means, variances, windows), atol=1e-8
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
