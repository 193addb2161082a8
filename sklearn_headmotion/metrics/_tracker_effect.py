"""What the video tracker does to head motion, and pose files as it would have measured them.

Real people's figures (the reference population) and a generator's videos are measured
through the package's video tracker, which adds jitter, misreads some expressions as
pose and scales each angle a little; a pose file (a built-in model's output, a user's
file) is not. To put a pose file on the same footing, :func:`as_tracked` applies the
tracker's measured effect: each angle scaled by the tracker's gain and a noise added
whose size and frame-to-frame correlation are those the tracker showed. The effect is
measured on face videos whose head angles are known another way (a 3D morphable-model
fit, frame by frame) by :func:`fit_tracker_effect`; ``scripts/build_tracker_effect.py``
fits the one shipped with the package, and its residual includes that fit's own error,
so the noise is an upper bound of the tracker's.
"""

import json
from importlib import resources
from numbers import Real

import numpy as np
from sklearn.utils import Bunch, check_random_state

from .._compat import Interval, validate_params
from .._sequences import check_sequences

__all__ = ["as_tracked", "figures_through_tracker", "fit_tracker_effect", "tracker_effect"]


def _centred_pairs(tracked, reference):
    """Each clip's tracked and reference angles, trimmed to one length, centred, finite."""
    pairs = []
    for i, (t, r) in enumerate(zip(tracked, reference)):
        n = min(len(t), len(r))
        t, r = np.asarray(t, dtype=np.float64)[:n], np.asarray(r, dtype=np.float64)[:n]
        keep = np.isfinite(t).all(axis=1) & np.isfinite(r).all(axis=1)
        if keep.sum() < 3:
            raise ValueError(f"clip {i} has {int(keep.sum())} frames with both poses: too few.")
        t, r = t[keep], r[keep]
        pairs.append((t - t.mean(axis=0), r - r.mean(axis=0)))
    return pairs


@validate_params(
    {
        "tracked": ["array-like"],
        "reference": ["array-like"],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "source": [str, None],
    },
    prefer_skip_nested_validation=True,
)
def fit_tracker_effect(tracked, reference, *, frame_rate, source=None):
    """Measure the tracker's effect: its angles against angles known another way.

    Per angle, over every clip (each centred on its mean): the gain of the tracked
    angle on the reference one (least squares), and the standard deviation and
    lag-one autocorrelation of what is left (the tracker's noise, with the reference's
    own error in it).

    Parameters
    ----------
    tracked : list of array-like of shape (n_frames_i, 3)
        The tracker's angles of each clip, degrees.
    reference : list of array-like of shape (n_frames_i, 3)
        The same clips' angles known another way, frame by frame.
    frame_rate : float
        Frames per second of both.
    source : str, default=None
        What the clips are.

    Returns
    -------
    Bunch
        ``gain``, ``noise_std`` (degrees) and ``noise_correlation`` (from one frame to
        the next), each of shape (3,); ``frame_rate``, ``n_clips``, ``source``.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> truth = [np.cumsum(rng.normal(size=(200, 3)), axis=0) for _ in range(4)]
    >>> seen = [1.2 * t + rng.normal(scale=0.5, size=t.shape) for t in truth]
    >>> effect = fit_tracker_effect(seen, truth, frame_rate=25)
    >>> np.round(effect.gain, 1).tolist()
    [1.2, 1.2, 1.2]
    """
    tracked = check_sequences(tracked, input_name="tracked")
    reference = check_sequences(reference, input_name="reference")
    if len(tracked) != len(reference):
        raise ValueError(f"{len(tracked)} tracked clips but {len(reference)} reference clips.")
    pairs = _centred_pairs(tracked, reference)
    t = np.concatenate([p[0] for p in pairs])
    r = np.concatenate([p[1] for p in pairs])
    gain = (t * r).sum(axis=0) / np.maximum((r * r).sum(axis=0), 1e-12)
    residuals = [a - gain * b for a, b in pairs]
    variance = np.concatenate(residuals).var(axis=0)
    lagged = sum((e[1:] * e[:-1]).sum(axis=0) for e in residuals)
    squares = sum((e[:-1] ** 2).sum(axis=0) for e in residuals)
    return Bunch(
        gain=gain,
        noise_std=np.sqrt(variance),
        noise_correlation=np.clip(lagged / np.maximum(squares, 1e-12), 0.0, 0.99),
        frame_rate=float(frame_rate),
        n_clips=len(pairs),
        source=source or f"{len(pairs)} clips",
    )


#: The truth-free figures that need no speech, whose change through the tracker is measured.
MEASURED_FIGURES = ("amplitude", "mean_frequency", "stillness", "spectrum_distance",
                    "speed_distance")  # fmt: skip


def figures_through_tracker(tracked, reference, *, frame_rate, population=None):
    """Each figure of clips through the tracker, from their reference angles, and the ratio.

    Parameters
    ----------
    tracked, reference : list of array-like of shape (n_frames_i, 3)
        The same clips' tracked and reference angles (degrees).
    frame_rate : float
        Frames per second of both.
    population : Bunch, default=None
        The reference population the distances are to (None: the shipped one).

    Returns
    -------
    dict
        Figure -> ``{"tracked", "reference", "ratio"}`` for :data:`MEASURED_FIGURES`.
    """
    from ._truth_free import clip_statistics, reference_population, truth_free_figures

    population = reference_population() if population is None else population
    pairs = _centred_pairs(
        check_sequences(tracked, input_name="tracked"),
        check_sequences(reference, input_name="reference"),
    )
    measured = {}
    for side, clips in (("tracked", [p[0] for p in pairs]), ("reference", [p[1] for p in pairs])):
        statistics = clip_statistics(
            clips, None, frame_rate=frame_rate, speed_edges=population.speed_edges
        )
        figures = truth_free_figures(statistics, np.ones((1, len(clips))), population)
        measured[side] = {f: float(figures[f][0]) for f in MEASURED_FIGURES}
    return {
        f: {
            "tracked": measured["tracked"][f],
            "reference": measured["reference"][f],
            "ratio": measured["tracked"][f] / measured["reference"][f]
            if measured["reference"][f]
            else float("nan"),
        }
        for f in MEASURED_FIGURES
    }


@validate_params({}, prefer_skip_nested_validation=True)
def tracker_effect():
    """The video tracker's effect shipped with the package (:func:`fit_tracker_effect`'s).

    Returns
    -------
    Bunch
        As :func:`fit_tracker_effect` returns it, and ``figures``: each truth-free
        figure of the measuring clips through the tracker over the same from their
        reference angles.

    Examples
    --------
    >>> effect = tracker_effect()
    >>> effect.gain.shape
    (3,)
    """
    text = resources.files("sklearn_headmotion.metrics").joinpath("data/tracker_effect.json")
    stored = json.loads(text.read_text())
    for key in ("gain", "noise_std", "noise_correlation"):
        stored[key] = np.asarray(stored[key], dtype=np.float64)
    return Bunch(**stored)


@validate_params(
    {
        "y": ["array-like"],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "effect": [Bunch, None],
        "random_state": ["random_state"],
    },
    prefer_skip_nested_validation=True,
)
def as_tracked(y, *, frame_rate, effect=None, random_state=0):
    """Head motion as the video tracker would have measured it.

    Each clip's angles are scaled about their mean by the tracker's gain, and a
    first-order autoregressive noise with the tracker's standard deviation and
    frame-to-frame correlation (carried over to ``frame_rate`` by its time constant)
    is added: what a pose file needs to be compared on equal terms with motion
    measured from video, as the reference population's was.

    Parameters
    ----------
    y : list of array-like of shape (n_frames_i, 3)
        Head motion in degrees, one clip each.
    frame_rate : float
        Frames per second.
    effect : Bunch, default=None
        :func:`fit_tracker_effect`'s; None: the one shipped (:func:`tracker_effect`).
    random_state : int, RandomState instance or None, default=0
        Seeds the noise.

    Returns
    -------
    list of ndarray of shape (n_frames_i, 3)
        Each clip's angles as the tracker would have given them, degrees.

    Examples
    --------
    >>> import numpy as np
    >>> still = [np.zeros((250, 3))]
    >>> bool(as_tracked(still, frame_rate=25)[0].std() > 0.1)
    True
    """
    y = check_sequences(y, input_name="y")
    effect = tracker_effect() if effect is None else effect
    rng = check_random_state(random_state)
    # The same correlation time at any rate: phi ** (1 frame at the fitted rate).
    phi = np.asarray(effect.noise_correlation) ** (float(effect.frame_rate) / frame_rate)
    innovation = np.asarray(effect.noise_std) * np.sqrt(1.0 - phi**2)
    out = []
    for clip in y:
        clip = np.asarray(clip, dtype=np.float64)
        noise = np.empty_like(clip)
        state = rng.normal(size=clip.shape[1]) * np.asarray(effect.noise_std)
        shocks = rng.normal(size=clip.shape) * innovation
        for i in range(len(clip)):
            state = phi * state + shocks[i] if i else state
            noise[i] = state
        mean = clip.mean(axis=0)
        out.append(mean + np.asarray(effect.gain) * (clip - mean) + noise)
    return out
