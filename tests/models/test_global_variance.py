"""Global-variance generation: the exact maximum of Toda and Tokuda's criterion."""

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.exceptions import ConvergenceWarning

from sklearn_headmotion import mlpg

from .dense_mlpg import dense_gv_mlpg, gv_criterion

REFERENCE = Path(__file__).resolve().parent.parent / "data" / "global_variance_reference.npz"


def _reference_cases():
    stored = np.load(REFERENCE)
    names = sorted({key.split("/")[0] for key in stored.files})
    return {
        name: {k.split("/")[1]: stored[k] for k in stored.files if k.startswith(name + "/")}
        for name in names
    }


CASES = _reference_cases()


@pytest.mark.parametrize("name", sorted(CASES))
def test_equals_the_stored_maximum_and_beats_the_previous_solver(name):
    case = CASES[name]
    args = (case["means"], case["variances"])
    gv = dict(gv_mean=case["gv_mean"], gv_variance=case["gv_variance"])
    out = mlpg(*args, **gv, gv_weight=float(case["gv_weight"]))
    np.testing.assert_allclose(out, case["maximum"], rtol=0, atol=1e-6)
    # The previous solver (ascent steps, at most 100) never reached a higher criterion.
    ours = gv_criterion(*args, out, **gv, gv_weight=float(case["gv_weight"]))
    previous = gv_criterion(*args, case["previous"], **gv, gv_weight=float(case["gv_weight"]))
    assert np.all(ours >= previous - 1e-12 * np.abs(previous))


@settings(max_examples=25, deadline=None)
@given(
    n_frames=st.integers(5, 60),
    seed=st.integers(0, 2**32 - 1),
    gain=st.floats(0.05, 50.0),
    weight=st.sampled_from([0.01, 1.0, 100.0]),
)
def test_equals_the_dense_maximum_on_random_statistics(n_frames, seed, gain, weight):
    rng = np.random.default_rng(seed)
    means = np.column_stack(
        [np.cumsum(rng.normal(size=(n_frames, 2)), axis=0), rng.normal(size=(n_frames, 4)) * 0.1]
    )
    variances = rng.uniform(0.05, 3.0, size=(n_frames, 6))
    target = gain * mlpg(means, variances).var(axis=0) + 1e-3
    out = mlpg(means, variances, gv_mean=target, gv_weight=weight)
    reference = dense_gv_mlpg(means, variances, target, None, weight)
    np.testing.assert_allclose(
        out, reference, rtol=0, atol=1e-6 * max(1.0, np.abs(reference).max())
    )


def test_the_variance_reaches_the_target_as_the_weight_grows():
    case = CASES["hmm_graf4"]
    spreads = [
        mlpg(case["means"], case["variances"], gv_mean=case["gv_mean"], gv_weight=w).var(axis=0)
        for w in (1.0, 1e3, 1e6)
    ]
    gaps = [np.abs(s / case["gv_mean"] - 1).max() for s in spreads]
    assert gaps[0] > gaps[1] > gaps[2] and gaps[2] < 1e-3


def test_an_unconverged_search_warns_and_keeps_the_plain_trajectory():
    case = CASES["hmm_graf4"]
    args = (case["means"], case["variances"])
    with pytest.warns(ConvergenceWarning, match="max_iter=2"):
        out = mlpg(*args, gv_mean=case["gv_mean"], gv_variance=case["gv_variance"], max_iter=2)
    np.testing.assert_array_equal(out, mlpg(*args))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mlpg(*args, gv_mean=case["gv_mean"], gv_variance=case["gv_variance"])
