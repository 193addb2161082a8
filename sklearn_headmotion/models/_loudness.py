"""The voice's loudness as the timing models read it: one place for the rule and the model.

:func:`loudness` (the standardized, smoothed log energy of an utterance, read some time
ahead) and the checks of the energy column, shared by
:class:`~sklearn_headmotion.EnergyTimedRegressor`,
:class:`~sklearn_headmotion.TimedMotionRegressor` and the stream's generators.
"""

from numbers import Integral, Real

import numpy as np
from scipy.ndimage import gaussian_filter1d

from .._compat import Interval, validate_params

__all__ = ["PAPER_ENERGY_COLUMN", "PAPER_F0_COLUMN", "loudness", "pause_indicator"]

#: Column of the log energy in :func:`~sklearn_headmotion.make_features` output.
PAPER_ENERGY_COLUMN = 12
#: Column of the log F0 (unvoiced frames interpolated) in that output.
PAPER_F0_COLUMN = 13

#: Loudness beyond this many standard deviations of its utterance is clipped, so one
#: click cannot make the head jump.
_LOUDNESS_CLIP = 3.0


@validate_params(
    {
        "x": ["array-like"],
        "column": [Integral],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "smoothing": [Interval(Real, 0, None, closed="left")],
        "lead": [Interval(Real, None, None, closed="neither")],
    },
    prefer_skip_nested_validation=True,
)
def loudness(x, *, column, frame_rate, smoothing=0.05, lead=0.0):
    """Standardized, smoothed log energy of one utterance, read ``lead`` seconds ahead.

    Standardized per utterance (zero mean, unit variance), so a recording's level or
    microphone gain does not matter; clipped at +-3; a silent or constant utterance
    gives zeros.

    Parameters
    ----------
    x : ndarray of shape (n_frames, n_features)
        Audio features of one utterance.
    column : int
        Column of the log energy.
    frame_rate : float
        Frames per second.
    smoothing : float, default=0.05
        Standard deviation (s) of the Gaussian smoothing the energy.
    lead : float, default=0.0
        Seconds ahead: frame ``t`` gets the loudness of frame ``t + lead * frame_rate``
        (the last frame's beyond the end).

    Returns
    -------
    loudness : ndarray of shape (n_frames,)
        The standardized loudness of each frame.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.array([[0.0], [1.0], [0.0], [1.0]])
    >>> loudness(x, column=0, frame_rate=100.0, smoothing=0).tolist()
    [-1.0, 1.0, -1.0, 1.0]
    """
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 2 or not -x.shape[1] <= column < x.shape[1]:
        raise ValueError(
            f"x must be one utterance's features (n_frames, n_features) with column "
            f"{column}; got shape {x.shape}."
        )
    energy = x[:, column]
    if smoothing > 0:
        energy = gaussian_filter1d(energy, smoothing * frame_rate, mode="nearest")
    spread = energy.std()
    if spread <= 1e-9 * max(1.0, abs(energy.mean())):
        return np.zeros(len(x))
    z = np.clip((energy - energy.mean()) / spread, -_LOUDNESS_CLIP, _LOUDNESS_CLIP)
    shift = int(round(lead * frame_rate))
    index = np.clip(np.arange(len(x)) + shift, 0, len(x) - 1)
    return z[index]


def _standardized_change(z):
    """``|dz/dt|`` per frame, standardized over the utterance."""
    change = np.abs(np.gradient(z)) if len(z) > 1 else np.zeros(len(z))
    return (change - change.mean()) / max(change.std(), 1e-9)


def _check_energy_column(estimator, n_features):
    if not -n_features <= estimator.energy_column < n_features:
        raise ValueError(
            f"energy_column={estimator.energy_column} is not a column of X, which has "
            f"{n_features} features; give the column of the log energy "
            f"({PAPER_ENERGY_COLUMN} for make_features output)."
        )


#: Time constant (s) of the pause indicator's causal smoothing.
PAUSE_SMOOTHING = 0.1


def pause_window(frame_rate):
    """Frames of the pause indicator's causal kernel (the frame itself and those before)."""
    return max(int(round(4 * PAUSE_SMOOTHING * frame_rate)), 1)


def pause_indicator(z, frame_rate):
    """How quiet the voice has just been: a causal, smoothed indicator of pauses.

    ``z < -1`` (the loudness more than a standard deviation below its mean), averaged
    over the frame and the :func:`pause_window` frames before it with exponentially
    decaying weights (time constant :data:`PAUSE_SMOOTHING`); before the first frame
    the first frame's value is repeated. Causal, so a stream computes it as offline
    from the frames heard.

    Parameters
    ----------
    z : ndarray of shape (n_frames,)
        Standardized loudness (:func:`loudness`).
    frame_rate : float
        Frames per second.

    Returns
    -------
    ndarray of shape (n_frames,)
        In [0, 1].
    """
    quiet = (np.asarray(z) < -1.0).astype(float)
    if len(quiet) == 0:
        return quiet
    k = pause_window(frame_rate)
    weights = np.exp(-np.arange(k) / (PAUSE_SMOOTHING * frame_rate))
    padded = np.concatenate([np.full(k - 1, quiet[0]), quiet])
    return np.convolve(padded, weights / weights.sum(), mode="valid")
