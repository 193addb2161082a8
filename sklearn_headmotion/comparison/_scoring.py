"""Every figure of the comparison for one system, with its bootstrap interval."""

import functools
import warnings

import numpy as np
from sklearn.exceptions import UndefinedMetricWarning

from .._compat import validate_params
from ..metrics import (
    acceleration_histogram_distance,
    amplitude_ratio,
    angle_correlation,
    angle_coupling_distance,
    beat_alignment,
    canonical_correlation,
    global_canonical_correlation,
    jerk_ratio,
    sequence_mse,
    speech_motion_lag,
    speed_histogram_distance,
    speed_synchrony,
    split_half_distance,
    synchrony_above_chance,
    velocity_spectrum_distance,
)
from ..metrics._bootstrap import percentile_interval, resampled_mean, resampled_metric
from ..systems import FRAME_RATE, GLOBAL_VARIANCE_TWINS, SYSTEMS


def oracle_name(name):
    """The name of a system's condition with the true classes of the test sentences."""
    return f"{name}:true-labels"


#: The rows of the built-in model of real speech, and their labels.
BUILTIN_ROWS = {
    "builtin-natural": "built-in natural (as shipped)",
    "builtin-natural-adapted": "built-in natural (adapted)",
}


@validate_params({"name": [str]}, prefer_skip_nested_validation=True)
def system_label(name):
    """The label of a compared system (or of its true-label condition) in reports.

    Parameters
    ----------
    name : str
        A name of :data:`~sklearn_headmotion.SYSTEMS`, ``<name>:true-labels``, a
        built-in row (``"builtin-natural"``, ``"builtin-natural-adapted"``) or the name
        of scored predictions (its own label).

    Returns
    -------
    str
        E.g. ``"graf4 (true labels)"`` for ``"hmm-graf4:true-labels"``.

    Examples
    --------
    >>> from sklearn_headmotion.comparison import system_label
    >>> system_label("hmm-graf4")
    'graf4'
    """
    if name.endswith(":true-labels") and name.rsplit(":", 1)[0] in SYSTEMS:
        return f"{SYSTEMS[name.rsplit(':', 1)[0]]} (true labels)"
    return SYSTEMS.get(name) or BUILTIN_ROWS.get(name) or name


#: Systems every other one is compared with, paired, utterance by utterance.
REFERENCES = ("mean-pose", "random-smooth", "energy-timed")

#: Rows also paired with another row than the references: the adapted built-in model
#: with the built-in model as shipped (what adaptation changed), a system generating
#: with global variance with the same model without it (what global variance changed).
PAIRED_WITH = {"builtin-natural-adapted": "builtin-natural", **GLOBAL_VARIANCE_TWINS}

#: Figures compared with the references, and whether greater is better.
COMPARED_FIGURES = {
    "speed_synchrony": True,
    "synchrony": True,
    "mse_standardised": False,
    "speed_distance": False,
}


def _metrics(scale):
    """Figure name -> metric(y_true, y_pred): the figures reported for every system."""
    return {
        "mse_deg2": sequence_mse,
        "mse_standardised": functools.partial(sequence_mse, scale=scale),
        "speed_synchrony": functools.partial(speed_synchrony, frame_rate=FRAME_RATE),
        "cca": functools.partial(canonical_correlation, zero_variance=0.0),
        "synchrony": synchrony_above_chance,
        "global_cca": global_canonical_correlation,
        "amplitude": amplitude_ratio,
        "speed_distance": speed_histogram_distance,
        "acceleration_distance": acceleration_histogram_distance,
        "jerk": jerk_ratio,
        "spectrum_distance": functools.partial(velocity_spectrum_distance, frame_rate=FRAME_RATE),
        "coupling_distance": functools.partial(angle_coupling_distance, frame_rate=FRAME_RATE),
    }


def rhythm_floors(y_test, *, random_state):
    """The truth's own split-half rhythm figures: the floors of the rhythm distances.

    Parameters
    ----------
    y_test : list of ndarray
        True test trajectories at 100 frames/s.
    random_state : int
        Seeds the halvings.

    Returns
    -------
    dict
        ``spectrum_distance_truth`` and ``coupling_distance_truth``.
    """
    return {
        f"{figure}_truth": split_half_distance(
            y_test, metric=metric, frame_rate=FRAME_RATE, random_state=random_state
        )
        for figure, metric in (
            ("spectrum_distance", "velocity_spectrum_distance"),
            ("coupling_distance", "angle_coupling_distance"),
        )
    }


def _constant_utterances(pred):
    return sum(bool(np.all(np.ptp(p, axis=0) == 0)) for p in pred)


def resampled_figures(y_test, pred, *, scale, indices, per_utterance=None):
    """Every figure of one system on all test utterances and on each bootstrap resample.

    Computed once per system (a task of its own in the comparison), then paired with
    every reference's in :func:`score_system`: the resamples ``indices`` are the same
    for all systems.

    Parameters
    ----------
    y_test : list of ndarray
        True test trajectories.
    pred : list of ndarray
        The system's predictions of them.
    scale : ndarray of shape (n_angles,)
        Training standard deviation per angle (for the standardized MSE).
    indices : ndarray of shape (n_resamples, n_utterances)
        The utterances of every resample
        (:func:`~sklearn_headmotion.metrics._bootstrap.resampling_indices`).
    per_utterance : dict, default=None
        :func:`per_utterance_figures` of the same prediction, already computed: those
        figures are resampled from them instead of being computed again.

    Returns
    -------
    dict
        Figure name -> ``(estimate, resampled values)``.
    """
    per_utterance = per_utterance or {}
    with warnings.catch_warnings():
        # Constant predictions (the mean pose) are counted and reported, not warned.
        warnings.simplefilter("ignore", UndefinedMetricWarning)
        return {
            name: resampled_mean(per_utterance[name], indices)
            if name in per_utterance
            else resampled_metric(metric, y_test, pred, indices)
            for name, metric in _metrics(scale).items()
        }


#: The figures of the per-utterance table, each computed utterance by utterance.
PER_UTTERANCE_FIGURES = ("speed_synchrony", "synchrony", "cca", "mse_standardised")


def per_utterance_figures(y_test, pred, *, scale):
    """The main figures of every utterance: figure name -> array (one per utterance).

    Speed synchrony's chance level of each utterance comes from the other scored
    utterances, as in the table; a constant prediction's CCA is 0.
    """
    metrics = _metrics(scale)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UndefinedMetricWarning)
        return {
            name: np.asarray(metrics[name](y_test, pred, average=False), dtype=float)
            for name in PER_UTTERANCE_FIGURES
        }


def score_system(y_test, pred, figures, references):
    """All figures of one system, each with its interval and its paired differences.

    Parameters
    ----------
    y_test, pred : list of ndarray
        The true test trajectories and the system's predictions of them, as
        :func:`resampled_figures` took them.
    figures : dict
        The system's :func:`resampled_figures`.
    references : dict
        Reference name -> its :func:`resampled_figures` (on the same resamples).

    Returns
    -------
    dict
        ``<figure>`` (estimate), ``<figure>_ci`` ([low, high]), ``pitch_r``, ``yaw_r``,
        ``roll_r``, ``cca_undefined_utterances`` and ``differences`` (reference ->
        figure -> [difference, low, high]).
    """
    row = {}
    for name, (estimate, resampled) in figures.items():
        row[name], row[f"{name}_ci"] = estimate, list(percentile_interval(resampled))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UndefinedMetricWarning)
        for angle, r in zip(("pitch_r", "yaw_r", "roll_r"), angle_correlation(y_test, pred)):
            row[angle] = float(r)
    row["differences"] = {}
    for ref_name, reference in references.items():
        row["differences"][ref_name] = {}
        for name in COMPARED_FIGURES:
            (estimate, resampled), (ref_estimate, ref_resampled) = figures[name], reference[name]
            row["differences"][ref_name][name] = [
                float(estimate - ref_estimate),
                *percentile_interval(resampled - ref_resampled),
            ]
    row["cca_undefined_utterances"] = _constant_utterances(pred)
    if row["cca_undefined_utterances"] == len(pred):
        row["cca"], row["cca_ci"] = None, None
    return row


def beyond_noise(row, reference, figure):
    """+1 (better than the reference beyond noise), -1 (worse) or 0 (within noise)."""
    difference = row["differences"].get(reference, {}).get(figure)
    if difference is None:
        return 0
    _, low, high = difference
    sign = 1 if COMPARED_FIGURES[figure] else -1
    if low > 0:
        return sign
    if high < 0:
        return -sign
    return 0


def timing_figures(pred, onsets, energy):
    """Beat alignment with the speech's onsets and the speed-energy peak lag of a motion.

    Parameters
    ----------
    pred : list of ndarray
        Head motion at 100 frames/s, one per test utterance.
    onsets : list of ndarray
        Speech onset times (s) of the test utterances.
    energy : list of ndarray
        Their log energy per frame at 100 frames/s.

    Returns
    -------
    dict
        ``beat_alignment`` and ``speed_energy_lag`` (s); None where the motion has no
        beat or does not move.
    """
    figures = {}
    try:
        figures["beat_alignment"] = beat_alignment(onsets, pred, frame_rate=FRAME_RATE)
    except ValueError:
        figures["beat_alignment"] = None
    try:
        lag = speech_motion_lag(pred, energy, frame_rate=FRAME_RATE)
        figures["speed_energy_lag"] = lag.peak_lag
    except ValueError:
        figures["speed_energy_lag"] = None
    return figures
