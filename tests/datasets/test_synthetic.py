import numpy as np
import pytest

from sklearn_headmotion import (
    AudioFeatures,
    RandomHeadRegressor,
    Resampler,
    canonical_correlation,
    sequence_mse,
)
from sklearn_headmotion.datasets import make_talking_head_corpus


@pytest.fixture(scope="module")
def corpus():
    return make_talking_head_corpus(n_utterances=12, duration=(6, 8), random_state=0)


def test_fields_shapes_and_alignment(corpus):
    assert len(corpus.audio) == len(corpus.head) == len(corpus.speakers) == 12
    assert corpus.sr == 16000 and corpus.frame_rate == 25
    for wave, head, g4, f6 in zip(
        corpus.audio, corpus.head, corpus.patterns.graf4.labels, corpus.patterns.fine6.labels
    ):
        assert wave.dtype == np.float32 and np.all(np.isfinite(wave))
        assert head.shape[1] == 3 and np.all(np.isfinite(head))
        assert len(wave) == (len(head) - 1) * corpus.sr // corpus.frame_rate
        assert len(g4) == len(f6) == len(head)
        assert 6 <= (len(head) - 1) / corpus.frame_rate <= 8
    assert corpus.patterns.graf4.classes == ("V", "S", "/", "P")
    assert corpus.patterns.fine6.classes == ("ZZ", "UZ", "ZU", "DZ", "UU", "PA")
    assert list(corpus.utterance_ids[:2]) == ["utt000", "utt001"]


def test_audio_features_align_with_resampled_head(corpus):
    features = AudioFeatures(sr=corpus.sr).fit_transform(corpus.audio[:2])
    head = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head[:2])
    assert [len(f) for f in features] == [len(h) for h in head]


def test_deterministic_for_a_seed():
    a = make_talking_head_corpus(n_utterances=2, duration=(3, 4), random_state=5)
    b = make_talking_head_corpus(n_utterances=2, duration=(3, 4), random_state=5)
    c = make_talking_head_corpus(n_utterances=2, duration=(3, 4), random_state=6)
    np.testing.assert_array_equal(a.audio[1], b.audio[1])
    np.testing.assert_array_equal(a.head[1], b.head[1])
    assert a.head[0].shape != c.head[0].shape or not np.allclose(a.head[0], c.head[0])


def test_speech_like_audio(corpus):
    feats = AudioFeatures(include_voicing=True).fit_transform(corpus.audio[:3])
    for f in feats:
        voiced = f[:, -1] > 0.7
        assert 0.3 < voiced.mean() < 0.9  # voiced nuclei, unvoiced onsets, pauses
        assert 80 < np.exp(np.median(f[voiced, -2])) < 260
        # pauses: energy drops by far more than within speech
        assert np.percentile(f[:, 12], 95) - np.percentile(f[:, 12], 5) > 8


def test_patterns_are_present_and_follow_accents(corpus):
    labels = np.concatenate(corpus.patterns.graf4.labels)
    counts = np.bincount(labels, minlength=4)
    assert np.all(counts > 0) and counts[3] / counts.sum() > 0.5  # P is the most common
    fine = np.bincount(np.concatenate(corpus.patterns.fine6.labels), minlength=6)
    assert np.count_nonzero(fine) >= 5
    # During movements the head moves faster than between them.
    speed = np.concatenate([np.linalg.norm(np.diff(h, axis=0), axis=1) for h in corpus.head])
    moving = np.concatenate([g[1:] for g in corpus.patterns.graf4.labels]) != 3
    assert speed[moving].mean() > 2 * speed[~moving].mean()


def test_speech_carries_real_but_incomplete_information(corpus):
    head, speech = corpus.head, corpus.head_from_speech
    other_mean = np.concatenate([h - s for h, s in zip(head, speech)]).mean(axis=0)
    oracle = [s + other_mean for s in speech]
    scale = np.concatenate(head).std(axis=0)
    mean_pose = RandomHeadRegressor(strategy="mean").fit(head, head).predict(head)
    smooth = RandomHeadRegressor(strategy="smooth", random_state=0).fit(head, head)
    oracle_mse = sequence_mse(head, oracle, scale=scale)
    # Knowing the speech-driven movements beats knowing nothing...
    assert oracle_mse < 0.8 * sequence_mse(head, mean_pose, scale=scale)
    assert canonical_correlation(head, oracle) > canonical_correlation(head, smooth.predict(head))
    # ...but even that oracle leaves a large part of the motion unexplained.
    assert oracle_mse > 0.1


def test_several_speakers_differ():
    corpus = make_talking_head_corpus(
        n_utterances=6, n_speakers=3, duration=(3, 4), random_state=1
    )
    assert sorted(set(corpus.speakers)) == ["spk0", "spk1", "spk2"]
    f0 = [np.exp(np.median(f[:, -1])) for f in AudioFeatures().fit_transform(corpus.audio[:3])]
    assert max(f0) - min(f0) > 5


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"n_utterances": 0}, "n_utterances"),
        ({"n_speakers": 5, "n_utterances": 3}, "n_speakers"),
        ({"duration": (1, 2)}, "duration"),
        ({"sr": 16000, "frame_rate": 30}, "multiple of frame_rate"),
    ],
)
def test_bad_parameters(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        make_talking_head_corpus(**kwargs)
