"""A person's rhythm: an autoregression of each angle's head velocity.

A real head's velocity has its power at 0.8-2.3 Hz (nods and turns that swing and
return), and its angles move together. :class:`~sklearn_headmotion.TimedMotionRegressor`
(``rhythm="ar"``) fits one autoregression per angle to the training velocity
(:func:`fit_velocity_rhythm`), drives it with innovations that the predicted intensity
scales and that are correlated across angles (:func:`rhythm_velocity`, offline and in a
stream), and predicts the speed as far ahead as the filter lags (:func:`rhythm_delay`).
"""

import numpy as np
from scipy.signal import lfilter

__all__ = ["fit_velocity_rhythm", "max_rhythm_order", "rhythm_delay", "rhythm_velocity"]

#: Longest memory (s) of the autoregression of the velocity.
LONGEST_RHYTHM = 0.5


def max_rhythm_order(frame_rate):
    """The largest order tried: :data:`LONGEST_RHYTHM` seconds of frames."""
    return max(1, int(round(LONGEST_RHYTHM * frame_rate)))


def _lagged(v, order):
    """Rows ``v[t-1] .. v[t-order]`` and targets ``v[t]`` of one utterance's velocity."""
    return np.column_stack([v[order - k - 1 : len(v) - k - 1] for k in range(order)]), v[order:]


def fit_velocity_rhythm(y, max_order):
    """An autoregression of each angle's velocity, its order chosen by BIC.

    The velocity is the frame difference. For each angle the coefficients of orders 1
    .. ``max_order`` are fitted by least squares on the same frames of every utterance
    (from its ``max_order``-th velocity on, each utterance's own lags only; one Gram
    matrix serves every order), and the order with the lowest Bayesian information
    criterion among the stable ones (every root of the polynomial inside the unit
    circle) is kept. The residuals' covariance couples the angles.

    Parameters
    ----------
    y : list of ndarray of shape (n_frames_i, n_angles)
        Training motion.
    max_order : int
        Largest order tried.

    Returns
    -------
    coef : ndarray of shape (n_angles, max_order)
        ``v[t] = sum_k coef[:, k] * v[t - 1 - k] + innovation``; zeros past each order.
    mixing : ndarray of shape (n_angles, n_angles)
        Lower Cholesky factor of the innovations' covariance, scaled to unit trace.
    """
    velocities = [np.diff(seq, axis=0) for seq in y]
    usable = [v for v in velocities if len(v) > max_order]
    if not usable:
        raise ValueError(
            f"The rhythm needs utterances longer than {max_order + 1} frames; the longest "
            f"has {max(len(v) for v in velocities) + 1}."
        )
    n_angles = y[0].shape[1]
    coef = np.zeros((n_angles, max_order))
    # The least squares from each angle's moments, summed utterance by utterance: no
    # matrix of lagged velocities of the whole corpus is built.
    moments = [_lag_moments([v[:, d] for v in usable], max_order) for d in range(n_angles)]
    for d, (gram, moment, energy, n) in enumerate(moments):
        best = None
        for order in range(1, max_order + 1):
            try:
                a = np.linalg.solve(gram[:order, :order], moment[:order])
            except np.linalg.LinAlgError:
                continue  # a still angle: its lags are all zero
            variance = max(
                (energy - 2 * a @ moment[:order] + a @ gram[:order, :order] @ a) / n, 1e-24
            )
            stable = np.all(np.abs(np.roots(np.r_[1.0, -a])) < 1.0)
            bic = n * np.log(variance) + order * np.log(n)
            if stable and (best is None or bic < best[0]):
                best = (bic, a)
        if best is not None:
            coef[d, : len(best[1])] = best[1]
    covariance = _residual_covariance(usable, coef) + 1e-12 * np.eye(n_angles)
    mixing = np.linalg.cholesky(covariance / np.trace(covariance))
    return coef, mixing


def _lag_moments(velocities, order):
    """``rows'rows``, ``rows'targets``, ``targets'targets`` and the count, over utterances."""
    gram, moment, energy, n = np.zeros((order, order)), np.zeros(order), 0.0, 0
    for v in velocities:
        rows, targets = _lagged(v, order)
        gram += rows.T @ rows
        moment += rows.T @ targets
        energy += float(targets @ targets)
        n += len(targets)
    return gram, moment, energy, n


def _residual_covariance(velocities, coef):
    """The covariance of the angles' one-step residuals (as ``np.cov``), in two passes."""
    order = coef.shape[1]

    def residuals(v):
        columns = []
        for d in range(len(coef)):
            rows, targets = _lagged(v[:, d], order)
            columns.append(targets - rows @ coef[d])
        return np.column_stack(columns)

    n = sum(len(v) - order for v in velocities)
    mean = sum(residuals(v).sum(axis=0) for v in velocities) / n
    scatter = np.zeros((len(coef), len(coef)))
    for v in velocities:
        centred = residuals(v) - mean
        scatter += centred.T @ centred
    return scatter / (n - 1)


def rhythm_delay(coef, mixing, n_frames=400):
    """Frames by which an autoregression's variance follows its innovations' scale.

    The centroid of the squared impulse response of each angle's filter, averaged over
    angles weighted by their innovations' variance, rounded.

    Parameters
    ----------
    coef : ndarray of shape (n_angles, n_lags)
        As :func:`fit_velocity_rhythm` returns.
    mixing : ndarray of shape (n_angles, n_angles)
        Its innovations' Cholesky factor.
    n_frames : int, default=400
        Length of the impulse responses.

    Returns
    -------
    int
    """
    impulse = np.zeros(n_frames)
    impulse[0] = 1.0
    weights = np.sum(mixing**2, axis=1)
    centroids = []
    for a in coef:
        energy = lfilter([1.0], np.r_[1.0, -a], impulse) ** 2
        centroids.append(np.sum(np.arange(n_frames) * energy) / np.sum(energy))
    return int(round(np.average(centroids, weights=weights)))


def rhythm_velocity(model, noise, gain, state=None):
    """The autoregressive velocity of ``rhythm="ar"`` for innovations ``noise``.

    Parameters
    ----------
    model : TimedMotionRegressor
        Fitted, with ``rhythm="ar"``.
    noise : ndarray of shape (n_frames, n_outputs)
        Standard normal draws, one row per frame.
    gain : ndarray of shape (n_frames,)
        The intensity over its mean: scales each frame's innovation.
    state : list of ndarray, default=None
        The filters' state after the previous frames (a stream's); None starts at rest.

    Returns
    -------
    velocity : ndarray of shape (n_frames, n_outputs)
    state : list of ndarray
        The filters' state after the last frame.
    """
    innovations = (noise @ model.rhythm_mixing_.T) * gain[:, None]
    n_lags = model.rhythm_coef_.shape[1]
    state = [np.zeros(n_lags) for _ in range(model.n_outputs_)] if state is None else state
    velocity = np.empty_like(innovations)
    for d in range(model.n_outputs_):
        velocity[:, d], state[d] = lfilter(
            [1.0], np.r_[1.0, -model.rhythm_coef_[d]], innovations[:, d], zi=state[d]
        )
    return velocity, state
