"""The network's training loop: SCG, Adam or L-BFGS with early stopping by utterance."""

import warnings

import numpy as np
import scipy.optimize
from joblib import effective_n_jobs
from sklearn.exceptions import ConvergenceWarning

from ._adam import Adam, adam_epoch
from ._scg import scg_minimize

__all__ = ["train_network"]


def train_network(estimator, network, theta0, X, Y, validation, rng):
    """Train ``network`` from ``theta0`` with ``estimator``'s solver and stopping rules.

    Sets ``estimator``'s ``loss_curve_``, ``validation_scores_``, ``n_iter_``,
    ``stop_reason_`` and ``best_validation_score_`` (and its Adam state), warns when
    ``max_iter`` was reached, and returns the parameters: the best on the validation
    utterances when there are some.
    """
    estimator.loss_curve_ = []
    estimator.validation_scores_ = [] if validation is not None else None
    best = {"score": -np.inf, "theta": theta0, "fails": 0}
    every = max(1, 100 // estimator.verbose) if estimator.verbose else 0
    with network.threads(effective_n_jobs(estimator.n_jobs)):
        theta = _run_solver(estimator, network, theta0, X, Y, validation, rng, best, every)
    if validation is not None and best["score"] > -np.inf:
        theta = best["theta"]
        estimator.best_validation_score_ = best["score"]
    else:
        estimator.best_validation_score_ = None
    if estimator.stop_reason_.startswith("maximum"):
        warnings.warn(
            f"MLPHeadRegressor stopped after max_iter={estimator.max_iter} epochs without "
            "meeting a stopping rule.",
            ConvergenceWarning,
            stacklevel=3,
        )
    return theta


def _run_solver(estimator, network, theta0, X, Y, validation, rng, best, every):
    """The solver's epochs, each followed by the validation check; the last parameters."""
    if validation is not None:
        X_valid, y_valid = validation
        valid_ss = float(np.sum(np.square(y_valid - y_valid.mean(axis=0), dtype=np.float64)))

    def after_epoch(theta, iteration, loss):
        estimator.loss_curve_.append(loss)
        message = f"epoch {iteration}: loss {loss:.6g}"
        stop = False
        if validation is not None:
            out = network.forward(theta, X_valid)
            residual = float(np.sum(np.square(out - y_valid, dtype=np.float64)))
            score = 1.0 - residual / valid_ss if valid_ss > 0 else -residual
            estimator.validation_scores_.append(score)
            message += f", validation R2 {score:.4f}"
            if score > best["score"]:
                best.update(score=score, theta=np.array(theta, copy=True), fails=0)
            else:
                best["fails"] += 1
                stop = best["fails"] >= estimator.n_iter_no_change
        if every and iteration % every == 0:
            print(message)
        return stop

    if estimator.solver == "scg":
        result = scg_minimize(
            lambda t: network.loss_and_grad(t, X, Y),
            theta0,
            grad=lambda t: network.grad(t, X, Y),
            max_iter=estimator.max_iter,
            min_grad=estimator.tol,
            sigma=estimator.scg_sigma,
            lambda_init=estimator.scg_lambda,
            callback=after_epoch,
        )
        theta, estimator.n_iter_, estimator.stop_reason_ = result.x, result.n_iter, result.message
    elif estimator.solver == "adam":
        theta, estimator.n_iter_, estimator.stop_reason_ = _adam(
            estimator, network, theta0, X, Y, after_epoch, rng
        )
    else:
        theta, estimator.n_iter_, estimator.stop_reason_ = _lbfgs(
            estimator, network, theta0, X, Y, after_epoch
        )
    return theta


def _adam(estimator, network, theta0, X, Y, after_epoch, rng):
    """Adam epochs until a stopping rule or ``max_iter``."""
    theta = np.array(theta0, dtype=np.float64)
    estimator._optimizer = Adam(network.n_params, estimator.learning_rate_init)
    best_loss, fails = np.inf, 0
    for epoch in range(1, estimator.max_iter + 1):
        loss = adam_epoch(
            network.loss_and_grad, theta, X, Y, estimator._optimizer, estimator.batch_size, rng
        )
        if after_epoch(theta, epoch, loss):
            return theta, epoch, "validation score did not improve"
        if not estimator.early_stopping:
            fails = 0 if loss < best_loss - estimator.tol else fails + 1
            best_loss = min(best_loss, loss)
            if fails >= estimator.n_iter_no_change:
                return theta, epoch, "training loss did not improve by tol"
    return theta, estimator.max_iter, f"maximum number of epochs ({estimator.max_iter}) reached"


def _lbfgs(estimator, network, theta0, X, Y, after_epoch):
    """scipy's L-BFGS-B, one callback per iteration."""
    state = {"iteration": 0, "theta": theta0, "stopped": False}

    def callback(intermediate_result):
        state["iteration"] += 1
        state["theta"] = intermediate_result.x
        if after_epoch(intermediate_result.x, state["iteration"], intermediate_result.fun):
            state["stopped"] = True
            raise StopIteration

    result = scipy.optimize.minimize(
        lambda t: network.loss_and_grad(t, X, Y),
        theta0,
        jac=True,
        method="L-BFGS-B",
        callback=callback,
        options={
            "maxiter": estimator.max_iter,
            "gtol": estimator.tol,
            "maxfun": 2 * estimator.max_iter,
        },
    )
    if state["stopped"]:
        return state["theta"], state["iteration"], "stopped by callback"
    if result.nit >= estimator.max_iter:
        message = f"maximum number of iterations ({estimator.max_iter}) reached"
    else:
        message = str(result.message)
    return result.x, result.nit, message
