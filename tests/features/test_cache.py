"""Lazy corpora and the per-utterance feature cache."""

import librosa
import numpy as np
import pytest
import soundfile
from sklearn.preprocessing import StandardScaler

from sklearn_headmotion import ContextWindow, FrameWise, make_features
from sklearn_headmotion.datasets import (
    LazyRecordings,
    load_corpus,
    make_talking_head_corpus,
    write_head_csv,
)
from sklearn_headmotion.features import cached_features
from sklearn_headmotion.features._audio_files import audio_length, read_audio
from tests.cache_files import entry_files


@pytest.fixture(scope="module")
def mixed_rate_dir(tmp_path_factory):
    """Six utterances: FLAC at 16 kHz and WAV at 44.1 kHz (resampled when read)."""
    folder = tmp_path_factory.mktemp("lazy")
    corpus = make_talking_head_corpus(n_utterances=6, duration=(3, 4), random_state=0)
    for k, (uid, audio, head) in enumerate(zip(corpus.utterance_ids, corpus.audio, corpus.head)):
        if k % 2:
            soundfile.write(
                folder / f"{uid}.wav",
                librosa.resample(audio, orig_sr=16000, target_sr=44100),
                44100,
            )
        else:
            soundfile.write(folder / f"{uid}.flac", audio, 16000)
        write_head_csv(folder / f"{uid}.csv", head, corpus.frame_rate)
    return folder


@pytest.mark.parametrize("center", [None, "utterance"])
def test_lazy_corpus_reads_what_the_eager_one_holds(mixed_rate_dir, center):
    eager = load_corpus(mixed_rate_dir, center=center)
    lazy = load_corpus(mixed_rate_dir, lazy=True, frame_rate=eager.frame_rate, center=center)
    assert isinstance(lazy.audio, LazyRecordings) and len(lazy.head) == len(eager.head)
    assert all(np.array_equal(a, b) for a, b in zip(eager.audio, lazy.audio))
    assert all(np.array_equal(a, b) for a, b in zip(eager.head, lazy.head))
    assert all(np.array_equal(a, b) for a, b in zip(eager.head[2:4], lazy.head.subset([2, 3])))


@pytest.mark.parametrize("center", [None, "utterance"])
def test_lazy_corpus_without_a_frame_rate_takes_the_files(mixed_rate_dir, center):
    eager = load_corpus(mixed_rate_dir, center=center)
    lazy = load_corpus(mixed_rate_dir, lazy=True, center=center)
    assert lazy.frame_rate == eager.frame_rate
    assert all(np.array_equal(a, b) for a, b in zip(eager.head, lazy.head))


def test_lazy_corpus_with_mixed_frame_rates_names_them(mixed_rate_dir, tmp_path):
    from sklearn_headmotion.datasets._loading import MixedFrameRatesError

    for path in mixed_rate_dir.iterdir():
        (tmp_path / path.name).write_bytes(path.read_bytes())
    first = sorted(tmp_path.glob("*.csv"))[0]
    first.unlink()
    write_head_csv(first, load_corpus(mixed_rate_dir).head[0][::2], 12.5)
    with pytest.raises(MixedFrameRatesError, match=rf"{first.name}: 12.5"):
        load_corpus(tmp_path, lazy=True)


def test_audio_length_from_the_header_matches_the_decoded_length(mixed_rate_dir):
    audio = [p for p in sorted(mixed_rate_dir.iterdir()) if p.suffix in (".wav", ".flac")]
    assert len(audio) == 6
    for path in audio:
        assert audio_length(path, 16000) == len(read_audio(path, 16000))


def test_cache_computes_once_and_matches_the_transformer(mixed_rate_dir, tmp_path):
    corpus = load_corpus(mixed_rate_dir, lazy=True, frame_rate=25)
    features = make_features(sr=corpus.sr)
    X = cached_features(features, corpus.audio, tmp_path)
    files = sorted(tmp_path.rglob("*.*"))
    stamps = [f.stat().st_mtime_ns for f in files]
    again = cached_features(features, corpus.audio, tmp_path)
    assert [f.stat().st_mtime_ns for f in sorted(tmp_path.rglob("*.*"))] == stamps
    reference = features.fit_transform(corpus.audio)
    assert all(
        np.array_equal(a, b) and np.array_equal(a, c) for a, b, c in zip(reference, X, again)
    )
    other = cached_features(
        make_features(sr=corpus.sr, include_voicing=True), corpus.audio, tmp_path
    )
    assert other[0].shape[1] == X[0].shape[1] + 3 and len(entry_files(tmp_path)) == 12
    assert not list(tmp_path.rglob(".*.partial"))


def test_cache_refuses_an_unfitted_step_that_learns(mixed_rate_dir, tmp_path):
    from sklearn.pipeline import make_pipeline

    corpus = load_corpus(mixed_rate_dir, lazy=True, frame_rate=25)
    learning = make_pipeline(make_features(sr=corpus.sr), FrameWise(StandardScaler()))
    with pytest.raises(ValueError, match="FrameWise"):
        cached_features(learning, corpus.audio, tmp_path)
    with pytest.raises(FileNotFoundError, match="nope.wav"):
        cached_features(make_features(), [str(tmp_path / "nope.wav")], tmp_path)


def test_short_utterances_share_a_task_and_a_bad_one_is_named(tmp_path, monkeypatch):
    from sklearn_headmotion.features import _cache

    rng = np.random.default_rng(0)
    X = [rng.normal(size=(n, 2)) for n in (30, 40, 25, 50, 35)]
    transformer = ContextWindow(width=1, step=1)
    calls = []
    original = _cache._compute_some
    monkeypatch.setattr(
        _cache, "_compute_some", lambda *a: calls.append(len(a[3])) or original(*a)
    )
    cached = cached_features(transformer, X, tmp_path / "one", n_jobs=1)
    assert calls == [5]  # every utterance in one task: a few kB of input
    assert all(np.array_equal(a, b) for a, b in zip(cached, transformer.fit_transform(X)))
    # Each with a task of its own where the inputs are larger than a task's share.
    monkeypatch.setattr(_cache, "_TASK_BYTES", 1)
    calls.clear()
    cached_features(transformer, X, tmp_path / "own", n_jobs=1)
    assert calls == [1] * 5
    monkeypatch.setattr(_cache, "_TASK_BYTES", 4 * 2**20)
    bad = [*X[:3], np.full((20, 2), np.nan), X[4]]
    with pytest.raises(ValueError, match=r"utterance X\[3\]: .*NaN"):
        cached_features(transformer, bad, tmp_path / "bad", n_jobs=1)
    assert entry_files(tmp_path / "bad") == []  # nothing written for the task that failed
