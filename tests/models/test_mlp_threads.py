"""MLPHeadRegressor(n_jobs=...): the blocks of an epoch on threads, the same fit bit for bit."""

import pickle
import threading
import time

import numpy as np
import pytest

from sklearn_headmotion import MLPHeadRegressor
from sklearn_headmotion.models import _network


def _long_utterances(seed=0):
    # Utterances of several 4096-frame blocks each, so that an epoch has many blocks.
    rng = np.random.default_rng(seed)
    X = [rng.normal(size=(int(n), 6)) for n in rng.integers(3000, 9000, 6)]
    y = [np.tanh(x[:, :3]) * 10 + rng.normal(size=(len(x), 3)) for x in X]
    return X, y


def _fitted_parameters(n_jobs, **params):
    X, y = _long_utterances()
    model = MLPHeadRegressor(hidden_layer_size=12, max_iter=15, random_state=0, n_jobs=n_jobs)
    model.set_params(**params).fit(X, y)
    parameters = np.concatenate([a.ravel() for a in model.coefs_ + model.intercepts_])
    return parameters, model


@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
@pytest.mark.parametrize(
    "params",
    [
        {"solver": "scg"},
        {"solver": "lbfgs"},
        {"solver": "adam", "batch_size": 20000},
        {"solver": "scg", "context_width": 2, "context_components": 4, "output": "trajectory"},
    ],
    ids=["scg", "lbfgs", "adam", "scg-context"],
)
def test_the_fit_is_the_same_bits_for_any_number_of_threads(params):
    one, model = _fitted_parameters(1, **params)
    assert model.n_iter_ > 1
    for n_jobs in (2, 3, -1):
        other, _ = _fitted_parameters(n_jobs, **params)
        np.testing.assert_array_equal(other, one, err_msg=f"n_jobs={n_jobs}")


def test_the_blocks_run_on_several_threads(monkeypatch):
    seen = set()
    block_input = _network.Network._block_input

    def recording(self, X, span):
        seen.add(threading.get_ident())
        time.sleep(0.01)  # a block long enough for the second thread to take the next
        return block_input(self, X, span)

    monkeypatch.setattr(_network.Network, "_block_input", recording)
    _fitted_parameters(2, max_iter=3)
    assert len(seen - {threading.main_thread().ident}) == 2  # the pool's two threads


def test_a_model_fitted_on_threads_pickles_without_its_pool():
    _, model = _fitted_parameters(2, max_iter=3)
    assert not hasattr(model._network, "_pool")
    restored = pickle.loads(pickle.dumps(model))
    X, _ = _long_utterances(seed=1)
    np.testing.assert_array_equal(restored.predict(X[:1])[0], model.predict(X[:1])[0])


def test_partial_fit_on_threads_is_the_same_bits():
    X, y = _long_utterances()
    fitted = []
    for n_jobs in (1, 2):
        model = MLPHeadRegressor(solver="adam", batch_size=10000, random_state=0, n_jobs=n_jobs)
        model.partial_fit(X[:3], y[:3]).partial_fit(X[3:], y[3:])
        fitted.append(np.concatenate([c.ravel() for c in model.coefs_]))
    np.testing.assert_array_equal(fitted[0], fitted[1])


def test_zero_jobs_is_an_error_and_minus_two_is_all_cores_but_one():
    X, y = _long_utterances()
    with pytest.raises(ValueError, match="'n_jobs' parameter .* Got 0 instead"):
        MLPHeadRegressor(max_iter=2, n_jobs=0).fit(X[:2], y[:2])
    weights = [
        MLPHeadRegressor(max_iter=2, n_jobs=n_jobs, random_state=0).fit(X[:2], y[:2]).coefs_[0]
        for n_jobs in (1, -2)
    ]
    np.testing.assert_array_equal(*weights)  # the same bits for any number of threads
