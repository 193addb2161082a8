"""Truth-free figures: coupling to the motion's own speech, and how a person's it is."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from sklearn_headmotion.comparison import speech_energy, truth_free_scores
from sklearn_headmotion.metrics import (
    as_tracked,
    fit_tracker_effect,
    motion_amplitude,
    range_verdict,
    real_range,
    reference_population,
    speech_coupling,
    stillness,
    tracker_effect,
    truth_free_figures,
    velocity_mean_frequency,
)
from sklearn_headmotion.metrics._truth_free import FIGURES, RANGED_FIGURES, clip_statistics
from tests.shared_data import SHARED_DATA, assert_rebuilt_as_shipped

RATE = 25.0


def _loudness(rng, n=400):
    """A speech-like log energy: smoothed noise with pauses."""
    e = np.convolve(rng.normal(size=n), np.ones(8) / 8, mode="same")
    return np.where(np.convolve(rng.random(n) < 0.05, np.ones(10), "same") > 0, e - 3, e)


def _following(energy, lead_frames, rng, noise=0.2):
    """Head motion whose speed is the loudness ``lead_frames`` later, in a random direction."""
    speed = np.exp(np.roll(energy, -lead_frames)) + noise * rng.random(len(energy))
    direction = rng.normal(size=(len(energy), 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return np.cumsum(direction * speed[:, None] / RATE, axis=0)


def _smooth_random(rng, n=400):
    return np.cumsum(
        np.convolve(rng.normal(size=n), np.ones(10) / 10, "same")[:, None]
        * rng.normal(size=(1, 3)),
        axis=0,
    ) + rng.normal(scale=0.01, size=(n, 3))


@pytest.fixture(scope="module")
def clips():
    rng = np.random.default_rng(0)
    energy = [_loudness(rng) for _ in range(12)]
    coupled = [_following(e, 4, rng) for e in energy]  # the head 160 ms before the voice
    unrelated = [_smooth_random(rng) for _ in energy]
    return energy, coupled, unrelated


def test_motion_that_follows_its_speech_is_coupled_at_its_lead(clips):
    energy, coupled, _ = clips
    figures = speech_coupling(coupled, energy, frame_rate=RATE)
    assert figures.above_chance > 0.3
    assert figures.peak > figures.chance
    assert figures.lag == pytest.approx(4 / RATE, abs=1.5 / RATE)


def test_motion_unrelated_to_its_speech_is_not_coupled(clips):
    energy, _, unrelated = clips
    assert abs(speech_coupling(unrelated, energy, frame_rate=RATE).above_chance) < 0.1
    # The coupled motion with speech it never moved to is not coupled either. (Not the
    # clips' own speech swapped among them: each clip's true speech would then be among
    # the other clips behind its chance level, and push it below zero.)
    _, coupled, _ = clips
    rng = np.random.default_rng(7)
    other = [_loudness(rng) for _ in coupled]
    assert abs(speech_coupling(coupled, other, frame_rate=RATE).above_chance) < 0.1


def test_coupling_per_clip_and_its_errors(clips):
    energy, coupled, _ = clips
    per_clip = speech_coupling(coupled, energy, frame_rate=RATE, average=False)
    assert per_clip.above_chance.shape == (12,)
    still = [np.zeros((400, 3))] * 3
    per_still = speech_coupling(still, energy[:3], frame_rate=RATE, average=False)
    assert np.all(np.isnan(per_still.peak))  # a head that does not move has no coupling
    with pytest.raises(ValueError, match="No clip's head moves"):
        speech_coupling(still, energy[:3], frame_rate=RATE)
    with pytest.raises(ValueError, match="at least two clips"):
        speech_coupling(coupled[:1], energy[:1], frame_rate=RATE)
    with pytest.raises(ValueError, match=r"y\[0\] has 400 frames but energy\[0\] has 100"):
        speech_coupling(coupled[:2], [energy[0][:100], energy[1]], frame_rate=RATE)


def test_amplitude_stillness_and_rhythm():
    t = np.arange(1000) / RATE
    swing = np.column_stack([2 * np.sin(2 * np.pi * 1.5 * t)] * 3)
    assert motion_amplitude([swing]) == pytest.approx(np.sqrt(2), rel=1e-3)
    assert stillness([np.zeros((100, 3))], frame_rate=RATE) == 1.0
    assert stillness([swing], frame_rate=RATE) < 0.1
    assert velocity_mean_frequency([swing], frame_rate=RATE) == pytest.approx(1.5, abs=0.3)
    jitter = np.random.default_rng(0).normal(size=(1000, 3))
    assert velocity_mean_frequency([jitter], frame_rate=RATE) > 4  # trembling is fast


def test_figures_of_weights_are_those_of_the_clips_they_count(clips):
    energy, coupled, _ = clips
    reference = reference_population()
    statistics = clip_statistics(
        coupled, energy, frame_rate=RATE, speed_edges=reference.speed_edges
    )
    full = truth_free_figures(statistics, np.ones((1, 12)), reference)
    assert full["coupling"][0] == pytest.approx(
        speech_coupling(coupled, energy, frame_rate=RATE).above_chance
    )
    assert full["amplitude"][0] == pytest.approx(motion_amplitude(coupled))
    assert full["mean_frequency"][0] == pytest.approx(
        velocity_mean_frequency(coupled, frame_rate=RATE)
    )
    # Clip 0 counted twice and nothing else: clip 0's own figures.
    only = np.zeros((1, 12))
    only[0, 0] = 2
    first = truth_free_figures(statistics, only, reference)
    assert first["amplitude"][0] == pytest.approx(motion_amplitude(coupled[:1]))
    assert set(full) == set(FIGURES)
    assert 0 <= full["speed_distance"][0] <= 1 and 0 <= full["spectrum_distance"][0] <= 2


def test_the_shipped_reference_population():
    population = reference_population()
    assert population.n_clips >= 40 and population.frame_rate == 25.0
    assert np.isinf(population.speed_edges[-1]) and len(population.speed_histogram) == 31
    assert 0.0 < population.figures["coupling"] < 0.6
    assert 1.0 < population.figures["amplitude"] < 6.0
    assert "real development clips" in population.source
    # One entry per speaker (the news anchor's seven clips count once), with a range.
    assert len(population.speakers) >= 25
    assert sum(s["n_clips"] for s in population.speakers) == population.n_clips
    assert max(s["n_clips"] for s in population.speakers) == 7
    for name in RANGED_FIGURES:
        real = population.range[name]
        values = [s[name] for s in population.speakers]
        assert min(values) <= real["low"] <= real["median"] <= real["high"] <= max(values)
        assert real["kind"] == f"5th-95th percentile of {len(values)} speakers"


def _load_script(name):
    script = Path(__file__).resolve().parents[2] / "scripts" / f"{name}.py"
    if not script.is_file():
        pytest.skip("the build script is not here")
    spec = importlib.util.spec_from_file_location(name, script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
@pytest.mark.parametrize(
    ("script", "folders"),
    [
        ("build_reference_population", ("real_dev", "real_dev_videos")),
        ("build_tracker_effect", ("video_pose_ref",)),
    ],
)
def test_a_shipped_file_is_what_its_script_builds(script, folders):
    folders = [SHARED_DATA / name for name in folders]
    if not all(folder.is_dir() for folder in folders):
        pytest.skip("the real recordings are not here")
    pytest.importorskip("mediapipe")
    module = _load_script(script)
    built = json.loads(json.dumps(module.build(*folders)))
    assert_rebuilt_as_shipped(json.loads(module.TARGET.read_text()), built)


def test_real_range_is_percentiles_with_many_speakers_and_min_max_with_few():
    few = real_range([3.0, 1.0, np.nan, 2.0])
    assert few == {"median": 2.0, "low": 1.0, "high": 3.0, "kind": "min-max of 3 speakers"}
    many = real_range(np.arange(1.0, 41.0))
    assert many["low"] == pytest.approx(np.percentile(np.arange(1.0, 41.0), 5))
    assert many["high"] == pytest.approx(np.percentile(np.arange(1.0, 41.0), 95))
    assert many["kind"] == "5th-95th percentile of 40 speakers"
    assert np.isnan(real_range([np.nan])["low"])


@pytest.mark.parametrize(
    ("value", "interval", "expected"),
    [
        (1.5, [1.2, 1.9], ("below", True)),
        (1.5, [1.2, 2.5], ("below", False)),
        (3.0, [2.5, 3.5], ("inside", True)),
        (3.0, [1.5, 3.5], ("inside", False)),
        (5.0, [4.5, 5.5], ("above", True)),
        (5.0, [3.5, 5.5], ("above", False)),
        (5.0, [np.nan, np.nan], ("above", None)),
        (np.nan, [np.nan, np.nan], (None, None)),
    ],
)
def test_range_verdict(value, interval, expected):
    verdict = range_verdict(value, interval, {"low": 2.0, "high": 4.0})
    assert (verdict["position"], verdict["whole_interval"]) == expected


def test_a_range_undefined_in_json_gives_no_verdict():
    verdict = range_verdict(3.0, [2.5, 3.5], {"low": None, "high": None})
    assert verdict == {"position": None, "whole_interval": None}


def test_a_corpus_reference_pools_each_speakers_clips(clips):
    energy, coupled, _ = clips
    speakers = ["one"] * 6 + [f"s{i}" for i in range(len(coupled) - 6)]
    population = reference_population(coupled, energy, frame_rate=RATE, speakers=speakers)
    assert [s["speaker"] for s in population.speakers][0] == "one"
    assert population.speakers[0]["n_clips"] == 6
    amplitude = np.mean([x.std(axis=0).mean() for x in coupled[:6]])
    assert population.speakers[0]["amplitude"] == pytest.approx(amplitude)
    assert population.range["amplitude"]["kind"].startswith("min-max of ")
    # A speaker's distances are to the others: positive, finite.
    assert all(0 < s["spectrum_distance"] < 2 for s in population.speakers)
    with pytest.raises(ValueError, match="speakers has 2 entries"):
        reference_population(coupled, energy, frame_rate=RATE, speakers=["a", "b"])


def test_every_row_has_a_verdict_per_figure(clips):
    energy, coupled, unrelated = clips
    speech = [_speech(e) for e in energy]
    result = truth_free_scores(
        {"coupled": coupled, "still": [0 * x for x in coupled]},
        {"coupled": speech, "still": speech},
        frame_rate=RATE,
        n_resamples=100,
    )
    still = result.rows[1]["verdicts"]
    assert still["amplitude"] == {"position": "below", "whole_interval": True}
    assert still["stillness"]["position"] == "above"
    for row in result.rows:
        assert set(row["verdicts"]) == set(RANGED_FIGURES)
    assert set(result.reference["range"]) == set(RANGED_FIGURES)
    assert len(result.reference["speakers"]) == result.reference["n_speakers"]


def test_as_tracked_has_the_trackers_gain_and_noise():
    effect = tracker_effect()
    rng = np.random.default_rng(0)
    motion = [np.cumsum(rng.normal(scale=0.3, size=(2500, 3)), axis=0) for _ in range(4)]
    seen = as_tracked(motion, frame_rate=RATE, random_state=1)
    fitted = fit_tracker_effect(seen, motion, frame_rate=RATE)
    np.testing.assert_allclose(fitted.gain, effect.gain, rtol=0.05)
    np.testing.assert_allclose(fitted.noise_std, effect.noise_std, rtol=0.1)
    np.testing.assert_allclose(fitted.noise_correlation, effect.noise_correlation, atol=0.05)
    # Seeded, and at 100 frames/s the noise keeps its correlation time.
    again = as_tracked(motion, frame_rate=RATE, random_state=1)
    np.testing.assert_allclose(seen[0], again[0], rtol=0, atol=1e-12)
    fast = as_tracked([np.zeros((10000, 3))], frame_rate=100.0, random_state=0)[0]
    lag = np.mean(fast[4:] * fast[:-4], axis=0) / fast.var(axis=0)  # 4 frames = 1 at 25
    np.testing.assert_allclose(lag, effect.noise_correlation, atol=0.08)
    # The tracker's measured effect on the figures is shipped with it.
    assert effect.figures["amplitude"]["ratio"] > 1.0


def _speech(energy, sr=16000):
    """A waveform whose energy per motion frame follows ``energy`` (log units)."""
    rng = np.random.default_rng(1)
    per_frame = int(sr / RATE)
    scale = np.repeat(np.exp(energy), per_frame)
    return rng.normal(size=len(scale)) * scale * 0.01


def test_truth_free_scores_pairs_systems_on_the_same_speech(clips):
    energy, coupled, unrelated = clips
    speech = [_speech(e) for e in energy]
    result = truth_free_scores(
        {"coupled": coupled, "unrelated": unrelated},
        {"coupled": speech, "unrelated": speech},
        frame_rate=RATE,
        n_resamples=200,
    )
    rows = {row["system"]: row for row in result.rows}
    assert rows["coupled"]["coupling_ci"][0] > 0  # its interval above zero
    low, high = rows["unrelated"]["coupling_ci"]
    assert low < 0.1 and high > -0.1
    for row in rows.values():
        for name in FIGURES:
            low, high = row[f"{name}_ci"]
            assert low <= row[name] + 1e-12 and row[name] <= high + 1e-12 or np.isnan(low)
    difference, low, high = result.differences["coupled - unrelated"]["coupling"]
    assert difference > 0 and low > 0
    shipped = reference_population()
    assert result.reference["n_clips"] == shipped.n_clips
    assert result.reference["n_speakers"] == len(shipped.speakers)
    # The same call gives the same figures.
    again = truth_free_scores(
        {"coupled": coupled, "unrelated": unrelated},
        {"coupled": speech, "unrelated": speech},
        frame_rate=RATE,
        n_resamples=200,
    )
    assert json.dumps(again.rows) == json.dumps(result.rows)  # NaN for no takes: equal too
    assert json.dumps(again.differences) == json.dumps(result.differences)


def test_truth_free_scores_matches_clips_by_id_and_checks_its_input(clips):
    energy, coupled, _ = clips
    speech = [_speech(e) for e in energy]
    result = truth_free_scores(
        {"a": coupled[:6], "b": coupled[3:9]},
        {"a": speech[:6], "b": speech[3:9]},
        ids={"a": [f"u{i}" for i in range(6)], "b": [f"u{i}" for i in range(3, 9)]},
        frame_rate=RATE,
        n_resamples=50,
    )
    pair = result.differences["a - b"]
    assert pair["n_clips"] == 3
    assert pair["coupling"][0] == pytest.approx(0.0, abs=0.2)  # the same motion, other chance
    assert pair["amplitude"][0] == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ValueError, match="speech is given for"):
        truth_free_scores({"a": coupled}, {"b": speech}, frame_rate=RATE)
    with pytest.raises(ValueError, match="12 clips of motion but 11 of speech"):
        truth_free_scores({"a": coupled}, {"a": speech[:11]}, frame_rate=RATE)
    with pytest.raises(ValueError, match="one distinct id per clip"):
        truth_free_scores(
            {"a": coupled[:2]}, {"a": speech[:2]}, ids={"a": ["x", "x"]}, frame_rate=RATE
        )


def test_speech_energy_floors_digital_silence():
    audio = np.r_[np.zeros(16000), np.ones(16000) * 0.1]
    energy = speech_energy(audio, 16000, RATE, 50)
    assert energy.shape == (50,)
    assert energy.max() - energy.min() == pytest.approx(60.0)


def test_systems_without_shared_speech_get_no_pairing_and_a_warning(clips):
    energy, coupled, _ = clips
    speech = [_speech(e) for e in energy]
    with pytest.warns(UserWarning, match=r"No paired differences for a and b \(0 shared\)"):
        result = truth_free_scores(
            {"a": coupled[:4], "b": coupled[4:8]},
            {"a": speech[:4], "b": speech[4:8]},
            ids={"a": ["1", "2", "3", "4"], "b": ["5", "6", "7", "8"]},
            frame_rate=RATE,
            n_resamples=20,
        )
    assert result.differences == {}
