import numpy as np
import pytest

from sklearn_headmotion import (
    acceleration_histogram_distance,
    amplitude_ratio,
    bootstrap_interval,
    canonical_correlation,
    global_canonical_correlation,
    jerk_ratio,
    sequence_mse,
    speed_histogram_distance,
)


@pytest.fixture(scope="module")
def data():
    rng = np.random.default_rng(0)
    y = [np.cumsum(rng.normal(size=(80, 3)), axis=0) for _ in range(25)]
    good = [h + rng.normal(scale=0.5, size=h.shape) for h in y]
    bad = [h + rng.normal(scale=3.0, size=h.shape) for h in y]
    return y, good, bad


def test_interval_contains_the_estimate_and_is_reproducible(data):
    y, good, _ = data
    first = bootstrap_interval(canonical_correlation, y, good, random_state=0)
    again = bootstrap_interval(canonical_correlation, y, good, random_state=0)
    assert first == again
    assert first.low <= first.estimate <= first.high
    assert first.estimate == pytest.approx(canonical_correlation(y, good))


def test_paired_difference_separates_systems(data):
    y, good, bad = data
    r = bootstrap_interval(sequence_mse, y, bad, y_pred_reference=good, random_state=0)
    assert r.difference > 0 and r.difference_low > 0
    same = bootstrap_interval(sequence_mse, y, good, y_pred_reference=good, random_state=0)
    assert same.difference == same.difference_low == same.difference_high == 0.0


def test_pooled_metric_is_recomputed_per_resample(data):
    y, good, bad = data
    r = bootstrap_interval(
        speed_histogram_distance, y, bad, y_pred_reference=good, n_resamples=200, random_state=1
    )
    assert r.low <= r.estimate <= r.high and r.difference_low > 0


def test_more_utterances_narrow_the_interval():
    rng = np.random.default_rng(3)
    widths = []
    for n in (10, 80):
        y = [rng.normal(size=(30, 2)) for _ in range(n)]
        p = [h + rng.normal(size=h.shape) for h in y]
        r = bootstrap_interval(sequence_mse, y, p, random_state=0)
        widths.append(r.high - r.low)
    assert widths[1] < widths[0] / 2


def test_bad_input(data):
    y, good, _ = data
    with pytest.raises(ValueError, match="at least two utterances"):
        bootstrap_interval(sequence_mse, y[:1], good[:1])
    with pytest.raises(ValueError, match="y_pred_reference has 24 utterances"):
        bootstrap_interval(sequence_mse, y, good, y_pred_reference=good[:-1])


@pytest.mark.parametrize(
    "metric",
    [
        speed_histogram_distance,
        acceleration_histogram_distance,
        amplitude_ratio,
        jerk_ratio,
        global_canonical_correlation,
    ],
)
def test_pooled_shortcut_equals_recomputation(data, metric):
    y, good, _ = data
    # The shortcut keeps the bins of all utterances; without bins (or with the same
    # truth in every resample) it must give exactly what recomputing gives.
    fast = bootstrap_interval(metric, y, good, n_resamples=50, random_state=0)
    slow = bootstrap_interval(lambda a, b: metric(a, b), y, good, n_resamples=50, random_state=0)
    assert fast.estimate == pytest.approx(slow.estimate, abs=1e-9)
    if metric in (amplitude_ratio, jerk_ratio, global_canonical_correlation):
        assert (fast.low, fast.high) == pytest.approx((slow.low, slow.high), abs=1e-9)
    else:
        assert abs(fast.low - slow.low) < 0.05 and abs(fast.high - slow.high) < 0.05
