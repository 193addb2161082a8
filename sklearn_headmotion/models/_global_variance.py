"""Parameter generation considering the global variance, solved exactly in O(T).

For one static dimension, with the trajectory precision ``A = W' P W`` and
``b = W' P mu`` of :mod:`._mlpg` (both already multiplied by HTS's weight ``1 / (n_windows
T)``), Toda and Tokuda's (2007) criterion, as HTS uses it, is

    f(c) = -c'Ac / 2 + b'c - kappa (v(c) - gv_mean)^2 / 2,    v(c) = c'Jc / T,

with ``J = I - 11'/T`` (the centring projector) and ``kappa = gv_weight / gv_variance``.
HTS climbs ``f`` with a few gradient steps from a variance-scaled start; this module finds
its maximum instead. At a stationary point

    (A - lam J) c = b,    lam = 2 kappa (gv_mean - v(c)) / T,

so ``c`` is a function ``c(lam)`` of one scalar, and the maximum is the root of the
secular equation ``v(c(lam)) = t(lam) = gv_mean - lam T / (2 kappa)`` with ``A - lam J``
positive definite, i.e. ``lam`` below the smallest eigenvalue ``lam_1`` of the pencil
``(A, J)``: the characterization of the trust-region subproblem (More and Sorensen 1983).
On that interval ``v`` rises from its plain-MLPG value to infinity, so the root is unique
and is the global maximum.

The root lies just below ``lam_1`` when the model asks for much more variance than MLPG
gives (as the HMMs do), where ``v`` has poles at the pencil's clustered lowest
eigenvalues. So the multiplier is found as the Lanczos methods for trust-region problems
do (GLTR, Gould et al. 1999): ``c(lam) = (I - lam A^-1 J)^-1 A^-1 b`` lies in the Krylov
space of ``A^-1 J`` started at the plain trajectory ``A^-1 b``, for every ``lam``; Lanczos
in the ``A`` inner product reduces the problem to a small tridiagonal one whose secular
equation is solved exactly (its poles known), and the space grows until the multiplier
stops changing. Each step is one solve with the Cholesky factor of ``A``, computed once.
The trajectory is then solved exactly at that multiplier, ``(A - lam J) c = b`` (``J``'s
rank-one part by Sherman-Morrison), after checking that ``A - lam J`` is positive
definite: a Cholesky factorization of ``A - lam I`` proves it; when that fails, the form
on zero-mean trajectories, ``D (A - lam I) D'`` in the banded basis of first differences
``D'``, and its Schur complement with the constant trajectory decide. Every step is
O(T); all dimensions are processed at once, their matrices stacked block-diagonally in
one band.

References
----------
.. [1] T. Toda and K. Tokuda, "A speech parameter generation algorithm considering global
       variance for HMM-based speech synthesis", IEICE Trans. Inf. & Syst. E90-D(5), 2007.
.. [2] J. J. More and D. C. Sorensen, "Computing a trust region step", SIAM J. Sci. Stat.
       Comput. 4(3), 1983.
.. [3] N. I. M. Gould, S. Lucidi, M. Roma and Ph. L. Toint, "Solving the trust-region
       subproblem using the Lanczos method", SIAM J. Optim. 9(2), 1999.
"""

import warnings

import numpy as np
from scipy.linalg import LinAlgError, cho_solve_banded, cholesky_banded
from scipy.linalg.lapack import dgbtrf, dgbtrs, dpbtrf, dpbtrs
from sklearn.exceptions import ConvergenceWarning

__all__ = ["generate_with_global_variance"]

#: Lanczos steps between two solutions of the reduced problem, and the first of them.
#: Each solution costs an eigendecomposition of the small tridiagonal matrix, worth a few
#: steps at 1e3 frames; one step apart, the multiplier of a stored HMM case moved by
#: less than ``tol`` once before it had converged, two steps apart it never did.
_CHECK_EVERY = 2
_FIRST_CHECK = 6


def _stacked(bands):
    """The dimensions' upper bands side by side: one block-diagonal band matrix."""
    n_dims, rows, n_frames = bands.shape
    return np.ascontiguousarray(bands.transpose(1, 0, 2).reshape(rows, n_dims * n_frames))


def _general_band(bands):
    """LAPACK's general band layout (``dgbtrf``) of stacked symmetric upper-band blocks.

    ``bands`` has shape (n_blocks, u + 1, n) in scipy's upper layout; the result holds
    the block-diagonal matrix of all blocks, (3u + 1, n_blocks * n), with ``u`` rows of
    workspace on top for the LU's fill-in.
    """
    n_blocks, rows, n = bands.shape
    u = rows - 1
    out = np.zeros((n_blocks, 3 * u + 1, n))
    for offset in range(u + 1):
        out[:, 2 * u - offset, offset:] = bands[:, u - offset, offset:]
        if offset:
            out[:, 2 * u + offset, : n - offset] = bands[:, u - offset, offset:]
    return out.transpose(1, 0, 2).reshape(3 * u + 1, n_blocks * n)


def _centred_form(bands, shift):
    """Upper band of ``D (A - shift I) D'``: the form on zero-mean trajectories.

    ``D`` is the (T - 1) x T first-difference matrix; its transpose's columns
    ``e_i - e_(i+1)`` are a banded basis of the zero-mean trajectories.
    """
    u = bands.shape[0] - 1
    n = bands.shape[1]

    def diagonal(k):  # B[a, a + k] for a = 0 .. n - 1 - |k|
        k = abs(k)
        if k > u:
            return np.zeros(max(n - k, 0))
        values = bands[u - k, k:].copy()
        if k == 0:
            values -= shift
        return values

    out = np.zeros((u + 2, n - 1))
    for offset in range(u + 2):
        m = n - 1 - offset
        if m <= 0:
            continue
        lower = diagonal(offset - 1)  # B[i + 1, i + offset]
        lower = lower[1 : m + 1] if offset >= 1 else lower[:m]
        value = (
            diagonal(offset)[:m] - diagonal(offset + 1)[:m] - lower + diagonal(offset)[1 : m + 1]
        )
        out[u + 1 - offset, offset:] = value
    return out


def _definite_on_zero_mean(bands, lam):
    """Whether ``A - lam J`` is positive definite, given that ``A - lam I`` is not.

    The form on zero-mean trajectories, ``D (A - lam I) D'``, and its Schur complement
    with the constant trajectory must both be positive (see the module docstring).
    """
    try:
        factor = cholesky_banded(_centred_form(bands, lam), lower=False, check_finite=False)
    except LinAlgError:
        return False
    row_sums = _row_sums(bands)  # A 1 (J 1 = 0, so the constant sees A alone)
    coupling = row_sums[:-1] - row_sums[1:]  # D A 1
    solved = cho_solve_banded((factor, False), coupling, check_finite=False)
    return row_sums.sum() - coupling @ solved > 0


def _row_sums(bands):
    """``A 1`` for a symmetric matrix in scipy's upper banded layout."""
    upper = bands.shape[0] - 1
    out = bands[upper].copy()
    for offset in range(1, upper + 1):
        row = bands[upper - offset, offset:]
        out[:-offset] += row
        out[offset:] += row
    return out


def _reduced_multiplier(alpha, beta, norm_b, gv_mean, kappa, n_frames, growing):
    """Root of the secular equation restricted to the Krylov space, per dimension.

    The Lanczos matrix ``T`` (diagonal ``alpha``, off-diagonal ``beta``) is ``Q'JQ`` for
    the A-orthonormal basis ``Q`` whose first vector is the plain trajectory over its
    norm ``norm_b``. With ``T = S diag(theta) S'`` the reduced trajectory is
    ``y(lam) = S (1 - lam theta)^-1 g`` with ``g = norm_b S'e_1``, and its variance is
    ``sum theta g^2 / (1 - lam theta)^2 / T``; its pole is ``1 / max(theta)``. Newton's
    method on the concave ``v^-1/2 - t^-1/2`` from the right of the root (just below the
    reduced pole, or at 0 when the variance shrinks) decreases monotonically to it.
    """
    n_dims, k = alpha.shape
    tridiagonal = np.zeros((n_dims, k, k))
    index = np.arange(k)
    tridiagonal[:, index, index] = alpha
    tridiagonal[:, index[:-1], index[1:]] = beta[:, : k - 1]
    tridiagonal[:, index[1:], index[:-1]] = beta[:, : k - 1]
    theta, vectors = np.linalg.eigh(tridiagonal)
    g2 = (norm_b[:, None] * vectors[:, 0, :]) ** 2
    largest = theta.max(axis=1)
    pole = np.where(largest > 0, 1.0 / np.maximum(largest, 1e-300), np.inf)
    lam = np.where(growing, np.minimum(pole, 2 * kappa * gv_mean / n_frames) * (1 - 1e-9), 0)
    for _ in range(100):
        denominator = 1.0 - lam[:, None] * theta
        variance = (theta * g2 / denominator**2).sum(axis=1) / n_frames
        slope = (2.0 * theta**2 * g2 / denominator**3).sum(axis=1) / n_frames
        target = gv_mean - lam * n_frames / (2.0 * kappa)
        secular = variance**-0.5 - target**-0.5
        derivative = -0.5 * variance**-1.5 * slope - n_frames / (4 * kappa) * target**-1.5
        step = np.where(secular < 0, -secular / derivative, 0.0)
        lam = lam + step
        if np.all(np.abs(step) <= 1e-15 * np.abs(lam)):
            break
    return lam


def _krylov_multiplier(plain, rhs, factor, gv_mean, kappa, growing, max_iter, tol):
    """The multiplier ``lam`` of every dimension by Lanczos on ``A^-1 J`` (module docstring).

    Returns the multipliers and whether each stopped changing (relative change at most
    ``tol`` between two solutions of the reduced problem, or an invariant space).
    """
    n_dims, n_frames = plain.shape
    norm_b = np.sqrt(np.maximum(np.einsum("dt,dt->d", plain, rhs), 0.0))  # |A^-1 b|_A
    basis = np.empty((n_dims, min(max_iter, 32) + 1, n_frames))  # grows when needed
    basis[:, 0] = plain / norm_b[:, None]
    alpha, beta = np.zeros((n_dims, max_iter)), np.zeros((n_dims, max_iter))
    lam = previous = np.full(n_dims, np.nan)
    converged = np.zeros(n_dims, dtype=bool)
    for step in range(1, max_iter + 1):
        q = basis[:, step - 1]
        centred = q - q.mean(axis=1, keepdims=True)  # J q = A (A^-1 J q)
        w, _ = dpbtrs(factor, centred.ravel())
        w = w.reshape(n_dims, n_frames)
        # Full reorthogonalization; <w, q_i>_A = (A w)' q_i = (J q)' q_i. A product per
        # dimension: one BLAS call each, several times faster than a batched matmul.
        for d in range(n_dims):
            coefficients = basis[d, :step] @ centred[d]
            w[d] -= coefficients @ basis[d, :step]
            alpha[d, step - 1] = coefficients[-1]
        # |w|_A^2 = w' J q once w is A-orthogonal to the basis.
        beta[:, step - 1] = np.sqrt(np.maximum(np.einsum("dt,dt->d", w, centred), 0.0))
        scale = np.abs(alpha[:, :step]).max(axis=1)
        # A dimension whose space is invariant is solved exactly in it: its basis ends
        # (zero vectors add nothing to the reduced problem).
        exhausted = beta[:, step - 1] <= 1e-14 * scale
        beta[exhausted, step - 1] = 0.0
        invariant = exhausted.all()
        check = step >= _FIRST_CHECK and step % _CHECK_EVERY == 0
        if check or step == max_iter or invariant:
            lam = _reduced_multiplier(
                alpha[:, :step], beta[:, :step], norm_b, gv_mean, kappa, n_frames, growing
            )
            converged = np.abs(lam - previous) <= tol * np.abs(lam)
            if invariant or converged.all():
                return lam, np.ones(n_dims, dtype=bool)
            previous = lam
        if step + 1 > basis.shape[1] - 1 and step < max_iter:
            grown = np.empty((n_dims, min(2 * basis.shape[1], max_iter + 1), n_frames))
            grown[:, : basis.shape[1]] = basis
            basis = grown
        if step < max_iter:
            divisor = np.where(exhausted, 1.0, beta[:, step - 1])[:, None]
            np.divide(w, divisor, out=basis[:, step])
            basis[exhausted, step] = 0.0
    return lam, converged


def _shifted_solve(bands, rhs, lam):
    """``(A - lam J)^-1 rhs`` for one dimension by banded LU and Sherman-Morrison."""
    n_frames = len(rhs)
    upper = bands.shape[0] - 1
    shifted = _general_band(bands[None])
    shifted[2 * upper] -= lam
    lu, pivots, _ = dgbtrf(shifted, upper, upper, overwrite_ab=1)
    x, _ = dgbtrs(lu, upper, upper, np.column_stack([rhs, np.ones(n_frames)]), pivots)
    solution, ones = x[:, 0], x[:, 1]
    scale = lam / n_frames * solution.sum() / (1.0 + lam / n_frames * ones.sum())
    return solution - ones * scale


def _definite_solve(bands, rhs, lam):
    """``(A - lam J)^-1 rhs`` of every dimension by Cholesky of ``A - lam I``, or None.

    None when ``A - lam I`` is not positive definite (for some dimension).
    """
    n_dims, n_frames = rhs.shape
    shifted = bands.copy()
    shifted[:, -1] -= lam[:, None]
    factor, info = dpbtrf(_stacked(shifted))
    if info != 0:
        return None
    # Both right-hand sides in Fortran order, which LAPACK reads without a copy.
    both = np.empty((2, rhs.size))
    both[0], both[1] = rhs.ravel(), 1.0
    x, _ = dpbtrs(factor, both.T, overwrite_b=1)
    solution = x[:, 0].reshape(n_dims, n_frames)
    ones = x[:, 1].reshape(n_dims, n_frames)
    scale = lam / n_frames * solution.sum(axis=1)
    scale /= 1.0 + lam / n_frames * ones.sum(axis=1)
    return solution - ones * scale[:, None]


def _trajectories_at(bands, rhs, lam):
    """``(A - lam J)^-1 b`` of every dimension, and whether ``A - lam J`` is definite."""
    out = _definite_solve(bands, rhs, lam)
    if out is not None:  # A - lam I positive definite: so is A - lam J
        return out, np.ones(len(lam), dtype=bool)
    out = np.empty_like(rhs)
    definite = np.ones(len(lam), dtype=bool)
    for d in range(len(lam)):
        solved = _definite_solve(bands[d : d + 1], rhs[d : d + 1], lam[d : d + 1])
        if solved is not None:
            out[d] = solved[0]
        else:
            definite[d] = _definite_on_zero_mean(bands[d], lam[d])
            out[d] = _shifted_solve(bands[d], rhs[d], lam[d])
    return out, definite


def generate_with_global_variance(bands, rhs, gv_mean, kappa, *, max_iter, tol):
    """Maximize Toda and Tokuda's criterion for every dimension (module docstring).

    Parameters
    ----------
    bands, rhs : ndarray of shape (n_dims, u + 1, T) and (n_dims, T)
        ``A`` (scipy's upper band layout) and ``b``, already weighted.
    gv_mean, kappa : ndarray of shape (n_dims,)
        The global-variance mean and ``gv_weight / gv_variance``.
    max_iter : int
        Largest number of Lanczos steps.
    tol : float
        Stop when the multiplier changes by at most ``tol`` (relative) between two
        solutions of the reduced problem, :data:`_CHECK_EVERY` steps apart.

    Returns
    -------
    out : ndarray of shape (n_dims, T)
        The trajectories.
    kept : ndarray of bool of shape (n_dims,)
        The dimensions that keep their plain trajectory ``A^-1 b`` (in ``out``): a
        constant one (it has no direction to grow its variance in), or one whose search
        did not converge (with a warning).
    """
    n_dims, rows, n_frames = bands.shape
    # One factor of every dimension's A (block diagonal in one band), for the plain
    # trajectories and every Lanczos step.
    factor, info = dpbtrf(_stacked(bands))
    if info != 0:
        raise ValueError("The trajectory precision is not positive definite.")
    plain = dpbtrs(factor, rhs.ravel())[0].reshape(n_dims, n_frames)
    out = plain.copy()
    moving = np.std(plain, axis=1) > 1e-10 * np.maximum(1.0, np.abs(plain).max(axis=1))
    if not moving.any():
        return out, ~moving
    if not moving.all():
        # The factor of a block-diagonal matrix is block diagonal: the moving blocks'.
        factor = factor.reshape(rows, n_dims, n_frames)[:, moving].reshape(rows, -1)
    bands, rhs, plain = bands[moving], rhs[moving], plain[moving]
    gv_mean, kappa = gv_mean[moving], kappa[moving]
    growing = plain.var(axis=1) < gv_mean
    lam, converged = _krylov_multiplier(plain, rhs, factor, gv_mean, kappa, growing, max_iter, tol)
    solved, definite = _trajectories_at(bands, rhs, lam)
    failed = ~(converged & definite & np.all(np.isfinite(solved), axis=1))
    if failed.any():
        warnings.warn(
            f"Global-variance generation did not converge in max_iter={max_iter} "
            f"Lanczos steps for {np.count_nonzero(failed)} of {len(lam)} dimensions; "
            f"they keep the plain trajectory.",
            ConvergenceWarning,
            stacklevel=3,
        )
        solved[failed] = plain[failed]
    out[moving] = solved
    kept = ~moving
    kept[moving] = failed
    return out, kept
