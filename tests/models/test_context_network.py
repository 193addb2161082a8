"""The network's own context: the stacked inputs never built, the same numbers as if."""

import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import ConvergenceWarning
from sklearn.pipeline import make_pipeline

from sklearn_headmotion import ContextWindow, MLPHeadRegressor
from sklearn_headmotion.models._network import ContextFrames, ContextNetwork, Network


def _utterances(lengths=(90, 7, 160, 1, 60), n_features=5, seed=0):
    rng = np.random.default_rng(seed)
    X = [np.cumsum(rng.normal(size=(n, n_features)), axis=0) for n in lengths]
    y = [np.tanh(x[:, :3] / 4) * 10 + rng.normal(size=(len(x), 3)) for x in X]
    return X, y


@pytest.mark.parametrize("dtype, tolerance", [(np.float64, 1e-12), (np.float32, 2e-5)])
def test_loss_gradient_and_outputs_equal_those_of_the_stacked_network(dtype, tolerance):
    X, _ = _utterances()
    window = ContextWindow(width=2, step=3).fit(X)
    n_offsets = len(window.offsets_)
    rng = np.random.default_rng(1)
    scale, shift = rng.uniform(0.5, 2.0, (n_offsets, 5)), rng.normal(size=(n_offsets, 5))
    stacked = np.vstack([window._stack(x) for x in X]) * scale.ravel() + shift.ravel()
    Y = rng.normal(size=(len(stacked), 3))
    network = Network(n_offsets * 5, 6, 3, "tanh", alpha=0.1)
    context_network = ContextNetwork(6, 3, "tanh", 0.1, scale, shift)
    theta = network.init_params(np.random.RandomState(0))
    frames = ContextFrames([x.astype(dtype) for x in X], window.offsets_)
    loss, grad = network.loss_and_grad(theta, stacked.astype(dtype), Y.astype(dtype))
    context_loss, context_grad = context_network.loss_and_grad(theta, frames, Y.astype(dtype))
    assert context_loss == pytest.approx(loss, rel=tolerance)
    np.testing.assert_allclose(context_grad, grad, rtol=tolerance, atol=tolerance * 1e-2)
    out = network.forward(theta, stacked.astype(dtype))
    context_out = context_network.forward(theta, frames)
    np.testing.assert_allclose(
        context_out, out, rtol=tolerance, atol=tolerance * np.abs(out).max()
    )
    # Mini-batches gather the stacked columns of their rows.
    rows = np.array([0, 89, 90, 96, 97, 256, 257, 317])
    frames = ContextFrames(X, window.offsets_)
    np.testing.assert_array_equal(frames[rows], np.vstack([window._stack(x) for x in X])[rows])


@pytest.mark.parametrize("offsets", [[-4, -2, 0, 2, 4], [-3, 0, 3], [-1, 0, 1], [-2, 0, 5], [0]])
@pytest.mark.parametrize("block", [7, 64, 1000])
def test_every_block_holds_the_stacked_context_of_its_frames(offsets, block):
    # Blocks cut utterances at every phase of the offsets' step, and span several.
    X, _ = _utterances()
    frames = ContextFrames(X, offsets)
    stacked = frames[np.arange(len(frames))]
    reach = max(abs(o) for o in offsets)
    first_rows = [np.clip(np.arange(len(x))[:, None] + offsets, 0, len(x) - 1) for x in X]
    expected = np.vstack([x[rows].reshape(len(x), -1) for x, rows in zip(X, first_rows)])
    np.testing.assert_array_equal(stacked, expected)
    assert frames.reach == reach
    out = np.empty((block, stacked.shape[1]))
    for first, runs in frames.blocks(block):
        copied = frames._copy_runs(runs, out)
        np.testing.assert_array_equal(copied, stacked[first : first + len(copied)])


def _fit(model, X, y):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        return model.fit(X, y)


@pytest.mark.parametrize("scaling", ["minmax", "standard", None])
@pytest.mark.parametrize("output", ["angles", "trajectory"])
def test_with_the_same_weights_the_predictions_are_the_stacked_pipelines(scaling, output):
    X, y = _utterances()
    settings = {"hidden_layer_size": 6, "max_iter": 5, "scaling": scaling, "output": output}
    settings["random_state"] = 0  # the same validation split
    stacked = _fit(
        make_pipeline(ContextWindow(width=3, step=2), MLPHeadRegressor(**settings)), X, y
    )
    model = _fit(MLPHeadRegressor(context_width=3, context_step=2, **settings), X, y)
    assert [w.shape for w in model.coefs_] == [w.shape for w in stacked[-1].coefs_]
    model.coefs_, model.intercepts_ = stacked[-1].coefs_, stacked[-1].intercepts_
    if output == "trajectory":
        model.residual_variance_ = stacked[-1].residual_variance_
    for ours, theirs in zip(model.predict(X), stacked.predict(X)):
        np.testing.assert_allclose(ours, theirs, rtol=1e-9, atol=1e-9)


def test_training_follows_the_stacked_pipeline():
    X, y = _utterances(lengths=(120, 80, 150, 60, 90, 110, 70))
    settings = {"hidden_layer_size": 6, "max_iter": 15, "random_state": 0}
    for solver in ("adam", "scg"):
        stacked = _fit(
            make_pipeline(
                ContextWindow(width=2, step=4), MLPHeadRegressor(solver=solver, **settings)
            ),
            X,
            y,
        )
        model = _fit(
            MLPHeadRegressor(solver=solver, context_width=2, context_step=4, **settings), X, y
        )
        # float32 sums in another order: Adam stays within rounding; SCG's finite
        # differences magnify rounding, so its path drifts apart slowly.
        rtol = 1e-5 if solver == "adam" else 1e-2
        np.testing.assert_allclose(model.loss_curve_[:3], stacked[-1].loss_curve_[:3], rtol=rtol)


def test_components_reduce_the_inputs_and_still_learn():
    # Eight features mixing three smooth sources: three components hold what matters.
    rng = np.random.default_rng(2)
    mixing = rng.normal(size=(3, 8))
    sources = [np.cumsum(rng.normal(size=(n, 3)), axis=0) / 5 for n in (300, 250, 280, 320)]
    X = [z @ mixing + 0.05 * rng.normal(size=(len(z), 8)) for z in sources]
    y = [10 * np.tanh(z) for z in sources]
    settings = {"hidden_layer_size": 8, "max_iter": 300, "random_state": 0}
    settings.update(context_width=2, context_step=3, context_components=3)
    model = _fit(MLPHeadRegressor(**settings), X, y)
    assert model.coefs_[0].shape == (5 * 3, 8)
    assert model.score(X, y) > 0.9
    again = _fit(clone(model), X, y)
    for a, b in zip(model.predict(X), again.predict(X)):
        np.testing.assert_array_equal(a, b)


def test_context_settings_get_clear_errors():
    X, y = _utterances()
    with pytest.raises(ValueError, match="context of a frame is read in its utterance"):
        MLPHeadRegressor(context_width=2).fit(np.vstack(X), np.vstack(y))
    model = _fit(MLPHeadRegressor(context_width=1, hidden_layer_size=3, max_iter=2), X, y)
    with pytest.raises(ValueError, match="give X as a list of sequences"):
        model.predict(np.vstack(X))
    with pytest.raises(ValueError, match="context_components=9 is more than the 5"):
        MLPHeadRegressor(context_components=9).fit(X, y)
    with pytest.raises(ValueError, match="context_step"):
        MLPHeadRegressor(context_width=1, context_step=0).fit(X, y)


def test_partial_fit_reads_the_context_of_its_chunks():
    X, y = _utterances(lengths=(120, 80, 150, 60, 90, 110, 70))
    model = MLPHeadRegressor(
        solver="adam", hidden_layer_size=6, context_width=2, context_step=4, random_state=0
    )
    for _ in range(30):
        model.partial_fit(X[:4], y[:4])
    assert model.coefs_[0].shape == (5 * 5, 6)
    assert model.loss_curve_[-1] < 0.7 * model.loss_curve_[0]
    assert [p.shape for p in model.predict(X[4:])] == [x[:, :3].shape for x in X[4:]]
