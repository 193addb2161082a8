"""The rhythm of motion: velocity spectra, the angles' coupling and their floors."""

import numpy as np
import pytest
from sklearn.model_selection import GridSearchCV, KFold

from sklearn_headmotion import (
    RandomHeadRegressor,
    angle_coupling_distance,
    angle_coupling_scorer,
    bootstrap_interval,
    split_half_distance,
    velocity_spectrum_distance,
    velocity_spectrum_scorer,
)
from sklearn_headmotion.metrics._rhythm import _spectrum_sums

T = np.arange(800) / 100


def _oscillation(frequency, phase=0.0, n=3):
    return np.column_stack([np.sin(2 * np.pi * frequency * T + phase + k) for k in range(n)])


def test_the_same_rhythm_is_zero_and_disjoint_bands_are_two():
    nods = [_oscillation(1.5), _oscillation(1.5, 0.3)]
    assert velocity_spectrum_distance(nods, nods) == 0.0
    # A different phase and amplitude is the same rhythm.
    assert velocity_spectrum_distance(nods, [3 * _oscillation(1.5, 1.0)] * 2) < 0.05
    assert velocity_spectrum_distance(nods, [_oscillation(6.0)] * 2) == pytest.approx(2, abs=0.02)
    still = [np.zeros_like(n) for n in nods]
    assert 0.5 < velocity_spectrum_distance(nods, still) <= 2.0  # flat: far from a peak


def test_frequencies_beyond_max_frequency_are_not_compared():
    nods = [_oscillation(1.5)]
    with_tremor = [_oscillation(1.5) + 0.05 * _oscillation(20.0)]
    assert velocity_spectrum_distance(nods, with_tremor, max_frequency=10.0) < 0.01
    assert velocity_spectrum_distance(nods, with_tremor, max_frequency=49.0) > 0.1


def test_utterances_shorter_than_a_segment_add_nothing_and_all_short_is_an_error():
    short = np.zeros((100, 3))
    assert not _spectrum_sums(short, 100.0, 10.0).any()
    with pytest.raises(ValueError, match="no velocity power"):
        velocity_spectrum_distance([short], [short])


def test_coupling_sees_angles_that_move_together():
    rng = np.random.default_rng(0)
    turn = np.cumsum(rng.normal(size=(6, 600)), axis=1)
    coupled = [np.column_stack([0.2 * t, t, -0.6 * t]) for t in turn]
    independent = [np.cumsum(rng.normal(size=(600, 3)), axis=0) for _ in range(6)]
    assert angle_coupling_distance(coupled, coupled) == 0.0
    # Correlations +1, -1, -1 against about 0: a mean difference near 1.
    assert angle_coupling_distance(coupled, independent) == pytest.approx(1.0, abs=0.15)
    with pytest.raises(ValueError, match="needs three angles"):
        angle_coupling_distance([c[:, :2] for c in coupled], [c[:, :2] for c in coupled])


def test_the_bootstrap_of_the_pooled_sums_is_the_metric_on_every_resample():
    rng = np.random.default_rng(1)
    y = [np.cumsum(rng.normal(size=(400, 3)), axis=0) for _ in range(6)]
    pred = RandomHeadRegressor(strategy="smooth", random_state=0).fit(y, y).predict(y)
    for metric in (velocity_spectrum_distance, angle_coupling_distance):
        result = bootstrap_interval(metric, y, pred, n_resamples=50, random_state=0)
        assert result.estimate == pytest.approx(metric(y, pred))
        # A distance's resamples (utterances drawn twice) sit at or above it: no
        # assertion that the interval covers the estimate, only that it is one.
        assert 0 <= result.low <= result.high


def test_split_half_floor_is_small_for_one_process_and_seeded():
    rng = np.random.default_rng(2)
    y = [np.cumsum(rng.normal(size=(500, 3)), axis=0) for _ in range(10)]
    floor = split_half_distance(y, random_state=0)
    assert floor == split_half_distance(y, random_state=0)
    assert floor < velocity_spectrum_distance(y, [_oscillation(6.0)[:500]] * 10)
    coupling = split_half_distance(y, metric="angle_coupling_distance", random_state=0)
    assert 0 <= coupling < 0.2
    with pytest.raises(ValueError, match="at least 2 utterances"):
        split_half_distance(y[:1])


def test_the_scorers_rank_the_closer_rhythm_higher():
    rng = np.random.default_rng(3)
    X = [rng.normal(size=(400, 2)) for _ in range(6)]
    y = [np.cumsum(rng.normal(size=(400, 3)), axis=0) for _ in range(6)]
    for scorer in (velocity_spectrum_scorer, angle_coupling_scorer):
        search = GridSearchCV(
            RandomHeadRegressor(random_state=0),
            {"strategy": ["uniform", "smooth"]},
            scoring=scorer,
            cv=KFold(3),
        ).fit(X, y)
        assert np.all(search.cv_results_["mean_test_score"] <= 0)
    assert search.best_params_ == {"strategy": "smooth"}
