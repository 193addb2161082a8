"""Timing metrics: speed synchrony, beat alignment, the speed-energy lag, diversity."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from sklearn_headmotion import RandomHeadRegressor, make_talking_head_corpus
from sklearn_headmotion.metrics import (
    beat_alignment,
    head_speed,
    motion_diversity,
    speech_motion_lag,
    speech_onsets,
    speed_synchrony,
)
from tests.shared_data import REAL_DEV, needs_real_dev


def _smooth_random_synchrony(motion, n_seeds=5):
    """Speed synchrony of smooth random motion with the truth's statistics, per seed."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return [
            speed_synchrony(
                motion,
                RandomHeadRegressor(random_state=seed).fit(motion, motion).predict(motion),
                frame_rate=25,
            )
            for seed in range(n_seeds)
        ]


@pytest.fixture(scope="module")
def motion():
    corpus = make_talking_head_corpus(n_utterances=20, duration=(8, 10), random_state=3)
    return corpus.head  # 25 frames/s


def test_speed_synchrony_is_zero_for_unrelated_motion_and_positive_for_the_truth(motion):
    rng = np.random.default_rng(0)
    assert abs(np.mean(_smooth_random_synchrony(motion))) < 0.03
    # Time-reversed truth: never credited. Slightly below zero on average, as on the real
    # development clips (-0.05 [-0.15, +0.06]): reversed, the head moves after the voice
    # at the ends of every utterance instead of before it.
    reversed_scores = [
        speed_synchrony(corpus.head, [m[::-1] for m in corpus.head], frame_rate=25)
        for corpus in (
            make_talking_head_corpus(n_utterances=20, duration=(8, 10), random_state=seed)
            for seed in range(4)
        )
    ]
    assert -0.12 < np.mean(reversed_scores) < 0.03
    # The truth with smooth random motion of its own amplitude added.
    noise = RandomHeadRegressor(random_state=1).fit(motion, motion).predict(motion)
    noisy = [m + n - n.mean(axis=0) for m, n in zip(motion, noise)]
    assert speed_synchrony(motion, noisy, frame_rate=25) > 0.3
    white = [m + rng.normal(scale=0.05 * m.std(), size=m.shape) for m in motion]
    assert speed_synchrony(motion, white, frame_rate=25) > 0.3
    # Direction does not count: the mirrored motion (every angle negated) moves in step.
    mirrored = speed_synchrony(motion, [-m for m in motion], frame_rate=25)
    assert mirrored == pytest.approx(speed_synchrony(motion, motion, frame_rate=25))


def test_speed_synchrony_per_utterance_and_a_still_head(motion):
    values = speed_synchrony(motion, motion, frame_rate=25, average=False)
    assert values.shape == (len(motion),) and np.all(values > 0)
    with pytest.warns(Warning, match="Speed synchrony is undefined for 1"):
        speed_synchrony(motion[:3], [motion[0], np.zeros_like(motion[1]), motion[2]])
    with pytest.raises(ValueError, match="at least two utterances"):
        speed_synchrony(motion[:1], motion[:1])


def test_head_speed_units():
    y = [np.outer(np.arange(100), [0.3, 0.4, 0.0])]  # 0.5 degree per frame
    np.testing.assert_allclose(head_speed(y, frame_rate=50, smoothing=0)[0], 25.0)


def test_beat_alignment_rewards_stops_at_onsets():
    t = np.arange(1000) / 100
    # The head stops (speed minimum) at 0.5 s, 1.5 s, ... (a sine's turning points).
    nodding = [np.column_stack([np.sin(np.pi * t), 0 * t, 0 * t])]
    on_beats = [np.arange(0.5, 10, 1.0)]
    off_beats = [np.arange(1.0, 10, 1.0)]
    assert beat_alignment(on_beats, nodding) > 0.95
    assert beat_alignment(off_beats, nodding) < 0.05
    assert np.isnan(beat_alignment([[]], nodding, average=False)[0])
    with pytest.raises(ValueError, match="onsets has 2 utterances but y has 1"):
        beat_alignment([[0.5], [0.5]], nodding)


def test_speech_onsets_find_the_bursts_and_speech_rates():
    sr = 16000
    t = np.arange(3 * sr) / sr
    bursts = np.where((t % 0.5) < 0.15, np.sin(2 * np.pi * 220 * t), 0.0) * 0.5
    (onsets,) = speech_onsets([bursts], sr=sr)
    starts = np.arange(0.5, 3, 0.5)
    # Every burst's start has an onset within 60 ms.
    assert np.all(np.min(np.abs(starts[:, None] - onsets[None, :]), axis=1) < 0.06)
    from sklearn_headmotion.features import read_audio

    arctic = Path(__file__).resolve().parents[1] / "data" / "arctic_a0007.wav"
    speech = read_audio(arctic, sr)
    (onsets,) = speech_onsets([speech], sr=sr)
    assert 1.5 < len(onsets) / (len(speech) / sr) < 10  # syllable-like rates


def test_speech_motion_lag_finds_a_lead_and_a_lag():
    rng = np.random.default_rng(1)
    loudness = np.convolve(rng.normal(size=3000), np.ones(25) / 25, mode="same")
    for shift, expected in [(-25, 0.25), (15, -0.15), (0, 0.0)]:
        speed = np.roll(loudness, shift) + 1.0
        y = [np.column_stack([np.cumsum(speed) / 100, 0 * speed, 0 * speed])]
        profile = speech_motion_lag(y, [loudness], smoothing=0)
        assert profile.peak_lag == pytest.approx(expected, abs=0.011)
        assert profile.lags.shape == profile.correlation.shape == (201,)
    with pytest.raises(ValueError, match="y\\[0\\] has 3000 frames but energy\\[0\\] has 100"):
        speech_motion_lag(y, [loudness[:100]])


def test_speech_motion_lag_equals_a_pearson_correlation_at_every_lag():
    """The running-sum correlations against a direct Pearson r of each lag's overlap,
    with a still stretch (constant speed) and an utterance too short for some lags."""
    rng = np.random.default_rng(3)
    motion = np.cumsum(rng.normal(size=(400, 3)), axis=0)
    motion[100:300] = motion[100]  # still: zero speed over half the frames
    short = np.cumsum(rng.normal(size=(60, 3)), axis=0)
    energy = [rng.normal(size=400) + 40.0, rng.normal(size=60) * 5.0]
    lag = speech_motion_lag([motion, short], energy, max_lag=0.8)
    speeds = head_speed([motion, short])
    expected = []
    for speed, e in zip(speeds, energy):
        n, row = len(speed), []
        for k in np.round(lag.lags * 100).astype(int):
            if n - abs(k) < 3:
                row.append(np.nan)
                continue
            a, b = (speed[: n - k], e[k:]) if k >= 0 else (speed[-k:], e[: n + k])
            row.append(np.corrcoef(a, b)[0, 1])
        expected.append(row)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(np.array(expected), axis=0)
    np.testing.assert_allclose(lag.correlation, mean, rtol=0, atol=1e-12)


def test_motion_diversity():
    rng = np.random.default_rng(2)
    takes = rng.normal(size=(5, 80, 3))
    result = motion_diversity([takes, takes * 2])
    assert result.spread > 0.5 and result.l1 > 0.5
    assert motion_diversity([np.repeat(takes[:1], 3, axis=0)]).spread < 1e-12
    with pytest.raises(ValueError, match=r"takes\[0\] must have shape \(n_takes >= 2"):
        motion_diversity([takes[:1]])


@needs_real_dev
def test_on_real_recordings_head_speed_follows_the_voice_and_the_null_holds():
    from sklearn_headmotion import AudioFeatures, Resampler, load_corpus

    heads, energies = [], []
    for folder in ("hdtf_clips", "cnn_anchor"):
        corpus = load_corpus(REAL_DEV / folder, frame_rate=25, center="utterance")
        heads += corpus.head
        feats = AudioFeatures().fit_transform(corpus.audio)  # 100 frames/s
        energies += Resampler(source_rate=100, target_rate=25).fit_transform(
            [f[:, 12] for f in feats]
        )
    # 20 clips: the noise of one estimate is a few hundredths.
    assert abs(np.mean(_smooth_random_synchrony(heads))) < 0.03
    assert abs(speed_synchrony(heads, [h[::-1] for h in heads], frame_rate=25)) < 0.08
    assert speed_synchrony(heads, heads, frame_rate=25) > 0.5
    profile = speech_motion_lag(heads, energies, frame_rate=25)
    # The head leads the voice (peak at 0-400 ms), and the correlation there is positive.
    assert 0.0 <= profile.peak_lag <= 0.4
    assert profile.correlation.max() > 0.1


def test_speed_synchrony_partners_sampled_only_beyond_max_partners(motion):
    rng = np.random.default_rng(0)
    pred = [t + rng.normal(scale=0.5, size=t.shape) for t in motion]
    every = speed_synchrony(motion, pred, frame_rate=25, average=False)
    # 19 others per utterance: a limit of 19 or more uses them all, whatever the seed.
    for limit, seed in ((19, 1), (50, 2)):
        same = speed_synchrony(
            motion, pred, frame_rate=25, average=False, max_partners=limit, random_state=seed
        )
        np.testing.assert_array_equal(same, every)
    sampled = speed_synchrony(
        motion, pred, frame_rate=25, average=False, max_partners=8, random_state=0
    )
    again = speed_synchrony(
        motion, pred, frame_rate=25, average=False, max_partners=8, random_state=0
    )
    np.testing.assert_array_equal(sampled, again)  # seeded
    assert not np.array_equal(sampled, every)  # another chance level per utterance ...
    assert abs(sampled.mean() - every.mean()) < 0.05  # ... of the same size


def test_speed_synchrony_partners_are_distinct_others():
    from sklearn_headmotion.metrics._timing import _partners

    for i, partners in enumerate(_partners(30, 7, 0)):
        assert len(partners) == len(set(partners)) == 7
        assert i not in partners and all(0 <= j < 30 for j in partners)
