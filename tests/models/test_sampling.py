"""Sampling from the trajectory Gaussian: its mean is MLPG, its covariance A^-1."""

import numpy as np
import pytest

from sklearn_headmotion import mlpg
from sklearn_headmotion.features import HTS_WINDOWS, window_matrix
from sklearn_headmotion.models import sample_trajectory


def _dense_precision(variances, n_frames):
    matrices = [np.eye(n_frames)] + [window_matrix(n_frames, w).toarray() for w in HTS_WINDOWS]
    return sum(W.T @ np.diag(1.0 / variances[:, k]) @ W for k, W in enumerate(matrices))


def test_takes_have_the_mlpg_mean_and_the_inverse_precision_as_covariance():
    rng = np.random.default_rng(0)
    n_frames = 8
    means = rng.normal(size=(n_frames, 3))
    variances = rng.uniform(0.2, 2.0, size=(n_frames, 3))
    takes = sample_trajectory(means, variances, n_samples=40000, random_state=1)[:, :, 0]
    np.testing.assert_allclose(takes.mean(axis=0), mlpg(means, variances)[:, 0], atol=0.03)
    expected = np.linalg.inv(_dense_precision(variances, n_frames))
    np.testing.assert_allclose(np.cov(takes.T), expected, atol=0.03)


def test_takes_are_reproducible_and_differ_from_each_other():
    means = np.zeros((300, 6))
    variances = np.ones((300, 6))
    a = sample_trajectory(means, variances, n_samples=3, random_state=5)
    b = sample_trajectory(means, variances, n_samples=3, random_state=5)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (3, 300, 2)
    assert np.std(a[0] - a[1]) > 0.1


def test_bad_statistics_are_refused():
    with pytest.raises(ValueError, match="means and variances must be 2-D arrays of one shape"):
        sample_trajectory(np.zeros((10, 3)), np.ones((10, 6)))
    with pytest.raises(ValueError, match="variances must be non-negative"):
        sample_trajectory(np.zeros((10, 3)), -np.ones((10, 3)))
