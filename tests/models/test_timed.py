"""Speech-timed motion: speed follows the loudness, direction is sampled take by take."""

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter1d

from sklearn_headmotion import (
    EnergyTimedRegressor,
    HeadMotionLabeller,
    MLPHeadRegressor,
    RandomHeadRegressor,
    TimedMotionRegressor,
    TrajectoryHMMRegressor,
    amplitude_ratio,
    head_speed,
    speech_motion_lag,
    speed_synchrony,
)
from sklearn_headmotion.models import loudness

FRAME_RATE = 100.0
LEAD = 0.2  # seconds by which the simulated head leads its voice


def _timed_corpus(n_utterances=12, n_frames=800, random_state=0):
    """Loudness bursts; a head whose speed follows the loudness LEAD seconds later.

    Column 0 is the log energy; the head moves in a random direction per burst, so
    the direction cannot be predicted, only the timing.
    """
    rng = np.random.default_rng(random_state)
    X, y = [], []
    shift = int(LEAD * FRAME_RATE)
    for _ in range(n_utterances):
        energy = gaussian_filter1d(rng.normal(size=n_frames), 15) * 20 - 5
        speed = np.exp(2.0 * energy / energy.std())
        speed = np.concatenate([speed[shift:], np.full(shift, speed[-1])])  # head leads
        direction = gaussian_filter1d(rng.normal(size=(n_frames, 3)), 30, axis=0)
        direction /= np.linalg.norm(direction, axis=1, keepdims=True)
        velocity = 0.05 * speed[:, None] * direction
        angles = np.cumsum(velocity, axis=0)
        angles -= gaussian_filter1d(angles, 150, axis=0)  # posture stays near its mean
        X.append(np.column_stack([energy, rng.normal(size=n_frames)]))
        y.append(angles)
    return X, y


@pytest.fixture(scope="module")
def timed_data():
    X, y = _timed_corpus()
    model = TimedMotionRegressor(energy_column=0, random_state=0).fit(X[:8], y[:8])
    return X, y, model


def test_takes_move_when_the_speech_says_so(timed_data):
    X, y, model = timed_data
    takes = model.sample(X[8:], n_samples=2, random_state=0)
    for k in range(2):
        take = [t[k] for t in takes]
        assert speed_synchrony(y[8:], take) > 0.3
        lag = speech_motion_lag(take, [x[:, 0] for x in X[8:]]).peak_lag
        assert abs(lag - LEAD) <= 0.1
        assert 0.6 <= amplitude_ratio(y[8:], take) <= 1.6  # four utterances: loose
    # calibrated on the training speech: the training motion's amplitude there, on
    # average over takes (one take of a few utterances varies by +-20%)
    train_takes = model.sample(X[:8], n_samples=6, random_state=1)
    ratios = [amplitude_ratio(y[:8], [t[k] for t in train_takes]) for k in range(6)]
    assert 0.85 <= np.mean(ratios) <= 1.15
    # the two takes move their own ways
    difference = np.concatenate([t[0] - t[1] for t in takes])
    assert difference.std() > 0.5 * np.concatenate(y[8:]).std()


def test_takes_are_reproducible_and_predict_is_one_take(timed_data):
    X, _, model = timed_data
    a = model.sample(X[8:10], n_samples=2, random_state=5)
    b = model.sample(X[8:10], n_samples=2, random_state=5)
    c = model.sample(X[8:10], n_samples=2, random_state=6)
    np.testing.assert_array_equal(a[0], b[0])
    assert not np.allclose(a[0], c[0])
    np.testing.assert_array_equal(model.predict(X[8:9])[0], model.predict(X[8:10])[0])


def test_motion_scale_scales_the_motion_without_a_refit(timed_data):
    X, _, model = timed_data
    base = model.predict(X[8:9])[0]
    model.set_params(motion_scale=2.0)
    doubled = model.predict(X[8:9])[0]
    model.set_params(motion_scale=0.0)
    still = model.predict(X[8:9])[0]
    model.set_params(motion_scale=1.0)
    np.testing.assert_allclose(doubled - model.mean_, 2 * (base - model.mean_))
    np.testing.assert_allclose(still, np.tile(model.mean_, (len(still), 1)))


def test_the_intensity_model_learns_that_the_head_leads(timed_data):
    X, _, model = timed_data
    leads = np.arange(-0.3, 0.6, 0.05)
    correlation = [
        np.mean(
            [
                np.corrcoef(
                    np.log(model._intensity(x)),
                    loudness(x, column=0, frame_rate=FRAME_RATE, lead=lead),
                )[0, 1]
                for x in X[8:]
            ]
        )
        for lead in leads
    ]
    # the predicted intensity follows the loudness about LEAD seconds ahead, plus the
    # frames by which the velocity's autoregression answers its intensity
    expected = LEAD + model.rhythm_delay_ / FRAME_RATE
    assert abs(leads[int(np.argmax(correlation))] - expected) <= 0.1
    assert max(correlation) > 0.8
    assert model.contrast_ > 0


def test_energy_timed_rule_speed_follows_the_energy_ahead():
    X, y = _timed_corpus(n_utterances=6)
    rule = EnergyTimedRegressor(energy_column=0, random_state=0).fit(X[:4], y[:4])
    take = rule.predict(X[4:])
    for x, motion in zip(X[4:], take):
        speed = head_speed([motion])[0]
        ahead = loudness(x, column=0, frame_rate=FRAME_RATE, lead=LEAD)
        assert np.corrcoef(speed, ahead)[0, 1] > 0.5
    assert speed_synchrony(y[4:], take) > 0.2


def test_bad_settings_are_clear_errors():
    X, y = _timed_corpus(n_utterances=3, n_frames=200)
    for cls in (TimedMotionRegressor, EnergyTimedRegressor):
        with pytest.raises(ValueError, match="energy_column=12 is not a column of X"):
            cls().fit(X, y)
    with pytest.raises(ValueError, match="y\\[1\\] has 2 frames"):
        TimedMotionRegressor(energy_column=0).fit([X[0], X[1][:2]], [y[0], y[1][:2]])
    model = TimedMotionRegressor(energy_column=0, random_state=0).fit(X, y)
    with pytest.raises(ValueError, match="n_samples must be a positive integer"):
        model.sample(X, n_samples=0)


def test_still_training_heads_give_a_still_posture():
    X, _ = _timed_corpus(n_utterances=3, n_frames=200)
    y = [np.full((len(x), 3), 2.0) for x in X]
    model = TimedMotionRegressor(energy_column=0, random_state=0).fit(X, y)
    np.testing.assert_allclose(model.predict(X[:1])[0], 2.0)


def _smooth_corpus(n_utterances=6, n_frames=300):
    rng = np.random.default_rng(1)
    X = [gaussian_filter1d(rng.normal(size=(n_frames, 3)), 5, axis=0) for _ in range(n_utterances)]
    y = [np.cumsum(x, axis=0) * 0.5 + rng.normal(scale=0.05, size=x.shape) for x in X]
    return X, y


@pytest.mark.parametrize(
    "model",
    [
        MLPHeadRegressor(output="trajectory", hidden_layer_size=5, max_iter=30, random_state=0),
        TrajectoryHMMRegressor(
            labeller=HeadMotionLabeller(scheme="kmeans", n_clusters=3, random_state=0),
            n_states=3,
            max_iter=3,
            random_state=0,
        ),
    ],
    ids=["mlp", "hmm"],
)
def test_trajectory_models_sample_around_their_mlpg_trajectory(model):
    X, y = _smooth_corpus()
    model.fit(X, y)
    takes = model.sample(X[:2], n_samples=200, random_state=0)
    again = model.sample(X[:2], n_samples=200, random_state=0)
    np.testing.assert_array_equal(takes[1], again[1])
    for take, mean in zip(takes, model.predict(X[:2])):
        assert take.shape == (200, *mean.shape)
        assert take.std(axis=0).mean() > 0  # each take its own
        spread = take.std(axis=0)
        # the mean of 200 takes is the MLPG trajectory within sampling error
        assert np.all(np.abs(take.mean(axis=0) - mean) <= 5 * spread / np.sqrt(200) + 1e-9)


def test_frame_wise_networks_and_the_mean_pose_have_no_different_takes():
    assert not hasattr(MLPHeadRegressor(), "sample")
    X, y = _smooth_corpus(n_utterances=3)
    takes = RandomHeadRegressor(strategy="mean").fit(X, y).sample(X[:1], n_samples=3)[0]
    assert np.ptp(takes, axis=0).max() == 0
    smooth = RandomHeadRegressor(random_state=0).fit(X, y)
    a, b = smooth.sample(X[:1], n_samples=2, random_state=0)[0]
    assert not np.allclose(a, b)


def test_a_motion_scale_set_after_fit_is_checked(timed_data):
    X, _, model = timed_data
    model.set_params(motion_scale=-1.0)
    try:
        with pytest.raises(ValueError, match="motion_scale"):
            model.predict(X[8:9])
        with pytest.raises(ValueError, match="motion_scale"):
            model.sample(X[8:9])
    finally:
        model.set_params(motion_scale=1.0)


def _nodding_corpus(n_utterances=10, n_frames=1000, random_state=0):
    """Heads whose velocity swings at about 1.5 Hz (nods), its size following the voice."""
    from scipy.signal import lfilter

    rng = np.random.default_rng(random_state)
    radius, angle = 0.97, 2 * np.pi * 1.5 / FRAME_RATE
    resonator = [1.0, -2 * radius * np.cos(angle), radius**2]
    X, y = [], []
    for _ in range(n_utterances):
        energy = gaussian_filter1d(rng.normal(size=n_frames), 15) * 20
        gain = np.exp(energy / energy.std())
        velocity = lfilter(
            [1.0], resonator, gain[:, None] * rng.normal(size=(n_frames, 3)), axis=0
        )
        X.append(energy[:, None])
        y.append(np.cumsum(0.02 * velocity, axis=0))
    return X, y


def test_the_velocity_has_the_training_motions_rhythm():
    from sklearn_headmotion import angle_coupling_distance, velocity_spectrum_distance

    X, y = _nodding_corpus()
    ar = TimedMotionRegressor(energy_column=0, random_state=0).fit(X[:6], y[:6])
    smooth = clone_with(ar, rhythm="smooth").fit(X[:6], y[:6])
    assert ar.rhythm_coef_.shape == (3, 50) and smooth.rhythm_coef_ is None
    assert ar.direction_smoothing_ is None and smooth.rhythm_delay_ == 0
    ar_distance = velocity_spectrum_distance(y[6:], ar.predict(X[6:]))
    smooth_distance = velocity_spectrum_distance(y[6:], smooth.predict(X[6:]))
    assert ar_distance < 0.6 * smooth_distance
    assert angle_coupling_distance(y[6:], ar.predict(X[6:])) < 0.2


def test_a_model_file_of_the_smoothed_noise_model_still_loads(timed_data):
    import pickle

    X, y, _ = timed_data
    old = TimedMotionRegressor(energy_column=0, rhythm="smooth", random_state=0).fit(X[:8], y[:8])
    expected = old.predict(X[8:9])[0]
    state = old.__getstate__()
    for key in ("rhythm", "rhythm_coef_", "rhythm_mixing_", "rhythm_delay_"):
        state.pop(key)  # as written before the rhythm existed
    restored = TimedMotionRegressor.__new__(TimedMotionRegressor)
    restored.__setstate__(pickle.loads(pickle.dumps(state)))
    assert restored.get_params()["rhythm"] == "smooth"
    np.testing.assert_array_equal(restored.predict(X[8:9])[0], expected)


def clone_with(model, **params):
    from sklearn.base import clone

    return clone(model).set_params(**params)


def test_cues_beyond_loudness_widen_the_intensity_model():
    X, y = _nodding_corpus(n_utterances=6)
    X = [np.column_stack([x, np.cumsum(np.ones(len(x)))]) for x in X]  # a pitch column
    base = TimedMotionRegressor(energy_column=0, random_state=0).fit(X, y)
    wide = TimedMotionRegressor(
        energy_column=0,
        f0_column=1,
        intensity_cues=("pitch", "pauses", "features"),
        random_state=0,
    ).fit(X, y)
    n_offsets = len(base.intensity_coef_) // 2
    assert len(wide.intensity_coef_) == 2 * n_offsets + 2 * n_offsets + n_offsets + 2
    assert wide.predict(X[:1])[0].shape == y[0].shape
    with pytest.raises(ValueError, match=r"intensity_cues \['rate'\] are not cues"):
        TimedMotionRegressor(energy_column=0, intensity_cues=("rate",)).fit(X, y)
    with pytest.raises(ValueError, match="f0_column=7 is not a column of X"):
        TimedMotionRegressor(energy_column=0, f0_column=7, intensity_cues=("pitch",)).fit(X, y)


def test_a_model_with_cues_a_stream_cannot_compute_does_not_stream():
    from sklearn_headmotion.streaming._generators import TimedMotionGenerator

    X, y = _nodding_corpus(n_utterances=4)
    X = [np.column_stack([x, np.cumsum(np.ones(len(x)))]) for x in X]  # a pitch column
    cues = ("pitch", "pauses")
    model = TimedMotionRegressor(energy_column=0, f0_column=1, intensity_cues=cues).fit(X, y)
    with pytest.raises(ValueError, match=r"loudness and its pauses.*\['pitch'\]"):
        TimedMotionGenerator(model)
    pauses = TimedMotionRegressor(energy_column=0, intensity_cues=("pauses",)).fit(X, y)
    assert TimedMotionGenerator(pauses).pause_frames > 0  # streamed


def test_a_long_training_set_is_calibrated_on_a_seeded_sample(timed_data, monkeypatch):
    from sklearn_headmotion.models import _timed_motion

    X, y = timed_data[:2]
    whole = TimedMotionRegressor(energy_column=0, random_state=0).fit(X, y)
    monkeypatch.setattr(_timed_motion, "_MAX_CALIBRATION_FRAMES", 3 * len(y[0]))
    sampled = TimedMotionRegressor(energy_column=0, random_state=0).fit(X, y)
    again = TimedMotionRegressor(energy_column=0, random_state=0).fit(X, y)
    np.testing.assert_array_equal(sampled.leak_, again.leak_)  # seeded
    assert sampled.speed_scale_ == again.speed_scale_
    # A quarter of the utterances calibrate nearly the same generation.
    np.testing.assert_allclose(sampled.speed_scale_, whole.speed_scale_, rtol=0.25)
    np.testing.assert_array_equal(sampled.intensity_coef_, whole.intensity_coef_)
