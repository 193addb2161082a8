import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from sklearn.cross_decomposition import CCA
from sklearn.exceptions import UndefinedMetricWarning
from sklearn.model_selection import GroupKFold, KFold

from sklearn_headmotion import (
    canonical_correlation,
    cca_scorer,
    cross_val_predict,
    mse_scorer,
    recognition_rate,
    sequence_mse,
    standardized_mse_scorer,
)
from sklearn_headmotion.metrics._sequence_metrics import _first_canonical_correlation
from tests.toy_estimators import FrameRidgeRegressor

seeds = st.integers(0, 2**32 - 1)


def _pair(seed, n_frames=60, noise=1.0):
    rng = np.random.default_rng(seed)
    y = rng.normal(size=(n_frames, 3))
    return y, y @ rng.normal(size=(3, 3)) + noise * rng.normal(size=(n_frames, 3))


@settings(deadline=None, max_examples=50)
@given(seed=seeds, n_frames=st.integers(8, 200))
def test_cca_is_one_under_invertible_affine_maps(seed, n_frames):
    rng = np.random.default_rng(seed)
    y = rng.normal(size=(n_frames, 3))
    A = rng.normal(size=(3, 3))
    assume(abs(np.linalg.det(A)) > 1e-2 and np.linalg.cond(A) < 1e4)
    b = rng.normal(scale=100, size=3)
    assert canonical_correlation([y], [y @ A + b]) == pytest.approx(1.0, abs=1e-9)


@settings(deadline=None, max_examples=50)
@given(seed=seeds, n_frames=st.integers(5, 100))
def test_cca_is_symmetric_and_in_unit_interval(seed, n_frames):
    a, b = _pair(seed, n_frames, noise=3.0)
    rho = canonical_correlation([a], [b])
    assert 0.0 <= rho <= 1.0
    assert rho == pytest.approx(canonical_correlation([b], [a]), abs=1e-12)


def test_cca_matches_the_definition_and_sklearn():
    a, b = _pair(3, n_frames=400, noise=2.0)
    rho = canonical_correlation([a], [b])
    cca = CCA(n_components=1, max_iter=5000, tol=1e-12).fit(a, b)
    u, v = cca.transform(a, b)
    assert rho == pytest.approx(abs(np.corrcoef(u[:, 0], v[:, 0])[0, 1]), abs=1e-6)
    # One-dimensional case: the absolute Pearson correlation.
    r = np.corrcoef(a[:, 0], b[:, 0])[0, 1]
    assert canonical_correlation([a[:, :1]], [b[:, :1]]) == pytest.approx(abs(r), abs=1e-12)


def test_cca_averages_over_utterances():
    pairs = [_pair(s, n_frames=n) for s, n in [(0, 30), (1, 90), (2, 45)]]
    per = canonical_correlation([p[0] for p in pairs], [p[1] for p in pairs], average=False)
    assert per.shape == (3,)
    mean = canonical_correlation([p[0] for p in pairs], [p[1] for p in pairs])
    assert mean == pytest.approx(per.mean())


def test_cca_of_a_constant_sequence_warns_and_uses_the_chosen_value():
    y = [
        np.random.default_rng(0).normal(size=(20, 3)),
        np.random.default_rng(1).normal(size=(20, 3)),
    ]
    pred = [np.full((20, 3), 2.5), y[1] + 1.0]
    with pytest.warns(UndefinedMetricWarning, match=r"utterances 0\)"):
        per = canonical_correlation(y, pred, average=False)
    np.testing.assert_allclose(per, [0.0, 1.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        per = canonical_correlation(y, pred, average=False, zero_variance=np.nan)
    assert np.isnan(per[0]) and per[1] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="zero_variance"):
        canonical_correlation(y, pred, zero_variance="ignore")


def test_cca_drops_a_constant_column():
    a, b = _pair(5)
    b[:, 2] = 7.0
    expected = _first_canonical_correlation(a, b[:, :2])
    assert canonical_correlation([a], [b]) == pytest.approx(expected, abs=1e-12)


@settings(deadline=None, max_examples=30)
@given(seed=seeds, n_utts=st.integers(1, 5))
def test_mse_of_identical_collections_is_zero(seed, n_utts):
    rng = np.random.default_rng(seed)
    y = [rng.normal(scale=10, size=(int(rng.integers(1, 50)), 3)) for _ in range(n_utts)]
    assert sequence_mse(y, [v.copy() for v in y]) == 0.0


def test_mse_is_averaged_per_utterance_and_scaled():
    y_true = [np.zeros((2, 2)), np.zeros((8, 2))]
    y_pred = [np.ones((2, 2)), np.full((8, 2), 3.0)]
    assert sequence_mse(y_true, y_pred) == pytest.approx((1 + 9) / 2)
    np.testing.assert_allclose(sequence_mse(y_true, y_pred, average=False), [1.0, 9.0])
    np.testing.assert_allclose(
        sequence_mse(y_true, y_pred, scale=[1.0, 2.0], multioutput="raw_values"),
        [5.0, 1.25],
    )
    with pytest.raises(ValueError, match="scale must be positive"):
        sequence_mse(y_true, y_pred, scale=[1.0, 0.0])
    with pytest.raises(ValueError, match="scale has 3 values for 2"):
        sequence_mse(y_true, y_pred, scale=[1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="multioutput"):
        sequence_mse(y_true, y_pred, multioutput="variance_weighted")


def test_metric_input_errors_name_the_utterance():
    y = [np.zeros((10, 3)), np.zeros((10, 3))]
    with pytest.raises(ValueError, match=r"y_pred\[1\] contains NaN"):
        sequence_mse(y, [np.zeros((10, 3)), np.full((10, 3), np.nan)])
    with pytest.raises(ValueError, match=r"Utterance 1: y_true\[1\] has 10 frames but y_pred"):
        canonical_correlation(y, [np.zeros((10, 3)), np.zeros((20, 3))])
    with pytest.raises(ValueError, match=r"y_pred\[0\] has 2 features but y_true has 3"):
        sequence_mse(y, [np.zeros((10, 2)), np.zeros((10, 2))])


def test_recognition_rate_pools_frames():
    assert recognition_rate([[0, 0, 1, 1], [2]], [[0, 1, 1, 1], [0]]) == pytest.approx(3 / 5)
    with pytest.raises(ValueError, match=r"labels_pred\[0\] holds non-integer"):
        recognition_rate([[0, 1]], [[0.5, 1]])


def _ragged_data(n_utts=12, seed=0):
    rng = np.random.default_rng(seed)
    X = [np.cumsum(rng.normal(size=(int(rng.integers(30, 80)), 4)), axis=0) for _ in range(n_utts)]
    W = rng.normal(size=(4, 3))
    y = [x @ W + 0.5 * rng.normal(size=(len(x), 3)) for x in X]
    return X, y


def test_scorers_follow_the_greater_is_better_convention():
    X, y = _ragged_data()
    model = FrameRidgeRegressor().fit(X, y)
    pred = model.predict(X)
    assert cca_scorer(model, X, y) == pytest.approx(canonical_correlation(y, pred))
    assert mse_scorer(model, X, y) == pytest.approx(-sequence_mse(y, pred))
    # Two scales, two names: squared degrees, and standardized per angle as in compare.
    scale = np.concatenate(y).std(axis=0)
    standardized = standardized_mse_scorer(model, X, y)
    assert standardized == pytest.approx(-sequence_mse(y, pred, scale=scale))
    degrees = [10.0 * h for h in y]
    refit = FrameRidgeRegressor().fit(X, degrees)
    assert standardized_mse_scorer(refit, X, degrees) == pytest.approx(standardized)
    assert mse_scorer(refit, X, degrees) == pytest.approx(100 * mse_scorer(model, X, y))


def test_cross_val_predict_returns_out_of_fold_predictions_in_order():
    X, y = _ragged_data()
    groups = np.repeat([0, 1, 2, 3], 3)
    pred = cross_val_predict(FrameRidgeRegressor(), X, y, groups=groups, cv=GroupKFold(4))
    assert [len(p) for p in pred] == [len(x) for x in X]
    # Utterances 0-2 (group 0) are predicted by a model that never saw them.
    held_out = FrameRidgeRegressor().fit(X[3:], y[3:])
    np.testing.assert_allclose(pred[1], held_out.predict([X[1]])[0])
    with pytest.raises(ValueError, match="every utterance exactly once"):
        cross_val_predict(FrameRidgeRegressor(), X, y, cv=[(np.arange(6), np.arange(6, 10))])
    with pytest.raises(ValueError, match="X has 12 utterances but y has 11"):
        cross_val_predict(FrameRidgeRegressor(), X, y[:11])
    with pytest.raises(AttributeError, match="no method 'recognize'"):
        cross_val_predict(FrameRidgeRegressor(), X, y, method="recognize")


def test_cross_val_predict_in_parallel_matches_serial():
    X, y = _ragged_data()
    serial = cross_val_predict(FrameRidgeRegressor(), X, y, cv=KFold(3))
    parallel = cross_val_predict(FrameRidgeRegressor(), X, y, cv=KFold(3), n_jobs=2)
    for a, b in zip(serial, parallel):
        np.testing.assert_allclose(a, b)
