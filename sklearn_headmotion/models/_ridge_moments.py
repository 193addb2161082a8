"""Ridge regression from sums and cross-products, built utterance by utterance.

What ``sklearn.linear_model.Ridge(alpha)`` fits on a stack of frames (an intercept, the
features centred, ``(Fc'Fc + alpha I) w = Fc'tc``) and the mean squared error of such a
fit on other frames both depend on the frames only through a few moments: their count,
sums, ``F'F``, ``F't`` and ``t't``. Collected per utterance and added up per fold, they
let a grouped cross-validation of the penalty run without any matrix of the corpus's
frames (its memory is that of a ``d x d`` matrix per fold).
"""

import numpy as np
from sklearn.model_selection import GroupKFold

__all__ = ["RidgeMoments", "group_folds", "pooled_std"]


class RidgeMoments:
    """The moments of frames ``F`` (n, d) and targets ``t`` (n,) that a ridge fit needs."""

    def __init__(self):
        self.n = 0
        self.sum_f = self.sum_t = self.ff = self.ft = self.tt = 0.0

    def add(self, F, t):
        """Add the frames of one utterance (``F`` of shape (n, d), ``t`` of shape (n,))."""
        F = np.asarray(F, dtype=np.float64)
        t = np.asarray(t, dtype=np.float64)
        self.n += len(t)
        self.sum_f = self.sum_f + F.sum(axis=0)
        self.sum_t += float(t.sum())
        self.ff = self.ff + F.T @ F
        self.ft = self.ft + F.T @ t
        self.tt += float(t @ t)
        return self

    def _combined(self, other, sign):
        out = RidgeMoments()
        out.n = self.n + sign * other.n
        for name in ("sum_f", "sum_t", "ff", "ft", "tt"):
            setattr(out, name, getattr(self, name) + sign * getattr(other, name))
        return out

    def __add__(self, other):
        return self._combined(other, 1)

    def __sub__(self, other):
        return self._combined(other, -1)

    def ridge(self, alpha):
        """Coefficients and intercept of the ridge fit with penalty ``alpha``."""
        mean_f, mean_t = self.sum_f / self.n, self.sum_t / self.n
        gram = self.ff - self.n * np.outer(mean_f, mean_f)
        cross = self.ft - self.n * mean_f * mean_t
        coef = np.linalg.solve(gram + alpha * np.eye(len(gram)), cross)
        return coef, float(mean_t - mean_f @ coef)

    def mean_squared_error(self, coef, intercept):
        """Mean of ``(F coef + intercept - t)**2`` over these frames."""
        total = (
            coef @ self.ff @ coef
            + 2 * intercept * (coef @ self.sum_f)
            - 2 * (coef @ self.ft)
            + self.n * intercept**2
            - 2 * intercept * self.sum_t
            + self.tt
        )
        return float(total / self.n)


def group_folds(lengths, n_folds):
    """The fold of each utterance (of ``lengths`` frames) in ``GroupKFold(n_folds)``.

    The same folds as ``GroupKFold`` makes of the stacked frames grouped by utterance,
    which weighs the folds by frames; with one fold, every utterance is in fold 0.
    """
    fold_of = np.zeros(len(lengths), dtype=np.int64)
    if n_folds < 2:
        return fold_of
    groups = np.repeat(np.arange(len(lengths), dtype=np.int32), lengths)
    frames = np.broadcast_to(0.0, (len(groups), 1))  # no memory: only its length counts
    for fold, (_, test) in enumerate(GroupKFold(n_splits=n_folds).split(frames, groups=groups)):
        fold_of[np.unique(groups[test])] = fold
    return fold_of


def pooled_std(sequences):
    """The standard deviation of every value of ``sequences`` (1-D arrays) pooled."""
    n = sum(len(s) for s in sequences)
    mean = sum(float(np.sum(s)) for s in sequences) / n
    return float(np.sqrt(sum(float(np.sum((s - mean) ** 2)) for s in sequences) / n))
