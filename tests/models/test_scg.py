import numpy as np
import pytest
import scipy.optimize

from sklearn_headmotion.models import scg_minimize
from sklearn_headmotion.models._network import Network


def _quadratic(n, seed, condition=10.0):
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    A = Q @ np.diag(np.geomspace(1.0, condition, n)) @ Q.T
    b = rng.normal(size=n)
    return A, b


@pytest.mark.parametrize("n", [5, 10, 20, 50])
def test_convex_quadratic_converges_in_about_n_iterations(n):
    A, b = _quadratic(n, seed=n)
    result = scg_minimize(
        lambda x: (0.5 * x @ A @ x - b @ x, A @ x - b), np.zeros(n), min_grad=1e-6
    )
    np.testing.assert_allclose(result.x, np.linalg.solve(A, b), rtol=1e-5, atol=1e-6)
    assert result.message == "gradient below min_grad"
    # Conjugate gradients end in n steps in exact arithmetic (fewer when eigenvalues
    # cluster); rounding may cost a step or two.
    assert result.n_iter <= n + 2


def test_ill_conditioned_quadratic_still_converges():
    A, b = _quadratic(40, seed=3, condition=1e4)
    result = scg_minimize(
        lambda x: (0.5 * x @ A @ x - b @ x, A @ x - b), np.zeros(40), min_grad=1e-4
    )
    assert result.message == "gradient below min_grad" and result.n_iter < 400
    np.testing.assert_allclose(result.x, np.linalg.solve(A, b), atol=1e-3)


def test_rosenbrock_reaches_the_minimum():
    result = scg_minimize(
        lambda x: (scipy.optimize.rosen(x), scipy.optimize.rosen_der(x)),
        np.array([-1.2, 1.0, -0.5, 0.8]),
        max_iter=5000,
        min_grad=1e-9,
    )
    np.testing.assert_allclose(result.x, np.ones(4), atol=1e-5)
    assert np.all(np.diff(result.fun_history) <= 1e-12)  # never accepts an increase


def test_stopping_rules():
    A, b = _quadratic(10, seed=1)

    def fg(x):
        return 0.5 * x @ A @ x - b @ x, A @ x - b

    assert scg_minimize(fg, np.zeros(10), max_iter=3).n_iter == 3
    goal = scg_minimize(fg, np.zeros(10), goal=-0.1)
    assert goal.message == "objective reached goal" and goal.fun <= -0.1
    stopped = scg_minimize(fg, np.zeros(10), callback=lambda x, k, f: k == 4)
    assert stopped.n_iter == 4 and stopped.message == "stopped by callback"
    at_minimum = scg_minimize(fg, np.linalg.solve(A, b))
    assert at_minimum.n_iter == 0


def _small_mlp_problem(seed=0):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1, 1, size=(300, 2)).astype(np.float32)
    Y = (np.sin(2 * X[:, :1]) * X[:, 1:] + 0.05 * rng.normal(size=(300, 1))).astype(np.float32)
    network = Network(2, 4, 1, "tanh", alpha=1e-3)
    return network, X, Y, network.init_params(np.random.RandomState(seed))


def test_network_gradient_matches_finite_differences():
    network, X, Y, theta = _small_mlp_problem()
    X, Y = X.astype(np.float64), Y.astype(np.float64)

    def loss64(t):
        # The same objective in float64, so finite differences are accurate.
        W1, b1, W2, b2 = network.unpack(t, dtype=np.float64)
        out = np.tanh(X @ W1 + b1) @ W2 + b2
        return 0.5 * np.mean((out - Y) ** 2) + 0.5 * network.alpha * (
            np.sum(W1**2) + np.sum(W2**2)
        ) / len(X)

    _, analytic = network.loss_and_grad(theta, X.astype(np.float32), Y.astype(np.float32))
    numeric = scipy.optimize.approx_fprime(theta, loss64, 1e-6)
    np.testing.assert_allclose(analytic, numeric, rtol=1e-3, atol=1e-6)


def test_small_mlp_reaches_the_same_loss_as_lbfgs():
    network, X, Y, theta0 = _small_mlp_problem()
    X, Y = X.astype(np.float64), Y.astype(np.float64)  # float64: converge tightly
    scg = scg_minimize(
        lambda t: network.loss_and_grad(t, X, Y), theta0, max_iter=20000, min_grad=1e-8
    )
    assert scg.message == "gradient below min_grad"
    lbfgs = scipy.optimize.minimize(
        lambda t: network.loss_and_grad(t, X, Y),
        theta0,
        jac=True,
        method="L-BFGS-B",
        options={"maxiter": 20000, "gtol": 1e-9, "ftol": 0},
    )
    assert scg.fun == pytest.approx(lbfgs.fun, rel=1e-6)


@pytest.mark.parametrize("activation", ["tanh", "logistic", "relu"])
def test_blocked_gradient_matches_finite_differences_for_every_activation(activation):
    rng = np.random.default_rng(1)
    X, Y = rng.normal(size=(9000, 5)), rng.normal(size=(9000, 2))  # spans three blocks
    network = Network(5, 7, 2, activation, alpha=0.1)
    theta = network.init_params(np.random.RandomState(0))
    loss, analytic = network.loss_and_grad(theta, X, Y)
    assert loss == pytest.approx(network.loss(theta, X, Y), rel=1e-12)
    numeric = scipy.optimize.approx_fprime(theta, lambda t: network.loss(t, X, Y), 1e-7)
    np.testing.assert_allclose(analytic, numeric, rtol=1e-4, atol=1e-6 * np.abs(numeric).max())
