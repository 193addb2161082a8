"""Truth-free figures: coupling to the motion's own speech, and how a person's it is."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from sklearn_headmotion.comparison import speech_energy, truth_free_scores
from sklearn_headmotion.metrics import (
    motion_amplitude,
    reference_population,
    speech_coupling,
    stillness,
    truth_free_figures,
    velocity_mean_frequency,
)
from sklearn_headmotion.metrics._truth_free import FIGURES, clip_statistics
from tests.shared_data import SHARED_DATA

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
    assert population.n_clips == 20 and population.frame_rate == 25.0
    assert np.isinf(population.speed_edges[-1]) and len(population.speed_histogram) == 31
    assert 0.0 < population.figures["coupling"] < 0.6
    assert 1.0 < population.figures["amplitude"] < 6.0
    assert "real development clips" in population.source


@pytest.mark.skipif(not (SHARED_DATA / "real_dev").is_dir(), reason="the real clips are not here")
def test_the_shipped_reference_is_what_its_script_builds():
    script = Path(__file__).resolve().parents[2] / "scripts" / "build_reference_population.py"
    if not script.is_file():
        pytest.skip("the build script is not here")
    spec = importlib.util.spec_from_file_location("build_reference_population", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    built = module.build(SHARED_DATA / "real_dev")
    shipped = json.loads(module.TARGET.read_text())
    assert built.keys() == shipped.keys()
    np.testing.assert_allclose(built["spectrum"], shipped["spectrum"], rtol=1e-6)
    np.testing.assert_allclose(built["speed_histogram"], shipped["speed_histogram"])
    for name, value in shipped["figures"].items():
        assert built["figures"][name] == pytest.approx(value, rel=1e-6, abs=1e-9)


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
    assert result.reference["n_clips"] == 20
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
