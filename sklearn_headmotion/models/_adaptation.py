"""Speaker adaptation of the speech-timed model: a prior from many speakers, shrunk to one.

Across speakers little more than loudness predicts when a head moves; within one speaker
more does, and every person has their own amplitude, rhythm and posture. So a
:class:`~sklearn_headmotion.TimedMotionRegressor` fitted on many speakers is a prior, and
a few tens of seconds of one speaker's speech and head pose move it towards that
speaker: every fitted quantity becomes ``w * speaker + (1 - w) * prior`` with
``w = n / (n + prior_seconds)``, ``n`` the seconds of adaptation data (the weight of a
MAP estimate whose prior counts as ``prior_seconds`` of data, as in speech-synthesis
voice adaptation). The takes are then calibrated on the adaptation speech to the shrunk
amplitude and speed.
"""

import copy
from numbers import Real

import numpy as np
from sklearn.base import clone
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted

from .._sequences import validate_fit_sequences
from ._rhythm import rhythm_delay

__all__ = ["MIN_ADAPTATION_SECONDS", "adapt_timed_motion"]

#: Least speech (s) to adapt on: loud frames, within 40 dB of each utterance's peak.
MIN_ADAPTATION_SECONDS = 5.0

#: Frames within this many dB of their utterance's loudest count as speech.
_SPEECH_RANGE_DB = 40.0


def _speech_seconds(X, energy_column, frame_rate):
    """Seconds of frames whose log energy is within 40 dB of their utterance's peak."""
    total = 0
    for x in X:
        level = x[:, energy_column] * (10.0 / np.log(10.0))  # natural log energy -> dB
        total += int(np.sum(level > level.max() - _SPEECH_RANGE_DB))
    return total / frame_rate


def _check_adaptation_data(model, X, y):
    # fit's own checks and trimming, on a throwaway copy (nothing is set on ``model``)
    X, y = validate_fit_sequences(clone(model), X, y)
    for i, (x, seq) in enumerate(zip(X, y)):
        if x.shape[1] != model.n_features_in_:
            raise ValueError(
                f"X[{i}] has {x.shape[1]} features; the model was fitted on "
                f"{model.n_features_in_}: adapt with the features it was trained on."
            )
        if seq.shape[1] != model.n_outputs_:
            raise ValueError(
                f"y[{i}] has {seq.shape[1]} angles; the model predicts {model.n_outputs_}."
            )
    lags = model.rhythm_coef_.shape[1]
    short = [i for i, seq in enumerate(y) if len(seq) < lags + 2]
    if short:
        n = len(y[short[0]])
        raise ValueError(
            f"y[{short[0]}] has {n} frames ({n / model.frame_rate:.2f} s); the model's rhythm "
            f"reads {lags} frames back, so every adaptation utterance needs at least "
            f"{(lags + 2) / model.frame_rate:.2f} s."
        )
    seconds = _speech_seconds(X, model.energy_column, model.frame_rate)
    if seconds < MIN_ADAPTATION_SECONDS:
        raise ValueError(
            f"The adaptation data hold {seconds:.1f} s of speech; at least "
            f"{MIN_ADAPTATION_SECONDS:g} s are needed (20-60 s adapt well)."
        )
    return X, y


def _shrunk_rhythm(prior, speaker, weight):
    """The autoregressions and innovation mixing, shrunk; an unstable angle keeps the prior's."""
    coef = weight * speaker.rhythm_coef_ + (1 - weight) * prior.rhythm_coef_
    for d, a in enumerate(coef):
        if np.any(np.abs(np.roots(np.r_[1.0, -a])) >= 1.0):
            coef[d] = prior.rhythm_coef_[d]
    covariance = weight * speaker.rhythm_mixing_ @ speaker.rhythm_mixing_.T
    covariance += (1 - weight) * prior.rhythm_mixing_ @ prior.rhythm_mixing_.T
    return coef, np.linalg.cholesky(covariance / np.trace(covariance))


def adapt_timed_motion(model, X, y, *, prior_seconds=30.0, random_state=None):
    """A copy of ``model`` moved towards the speaker of ``X`` and ``y``.

    See :meth:`~sklearn_headmotion.TimedMotionRegressor.adapt`.
    """
    check_is_fitted(model, "rhythm_coef_")
    if model.rhythm != "ar" or model.rhythm_coef_ is None:
        raise ValueError(
            "adapt needs a model with rhythm='ar' (the autoregressive rhythm); this one "
            "was fitted with rhythm='smooth': refit it with rhythm='ar'."
        )
    if getattr(model, "amplitude_per_speed_", None) is None:
        raise ValueError(
            "This model has no training amplitude to adapt (its training heads never "
            "moved, or it was fitted by an older version): refit it."
        )
    if isinstance(prior_seconds, bool) or not isinstance(prior_seconds, Real):
        raise ValueError(f"prior_seconds must be a number of seconds, got {prior_seconds!r}.")
    if not np.isfinite(prior_seconds) or prior_seconds < 0:
        raise ValueError(f"prior_seconds must be finite and >= 0, got {prior_seconds!r}.")
    X, y = _check_adaptation_data(model, X, y)
    rng = check_random_state(random_state)
    speaker = clone(model).set_params(random_state=rng.randint(2**31 - 1)).fit(X, y)
    seconds = sum(map(len, y)) / model.frame_rate
    weight = seconds / (seconds + prior_seconds)
    adapted = copy.deepcopy(model)

    def shrink(name):
        value = weight * np.asarray(getattr(speaker, name), dtype=float)
        value = value + (1 - weight) * np.asarray(getattr(model, name), dtype=float)
        setattr(adapted, name, value if value.ndim else float(value))

    for name in (
        "intensity_coef_",
        "intensity_intercept_",
        "contrast_",
        "mean_",
        "posture_std_",
        "training_speed_",
        "amplitude_per_speed_",
    ):
        shrink(name)
    adapted.rhythm_coef_, adapted.rhythm_mixing_ = _shrunk_rhythm(model, speaker, weight)
    adapted.rhythm_delay_ = rhythm_delay(adapted.rhythm_coef_, adapted.rhythm_mixing_)
    intensity = [adapted._intensity(x) for x in X]
    adapted.intensity_mean_ = float(np.mean(np.concatenate(intensity)))
    goal = (adapted.training_speed_, {"leak": adapted.amplitude_per_speed_})
    generation, adapted.speed_scale_ = adapted._calibrate(intensity, goal, rng)
    adapted.leak_ = generation["leak"]
    adapted.seed_ = int(rng.randint(2**31 - 1))
    adapted.adaptation_seconds_ = float(seconds)
    adapted.adaptation_weight_ = float(weight)
    return adapted
