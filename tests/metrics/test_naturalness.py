import numpy as np
import pytest

from sklearn_headmotion import (
    acceleration_histogram_distance,
    amplitude_ratio,
    jerk_ratio,
    make_talking_head_corpus,
    speed_histogram_distance,
)


@pytest.fixture(scope="module")
def head():
    return make_talking_head_corpus(n_utterances=10, duration=(5, 7), random_state=0).head


def test_truth_scores_perfectly(head):
    assert amplitude_ratio(head, head) == pytest.approx(1.0)
    assert speed_histogram_distance(head, head) == pytest.approx(0.0, abs=1e-6)
    assert acceleration_histogram_distance(head, head) == pytest.approx(0.0, abs=1e-6)
    assert jerk_ratio(head, head) == pytest.approx(1.0)


def test_mean_pose_and_scaled_motion(head):
    mean_pose = [np.tile(h.mean(axis=0), (len(h), 1)) for h in head]
    assert amplitude_ratio(head, mean_pose) == pytest.approx(0.0, abs=1e-12)
    assert speed_histogram_distance(head, mean_pose) > 0.8
    assert jerk_ratio(head, mean_pose) == 0.0
    # Offsets do not count, scale does, per angle.
    doubled = [2 * h + 5.0 for h in head]
    np.testing.assert_allclose(amplitude_ratio(head, doubled, multioutput="raw_values"), 2.0)
    assert jerk_ratio(head, doubled) == pytest.approx(2.0)
    assert speed_histogram_distance(head, doubled) > speed_histogram_distance(
        head, [1.1 * h for h in head]
    )


def test_jitter_shows_in_acceleration_and_jerk(head):
    rng = np.random.default_rng(0)
    jittery = [h + rng.normal(scale=0.5, size=h.shape) for h in head]
    assert acceleration_histogram_distance(head, jittery) > 0.3
    assert jerk_ratio(head, jittery) > 2.0
    # A prediction faster than anything true lands in the overflow bin, not nowhere.
    assert speed_histogram_distance(head, [100 * h for h in head]) > 0.9


def test_undefined_cases_are_errors_naming_the_problem():
    still = [np.zeros((20, 3))]
    with pytest.raises(ValueError, match=r"constant within every utterance in dimension"):
        amplitude_ratio(still, still)
    with pytest.raises(ValueError, match="no jerk"):
        jerk_ratio(still, still)
    with pytest.raises(ValueError, match="more than 2 frames"):
        acceleration_histogram_distance([np.zeros((2, 3))], [np.zeros((2, 3))])
    with pytest.raises(ValueError, match=r"y_pred\[0\] contains NaN"):
        speed_histogram_distance([np.ones((5, 3))], [np.full((5, 3), np.nan)])
