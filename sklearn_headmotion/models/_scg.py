"""Scaled conjugate gradient (Møller 1993), as in MATLAB's ``trainscg``.

Møller, M. F. (1993). A scaled conjugate gradient algorithm for fast supervised
learning. Neural Networks, 6(4), 525-533.

SCG is a conjugate gradient method without line search. The curvature along the search
direction ``p`` comes from a finite difference of gradients,
``s = (g(w + sigma_k p) - g(w)) / sigma_k`` with ``sigma_k = sigma / |p|``, and a
Levenberg-Marquardt style scale ``lambda`` keeps it positive and is adapted by comparing
the predicted with the actual decrease of the objective. The variable names follow the
paper (and ``trainscg``): ``mu = p . r``, ``delta = p . s``, ``alpha = mu / delta`` and
the comparison parameter ``Delta = 2 delta (f(w) - f(w + alpha p)) / mu^2``.
"""

from dataclasses import dataclass, field
from numbers import Integral, Real

import numpy as np

from .._compat import Interval, validate_params

__all__ = ["SCGResult", "scg_minimize"]

# Bounds of the scale parameter: they only keep the arithmetic finite.
_LAMBDA_MIN, _LAMBDA_MAX = 1e-15, 1e100


@dataclass
class SCGResult:
    """Outcome of :func:`scg_minimize`.

    Its fields are its parameters and its attributes.

    Parameters
    ----------
    x : ndarray
        Final point.
    fun : float
        Objective at ``x``.
    grad_norm : float
        Euclidean norm of the gradient at ``x``.
    n_iter : int
        Iterations (epochs) run.
    n_evaluations : int
        Objective and gradient evaluations.
    message : str
        Why the optimization stopped.
    fun_history : list of float
        Objective after every iteration.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion.models import scg_minimize
    >>> result = scg_minimize(lambda x: (float(x @ x), 2 * x), np.ones(3))
    >>> result.fun < 1e-8, result.message != ""
    (True, True)
    """

    x: np.ndarray
    fun: float
    grad_norm: float
    n_iter: int
    n_evaluations: int
    message: str
    fun_history: list = field(default_factory=list)


@validate_params(
    {
        "fun_and_grad": [callable],
        "x0": ["array-like"],
        "grad": [callable, None],
        "max_iter": [Interval(Integral, 0, None, closed="left")],
        "min_grad": [Interval(Real, 0, None, closed="left")],
        "goal": [Real],
        "sigma": [Interval(Real, 0, None, closed="neither")],
        "lambda_init": [Interval(Real, 0, None, closed="neither")],
        "callback": [callable, None],
    },
    prefer_skip_nested_validation=True,
)
def scg_minimize(
    fun_and_grad,
    x0,
    *,
    grad=None,
    max_iter=3000,
    min_grad=1e-6,
    goal=-np.inf,
    sigma=5e-5,
    lambda_init=5e-7,
    callback=None,
):
    """Minimize a differentiable function with scaled conjugate gradient.

    Stopping rules, checked after every iteration as ``trainscg`` does: ``max_iter``
    iterations; the objective at or below ``goal``; the gradient norm below
    ``min_grad``; ``callback`` returning True (early stopping on validation data).

    Parameters
    ----------
    fun_and_grad : callable
        ``fun_and_grad(x) -> (f, g)``: objective (float) and gradient (ndarray).
    x0 : ndarray of shape (n_params,)
        Starting point.
    grad : callable, default=None
        ``grad(x) -> g`` alone, for the finite-difference curvature; defaults to the
        gradient part of ``fun_and_grad``.
    max_iter : int, default=3000
        Maximum number of iterations (``trainscg``'s epochs).
    min_grad : float, default=1e-6
        Stop when the gradient norm falls below this.
    goal : float, default=-inf
        Stop when the objective reaches this value.
    sigma : float, default=5e-5
        Finite-difference step for the curvature, relative to ``|p|``.
    lambda_init : float, default=5e-7
        Initial scale parameter.
    callback : callable, default=None
        ``callback(x, iteration, f) -> bool`` after every iteration; True stops.

    Returns
    -------
    SCGResult
        Final point, objective and diagnostics.

    References
    ----------
    .. [1] M. F. Moller, "A scaled conjugate gradient algorithm for fast supervised
           learning", Neural Networks 6(4), 1993.

    Examples
    --------
    >>> import numpy as np
    >>> A = np.diag([1.0, 10.0, 100.0])
    >>> res = scg_minimize(lambda x: (0.5 * x @ A @ x, A @ x), np.ones(3))
    >>> res.grad_norm < 1e-6, res.n_iter <= 6
    (True, True)
    """
    if grad is None:

        def grad(x):
            return fun_and_grad(x)[1]

    w = np.array(x0, dtype=np.float64, copy=True)
    n_params = w.size
    f, g = fun_and_grad(w)
    n_evaluations = 1
    r = -g  # steepest descent direction
    p = r.copy()
    p_sq = float(p @ p)
    lam, lam_bar = lambda_init, 0.0
    success = True
    history = []
    message = f"maximum number of iterations ({max_iter}) reached"
    delta = 0.0

    if np.sqrt(float(g @ g)) < min_grad:
        return SCGResult(
            w,
            float(f),
            float(np.sqrt(g @ g)),
            0,
            n_evaluations,
            "gradient below min_grad at the start",
            history,
        )

    iteration = 0
    for iteration in range(1, max_iter + 1):
        if success:
            # Second-order information along p from a difference of gradients.
            sigma_k = sigma / np.sqrt(p_sq)
            s = (grad(w + sigma_k * p) - g) / sigma_k
            n_evaluations += 1
            delta = float(p @ s)
        mu = float(p @ r)
        # Scale: delta + (lambda - lambda_bar) |p|^2, made positive if needed.
        delta = delta + (lam - lam_bar) * p_sq
        if delta <= 0:
            lam_bar = 2.0 * (lam - delta / p_sq)
            delta = -delta + lam * p_sq
            lam = lam_bar
        alpha = mu / delta
        w_new = w + alpha * p
        f_new, g_new = fun_and_grad(w_new)
        n_evaluations += 1
        comparison = 2.0 * delta * (f - f_new) / (mu * mu) if mu != 0 else -1.0

        if comparison >= 0 and np.isfinite(f_new):
            w, f, r_old = w_new, f_new, r
            g = g_new
            r = -g
            lam_bar = 0.0
            success = True
            if iteration % n_params == 0:
                p = r.copy()  # restart every n_params iterations
            else:
                beta = (float(r @ r) - float(r @ r_old)) / mu
                p = r + beta * p
            p_sq = float(p @ p)
            if comparison >= 0.75:
                lam = max(0.25 * lam, _LAMBDA_MIN)
        else:
            lam_bar = lam
            success = False
        if comparison < 0.25:
            lam = min(lam + delta * (1.0 - comparison) / p_sq, _LAMBDA_MAX)

        history.append(float(f))
        grad_norm = float(np.sqrt(g @ g))
        if f <= goal:
            message = "objective reached goal"
            break
        if grad_norm < min_grad:
            message = "gradient below min_grad"
            break
        if callback is not None and callback(w, iteration, float(f)):
            message = "stopped by callback"
            break
        if p_sq == 0.0:
            message = "search direction vanished"
            break
    return SCGResult(
        w, float(f), float(np.sqrt(g @ g)), iteration, n_evaluations, message, history
    )
