import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import ConvergenceWarning

from sklearn_headmotion import MLPHeadRegressor


def _data(n_utts=20, n_frames=150, n_features=6, seed=0):
    rng = np.random.default_rng(seed)
    W = rng.normal(size=(n_features, 3))
    X = [
        rng.normal(size=(int(n_frames + rng.integers(-20, 20)), n_features)) for _ in range(n_utts)
    ]
    y = [10 * np.tanh(x @ W / 2) + 0.3 * rng.normal(size=(len(x), 3)) for x in X]
    return X, y


def test_learns_a_nonlinear_mapping_and_restores_best_weights():
    X, y = _data()
    model = MLPHeadRegressor(hidden_layer_size=20, max_iter=500, random_state=0).fit(X, y)
    assert model.score(X, y) > 0.95
    assert [c.shape for c in model.coefs_] == [(6, 20), (20, 3)]
    assert [b.shape for b in model.intercepts_] == [(20,), (3,)]
    assert len(model.loss_curve_) == model.n_iter_ == len(model.validation_scores_)
    assert model.best_validation_score_ == max(model.validation_scores_)
    if model.stop_reason_ == "stopped by callback":
        # Six failures in a row after the best epoch, whose weights are the ones kept.
        best_epoch = int(np.argmax(model.validation_scores_))
        assert model.n_iter_ - 1 - best_epoch == 6


def test_validation_split_is_by_utterance():
    X, y = _data(n_utts=20)
    # 15% of 20 utterances are held out whole: frames of one utterance never straddle.
    model = MLPHeadRegressor(hidden_layer_size=5, max_iter=50, random_state=1)
    train, valid = model._split(len(X), np.random.RandomState(1), unit="utterances")
    assert len(valid) == 3 and len(train) == 17
    assert set(train).isdisjoint(valid) and set(train) | set(valid) == set(range(20))


def test_reproducible_with_random_state():
    X, y = _data(n_utts=10)
    a = MLPHeadRegressor(hidden_layer_size=8, max_iter=60, random_state=3).fit(X, y)
    b = clone(a).fit(X, y)
    c = MLPHeadRegressor(hidden_layer_size=8, max_iter=60, random_state=4).fit(X, y)
    np.testing.assert_array_equal(a.coefs_[0], b.coefs_[0])
    assert not np.allclose(a.coefs_[0], c.coefs_[0])


def test_frame_mode_accepts_2d_arrays_and_1d_targets():
    X, y = _data(n_utts=8)
    frames, targets = np.concatenate(X), np.concatenate(y)
    model = MLPHeadRegressor(hidden_layer_size=10, max_iter=200, random_state=0)
    pred = model.fit(frames, targets[:, 0]).predict(frames[:10])
    assert pred.shape == (10,)
    # Trained on frames, it still predicts sequence collections.
    seq_pred = model.predict(X[:2])
    assert [p.shape for p in seq_pred] == [(len(X[0]), 1), (len(X[1]), 1)]


@pytest.mark.parametrize("solver", ["scg", "lbfgs"])
@pytest.mark.parametrize("scaling", ["minmax", "standard", None])
def test_solvers_and_scalings_fit(solver, scaling):
    X, y = _data(n_utts=10)
    model = MLPHeadRegressor(
        hidden_layer_size=10, solver=solver, scaling=scaling, max_iter=300, random_state=0
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        model.fit(X, y)
    assert model.score(X, y) > 0.8


def test_max_iter_without_early_stopping_warns():
    X, y = _data(n_utts=5)
    model = MLPHeadRegressor(hidden_layer_size=4, max_iter=5, early_stopping=False)
    with pytest.warns(ConvergenceWarning, match="max_iter=5"):
        model.fit(X, y)
    assert model.n_iter_ == 5 and model.validation_scores_ is None


def test_bad_input_gets_clear_errors():
    X, y = _data(n_utts=10)
    bad_X = [x.copy() for x in X]
    bad_X[2][5, 1] = np.nan
    with pytest.raises(ValueError, match=r"X\[2\] contains NaN at frame 5"):
        MLPHeadRegressor().fit(bad_X, y)
    bad_y = [v.copy() for v in y]
    bad_y[4][0, 0] = np.inf
    with pytest.raises(ValueError, match=r"y\[4\] contains an infinite"):
        MLPHeadRegressor().fit(X, bad_y)
    long_y = list(y)
    long_y[1] = np.vstack([y[1], np.zeros((5, 3))])
    with pytest.raises(ValueError, match=r"Utterance 1: X\[1\] has \d+ frames but y\[1\]"):
        MLPHeadRegressor().fit(X, long_y)
    with pytest.warns(UserWarning, match="with 3 utterances no validation utterance would"):
        small = MLPHeadRegressor(hidden_layer_size=3, max_iter=5).fit(X[:3], y[:3])
    assert small.validation_scores_ is None and len(small.loss_curve_) == 5
    model = MLPHeadRegressor(hidden_layer_size=3, max_iter=5, random_state=0).fit(X, y)
    with pytest.raises(ValueError, match=r"X\[0\] has 5 features but the data MLPHeadRegressor"):
        model.predict([x[:, :5] for x in X])
    with pytest.raises(ValueError, match="X has 5 features"):
        model.predict(np.zeros((4, 5)))


def _smooth_data(n=12, seed=0):
    rng = np.random.default_rng(seed)
    X, y = [], []
    for _ in range(n):
        x = np.cumsum(rng.normal(size=(150, 4)), axis=0) * 0.2
        X.append(x + rng.normal(scale=0.5, size=x.shape))
        y.append(np.tanh(x[:, :3]) * 5)
    return X, y


def test_trajectory_output_is_smooth_and_gv_restores_the_variance():
    X, y = _smooth_data()
    params = dict(hidden_layer_size=10, max_iter=200, random_state=0, early_stopping=False)
    angles = MLPHeadRegressor(**params).fit(X, y)
    traj = MLPHeadRegressor(output="trajectory", **params).fit(X, y)
    gv = MLPHeadRegressor(
        output="trajectory", global_variance="generation", gv_weight=100.0, **params
    )
    gv.fit(X, y)
    assert traj.residual_variance_.shape == (9,) and traj.n_outputs_ == 3
    a, b, c = angles.predict(X[:3]), traj.predict(X[:3]), gv.predict(X[:3])
    for pa, pb, pc in zip(a, b, c):
        assert pb.shape == pa.shape == pc.shape
        # Generated from predicted deltas: less frame-to-frame jitter than frame-wise output.
        assert np.abs(np.diff(pb, 2, axis=0)).mean() < np.abs(np.diff(pa, 2, axis=0)).mean()
        # GV pulls each utterance's variance towards the training utterances' mean.
        target = gv.gv_mean_
        assert np.all(np.abs(pc.var(axis=0) - target) <= np.abs(pb.var(axis=0) - target))
    np.testing.assert_allclose(
        np.mean([p.var(axis=0) for p in gv.predict(X)], axis=0), gv.gv_mean_, rtol=0.1
    )


def test_trajectory_output_needs_sequences_and_gv_needs_trajectory():
    X, y = _smooth_data(n=4)
    with pytest.raises(ValueError, match="lists of sequences"):
        MLPHeadRegressor(output="trajectory").fit(np.concatenate(X), np.concatenate(y))
    with pytest.raises(ValueError, match='needs output="trajectory"'):
        MLPHeadRegressor(global_variance="scaling").fit(X, y)
    model = MLPHeadRegressor(output="trajectory", hidden_layer_size=4, max_iter=5).fit(X, y)
    with pytest.raises(ValueError, match="list of sequences"):
        model.predict(np.concatenate(X))
    angles = MLPHeadRegressor(hidden_layer_size=4, max_iter=5).fit(X, y)
    angles.set_params(global_variance="scaling")  # after fit: refused at predict too
    with pytest.raises(ValueError, match='needs output="trajectory"'):
        angles.predict(X)


def test_variance_scaling_keeps_the_shape_and_sets_the_variance():
    X, y = _smooth_data()
    params = dict(hidden_layer_size=10, max_iter=100, random_state=0, output="trajectory")
    plain = MLPHeadRegressor(**params).fit(X, y)
    scaled = MLPHeadRegressor(global_variance="scaling", **params).fit(X, y)
    for p, q in zip(plain.predict(X[:3]), scaled.predict(X[:3])):
        np.testing.assert_allclose(q.var(axis=0), scaled.gv_mean_, rtol=1e-9)
        np.testing.assert_allclose(np.corrcoef(p[:, 0], q[:, 0])[0, 1], 1.0, rtol=1e-9)
        np.testing.assert_allclose(q.mean(axis=0), p.mean(axis=0), atol=1e-9)


def test_mismatched_input_kinds_get_clear_errors():
    X, y = _smooth_data(n=5)
    model = MLPHeadRegressor(hidden_layer_size=3, max_iter=3, early_stopping=False)
    with pytest.raises(ValueError, match="X is one frame matrix but y is a list of sequences"):
        model.fit(np.concatenate(X), y)
    with pytest.raises(TypeError, match="X must be a list .* not generator; pass list"):
        model.fit((x for x in X), y)
    # Nested lists are a collection of sequences, as a list of arrays is.
    fitted = model.fit([x.tolist() for x in X], [t.tolist() for t in y])
    assert isinstance(fitted.predict([X[0].tolist()]), list)


def _toy_sequences(n=12, seed=0):
    rng = np.random.default_rng(seed)
    X = [rng.normal(size=(150, 5)) for _ in range(n)]
    return X, [np.tanh(x[:, :3]) * 10 for x in X]


def test_adam_fits_and_is_reproducible():
    X, y = _toy_sequences()
    first = MLPHeadRegressor(hidden_layer_size=16, solver="adam", max_iter=60, random_state=3)
    second = clone(first)
    first.fit(X, y)
    second.fit(X, y)
    assert first.score(X, y) > 0.9
    assert np.array_equal(first.coefs_[0], second.coefs_[0])
    assert first.n_iter_ == len(first.loss_curve_) <= 60


def test_partial_fit_continues_and_only_exists_for_adam():
    X, y = _toy_sequences()
    settings = dict(hidden_layer_size=16, solver="adam", learning_rate_init=0.01, random_state=0)
    model = MLPHeadRegressor(**settings)
    scores = []
    for _ in range(15):
        for start in range(0, len(X), 4):
            model.partial_fit(X[start : start + 4], y[start : start + 4])
        scores.append(model.score(X, y))
    assert model.n_iter_ == 15 * 3 and scores[-1] > scores[0] and scores[-1] > 0.8
    again = MLPHeadRegressor(**settings)
    for _ in range(15):
        for start in range(0, len(X), 4):
            again.partial_fit(X[start : start + 4], y[start : start + 4])
    assert np.array_equal(model.coefs_[1], again.coefs_[1])
    assert not hasattr(MLPHeadRegressor(), "partial_fit")  # scg: full batch only
    with pytest.raises(AttributeError, match="partial_fit"):
        MLPHeadRegressor(solver="lbfgs").partial_fit(X, y)


def test_partial_fit_checks_its_chunks():
    X, y = _toy_sequences()
    model = MLPHeadRegressor(hidden_layer_size=8, solver="adam", random_state=0)
    model.partial_fit(X[:4], y[:4])
    with pytest.raises(ValueError, match="4 features.*fitted on has 5"):
        model.partial_fit([x[:, :4] for x in X[4:8]], y[4:8])
    with pytest.raises(ValueError, match="2 outputs.*3"):
        model.partial_fit(X[4:8], [t[:, :2] for t in y[4:8]])
    trajectory = MLPHeadRegressor(solver="adam", output="trajectory")
    with pytest.raises(ValueError, match='output="angles"'):
        trajectory.partial_fit(X, y)


def test_partial_fit_in_frame_mode():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(600, 4))
    y = X[:, 0] * 2 + np.sin(X[:, 1])
    model = MLPHeadRegressor(
        hidden_layer_size=10, solver="adam", batch_size=32, learning_rate_init=0.01, random_state=0
    )
    for _ in range(40):
        model.partial_fit(X, y)
    assert model.predict(X).shape == (600,) and model.score(X, y) > 0.9
