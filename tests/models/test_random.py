import numpy as np
import pytest

from sklearn_headmotion import RandomHeadRegressor


def _head(n_utts=12, seed=0):
    rng = np.random.default_rng(seed)
    y = []
    for _ in range(n_utts):
        n = int(rng.integers(200, 400))
        walk = np.cumsum(rng.normal(scale=[0.3, 0.5, 0.2], size=(n, 3)), axis=0)
        y.append(walk - walk.mean(axis=0) + [5.0, -2.0, 1.0])
    return [np.zeros((len(v), 2)) for v in y], y


@pytest.mark.parametrize("strategy", ["smooth", "uniform", "mean"])
def test_output_lengths_and_range(strategy):
    X, y = _head()
    model = RandomHeadRegressor(strategy=strategy, random_state=0).fit(X, y)
    pred = model.predict(X[:3])
    assert [p.shape for p in pred] == [(len(x), 3) for x in X[:3]]
    frames = np.concatenate(y)
    for p in pred:
        assert np.all(p >= frames.min(axis=0) - 1e-12) and np.all(p <= frames.max(axis=0) + 1e-12)


def test_smooth_matches_training_statistics():
    X, y = _head(n_utts=40)
    model = RandomHeadRegressor(strategy="smooth", random_state=0).fit(X, y)
    pred = np.concatenate(model.predict([np.zeros((5000, 2)) for _ in range(4)]))
    frames = np.concatenate(y)
    assert np.all(np.abs(pred.mean(axis=0) - frames.mean(axis=0)) < 0.6 * frames.std(axis=0))
    assert np.all(np.abs(pred.std(axis=0) / frames.std(axis=0) - 1) < 0.5)
    speed_true = np.concatenate([np.abs(np.diff(v, axis=0)) for v in y])
    speed_pred = np.abs(np.diff(pred, axis=0))
    ratio = np.median(speed_pred, axis=0) / np.median(speed_true, axis=0)
    assert np.all((ratio > 0.6) & (ratio < 1.6))
    # Uniform draws jump about far more than real head motion.
    uniform = RandomHeadRegressor(strategy="uniform", random_state=0).fit(X, y)
    jumps = np.abs(np.diff(uniform.predict([np.zeros((2000, 2))])[0], axis=0))
    assert np.all(np.median(jumps, axis=0) > 5 * np.median(speed_true, axis=0))


def test_mean_strategy_is_the_mean_pose():
    X, y = _head()
    pred = RandomHeadRegressor(strategy="mean").fit(X, y).predict(X[:1])[0]
    np.testing.assert_allclose(pred, np.tile(np.concatenate(y).mean(axis=0), (len(X[0]), 1)))


def test_reproducible_and_batch_independent():
    X, y = _head()
    a = RandomHeadRegressor(random_state=7).fit(X, y)
    b = RandomHeadRegressor(random_state=7).fit(X, y)
    c = RandomHeadRegressor(random_state=8).fit(X, y)
    np.testing.assert_array_equal(a.predict(X[:2])[1], b.predict(X[1:2])[0])
    assert not np.allclose(a.predict(X[:1])[0], c.predict(X[:1])[0])


def test_bad_input():
    X, y = _head()
    with pytest.raises(ValueError, match=r"y\[0\] contains NaN"):
        RandomHeadRegressor().fit(X, [np.full((len(X[0]), 3), np.nan)] + y[1:])
    with pytest.raises(ValueError, match="Utterance 0"):
        RandomHeadRegressor().fit(X, [y[0][:10]] + y[1:])
    with pytest.raises(ValueError, match="strategy"):
        RandomHeadRegressor(strategy="gaussian").fit(X, y)
