"""Sampling trajectories instead of generating their mean (the trajectory Gaussian).

The statistics that :func:`~sklearn_headmotion.mlpg` takes (per-frame means and
variances of the static and dynamic features) define a Gaussian over whole static
trajectories ``c``: its precision is ``A = sum_k W_k' P_k W_k`` and its mean the MLPG
solution ``A^-1 b`` (see ``_mlpg.py``). MLPG returns that mean, which averages away
everything the statistics leave open, such as the direction of a movement whose delta
variance is large but whose delta mean is zero. Sampling from the Gaussian instead
gives takes that move as much as the variances say, each in its own direction:
``c = mean + U^-1 z`` with ``A = U' U`` (banded Cholesky) and ``z`` standard normal,
exact and O(T) per take.
"""

from numbers import Integral, Real

import numpy as np
from scipy.linalg import cholesky_banded, solve_banded
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted

from .._compat import Interval, validate_params
from .._docstrings import Substitution
from ._mlpg import _normal_equations, _solve
from ._random import SAMPLE_SECTIONS, check_n_samples

__all__ = ["TrajectorySamplingMixin", "sample_trajectory"]


@validate_params(
    {
        "means": ["array-like"],
        "variances": ["array-like"],
        "windows": [list, tuple, None],
        "n_samples": [Interval(Integral, 1, None, closed="left")],
        "random_state": ["random_state"],
        "variance_floor": [Interval(Real, 0, None, closed="neither")],
    },
    prefer_skip_nested_validation=True,
)
def sample_trajectory(
    means, variances, windows=None, *, n_samples=1, random_state=None, variance_floor=1e-8
):
    """Draw trajectories from the Gaussian that MLPG's statistics define.

    Parameters
    ----------
    means : array-like of shape (n_frames, (n_windows + 1) * n_dims)
        Means of the static features followed by those of each dynamic window, as for
        :func:`~sklearn_headmotion.mlpg`.
    variances : array-like of the same shape
        Their variances.
    windows : list of array-like, default=None
        Dynamic windows; None for HTS's delta and delta-delta.
    n_samples : int, default=1
        Number of takes.
    random_state : int, RandomState instance or None, default=None
        Seeds the draws: the same seed gives the same takes.
    variance_floor : float, default=1e-8
        Smallest variance used (as in :func:`~sklearn_headmotion.mlpg`).

    Returns
    -------
    ndarray of shape (n_samples, n_frames, n_dims)
        The takes. Their mean over many takes is the MLPG trajectory; their covariance
        the inverse of the trajectory precision ``sum_k W_k' P_k W_k``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import mlpg
    >>> means = np.zeros((200, 3))
    >>> variances = np.column_stack([np.full(200, 100.0), np.full(200, 0.01), np.ones(200)])
    >>> takes = sample_trajectory(means, variances, n_samples=2, random_state=0)
    >>> takes.shape
    (2, 200, 1)
    >>> bool(np.abs(takes[0] - takes[1]).mean() > 0.1)  # each take moves its own way
    True
    """
    bands, rhs, _ = _normal_equations(means, variances, windows, variance_floor)
    rng = check_random_state(random_state)
    n_dims, upper, n_frames = bands.shape[0], bands.shape[1] - 1, bands.shape[2]
    takes = np.empty((n_samples, n_frames, n_dims))
    for d in range(n_dims):
        mean = _solve(bands[d], rhs[d])
        factor = cholesky_banded(bands[d], lower=False, check_finite=False)  # A = U' U
        noise = rng.standard_normal((n_frames, n_samples))
        deviation = solve_banded((0, upper), factor, noise, check_finite=False)
        takes[:, :, d] = mean[None, :] + deviation.T
    return takes


class TrajectorySamplingMixin:
    """``sample`` for estimators whose generation is MLPG over per-frame statistics.

    The class defines ``_trajectory_statistics(X)``, returning for every utterance the
    ``(means, variances)`` that its ``predict`` passes to MLPG; ``sample`` draws takes
    from the trajectory Gaussian they define (:func:`sample_trajectory`) instead of
    returning its mean. Global-variance settings do not apply to takes: a take already
    varies as much as the model's variances say.
    """

    @Substitution(sections=SAMPLE_SECTIONS)
    def sample(self, X, *, n_samples=1, random_state=None):  # noqa: D417 (shared doc)
        """Several takes of head motion for every utterance, drawn instead of averaged.

        The mean of many takes is what ``predict`` returns without global variance.

        {sections}
        """
        check_is_fitted(self)
        n_samples = check_n_samples(n_samples)
        rng = check_random_state(random_state)
        return [
            sample_trajectory(means, variances, n_samples=n_samples, random_state=rng)
            for means, variances in self._trajectory_statistics(X)
        ]
