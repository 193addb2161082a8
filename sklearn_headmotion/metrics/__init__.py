"""Evaluation of predicted head motion.

Three questions, each with metrics that take collections (one sequence per utterance)
and a scorer for ``scoring=``:

- does the motion follow this speech more than chance: :func:`synchrony_above_chance`,
  :func:`global_canonical_correlation`, :func:`angle_correlation` (and the paper's
  per-utterance :func:`canonical_correlation`, with :func:`cca_chance_level`);
- does it move like a person: :func:`amplitude_ratio`,
  :func:`speed_histogram_distance`, :func:`acceleration_histogram_distance`,
  :func:`jerk_ratio`, and with a person's rhythm: :func:`velocity_spectrum_distance`,
  :func:`angle_coupling_distance` (floors: :func:`split_half_distance`);
- does it move when the speech says so (timing, apart from direction):
  :func:`speed_synchrony`, :func:`beat_alignment` (with :func:`speech_onsets`),
  :func:`speech_motion_lag`, and for sampled takes :func:`motion_diversity`;
- without any true motion, scored on its own speech (a generator's videos): its speech
  coupling above chance :func:`speech_coupling`, :func:`motion_amplitude`,
  :func:`stillness`, :func:`velocity_mean_frequency`, and beside real people
  (:func:`reference_population`, its range :func:`real_range`, a system's place in it
  :func:`range_verdict`) the distances of :func:`truth_free_figures`, and a pose
  file as the video tracker would have measured it (:func:`as_tracked`);
- is a difference real: :func:`bootstrap_interval`.

The paper's MSE is :func:`sequence_mse`; class recognition :func:`recognition_rate`.
Pairs whose lengths differ by at most two frames are trimmed to the shorter one.
"""

import numpy as np
from sklearn.metrics import make_scorer

from .._compat import HasMethods, validate_params
from ._bootstrap import bootstrap_interval
from ._naturalness import (
    acceleration_histogram_distance,
    amplitude_ratio,
    jerk_ratio,
    speed_histogram_distance,
)
from ._rhythm import angle_coupling_distance, split_half_distance, velocity_spectrum_distance
from ._sequence_metrics import (
    canonical_correlation,
    cca_scorer,
    cross_val_predict,
    mse_scorer,
    recognition_rate,
    sequence_mse,
    standardized_mse_scorer,
)
from ._synchrony import (
    angle_correlation,
    cca_chance_level,
    global_canonical_correlation,
    synchrony_above_chance,
)
from ._timing import (
    beat_alignment,
    head_speed,
    motion_diversity,
    speech_motion_lag,
    speech_onsets,
    speed_synchrony,
)
from ._tracker_effect import as_tracked, fit_tracker_effect, tracker_effect
from ._truth_free import (
    motion_amplitude,
    range_verdict,
    real_range,
    reference_population,
    speech_coupling,
    stillness,
    truth_free_figures,
    velocity_mean_frequency,
)


def _log_ratio_error(ratio_metric):
    """|log ratio|: 0 at the truth's value, as large for half as for twice."""

    def error(y_true, y_pred):
        return float(abs(np.log(max(ratio_metric(y_true, y_pred), 1e-12))))

    error.__name__ = f"{ratio_metric.__name__}_log_error"
    return error


#: Scorer: mean chance-corrected canonical correlation (greater is better).
synchrony_scorer = make_scorer(synchrony_above_chance)
#: Scorer: mean chance-corrected correlation of head speeds at 100 frames/s (greater is
#: better): timing, whatever the direction.
speed_synchrony_scorer = make_scorer(speed_synchrony)
#: Scorer: global CCA over pooled frames (greater is better).
global_cca_scorer = make_scorer(global_canonical_correlation)
#: Scorer: negated ``|log amplitude_ratio|`` (0 is the truth's amplitude).
amplitude_scorer = make_scorer(_log_ratio_error(amplitude_ratio), greater_is_better=False)
#: Scorer: negated speed-histogram distance (0 is the truth's distribution).
speed_distance_scorer = make_scorer(speed_histogram_distance, greater_is_better=False)
#: Scorer: negated acceleration-histogram distance.
acceleration_distance_scorer = make_scorer(
    acceleration_histogram_distance, greater_is_better=False
)
#: Scorer: negated velocity-spectrum distance at 100 frames/s (0 is the truth's rhythm).
velocity_spectrum_scorer = make_scorer(velocity_spectrum_distance, greater_is_better=False)
#: Scorer: negated angle-coupling distance (0 is the truth's coupling of the angles).
angle_coupling_scorer = make_scorer(angle_coupling_distance, greater_is_better=False)
#: Scorer: negated ``|log jerk_ratio|``.
jerk_scorer = make_scorer(_log_ratio_error(jerk_ratio), greater_is_better=False)


@validate_params(
    {"estimator": [HasMethods(["predict"])], "X": ["array-like"], "y": ["array-like"]},
    prefer_skip_nested_validation=True,
)
def recognition_scorer(estimator, X, y):
    """Score by Cohen's kappa the classes a fitted trajectory-HMM model recognizes.

    A scorer for ``scoring=`` (greater is better): the classes recognized from ``X``
    (``estimator.recognize``) against those the model's own labeller gives the true
    motion ``y`` (``estimator.motion_labels``), frames pooled. ``estimator`` may be a
    :class:`~sklearn_headmotion.TrajectoryHMMRegressor` or a pipeline ending in one.

    Parameters
    ----------
    estimator : fitted TrajectoryHMMRegressor or Pipeline
        The model.
    X : list of array-like
        Inputs of the estimator (features, or audio for a pipeline).
    y : list of array-like of shape (n_frames_i, n_angles)
        True head motion.

    Returns
    -------
    float
        Kappa (see :func:`recognition_rate`).

    Examples
    --------
    >>> from sklearn_headmotion import make_talking_head_corpus as make_corpus
    >>> corpus = make_corpus(n_utterances=6, n_speakers=3, duration=(2, 3), random_state=0)
    >>> from sklearn_headmotion import (
    ...     Resampler, TrajectoryHMMRegressor, make_features, recognition_scorer
    ... )
    >>> X = make_features(sr=corpus.sr).fit_transform(corpus.audio)  # doctest: +SKIP
    >>> to_100 = Resampler(source_rate=corpus.frame_rate, target_rate=100)
    >>> y = to_100.fit_transform(corpus.head)  # doctest: +SKIP
    >>> model = TrajectoryHMMRegressor(random_state=0).fit(X, y)  # doctest: +SKIP
    >>> recognition_scorer(model, X, y)  # doctest: +SKIP
    """
    model, inputs = estimator, X
    if hasattr(estimator, "steps"):
        model = estimator.steps[-1][1]
        for _, step in estimator.steps[:-1]:
            inputs = step.transform(inputs)
    return recognition_rate(model.motion_labels(y), model.recognize(inputs), score="kappa")


__all__ = [
    "speed_synchrony_scorer",
    "speed_synchrony",
    "speech_coupling",
    "motion_amplitude",
    "stillness",
    "velocity_mean_frequency",
    "range_verdict",
    "as_tracked",
    "fit_tracker_effect",
    "tracker_effect",
    "real_range",
    "reference_population",
    "truth_free_figures",
    "speech_onsets",
    "speech_motion_lag",
    "motion_diversity",
    "head_speed",
    "beat_alignment",
    "acceleration_distance_scorer",
    "acceleration_histogram_distance",
    "amplitude_ratio",
    "amplitude_scorer",
    "angle_correlation",
    "angle_coupling_distance",
    "angle_coupling_scorer",
    "bootstrap_interval",
    "canonical_correlation",
    "cca_chance_level",
    "cca_scorer",
    "cross_val_predict",
    "global_canonical_correlation",
    "global_cca_scorer",
    "jerk_ratio",
    "jerk_scorer",
    "mse_scorer",
    "standardized_mse_scorer",
    "recognition_rate",
    "recognition_scorer",
    "sequence_mse",
    "speed_distance_scorer",
    "speed_histogram_distance",
    "split_half_distance",
    "synchrony_above_chance",
    "synchrony_scorer",
    "velocity_spectrum_distance",
    "velocity_spectrum_scorer",
]
