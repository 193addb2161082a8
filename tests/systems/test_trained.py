"""The trained system: one pipeline with its rates, saved and loaded whole."""

import numpy as np
import pytest

from sklearn_headmotion import Resampler, make_talking_head_corpus
from sklearn_headmotion.systems import TrainedSystem, load_model, train_system


@pytest.fixture(scope="module")
def system():
    corpus = make_talking_head_corpus(n_utterances=6, duration=(3, 4), random_state=1)
    return train_system("mlp-paper", corpus, quick=True), corpus


def test_predict_resamples_to_the_asked_frame_rate(system):
    trained, corpus = system
    at_100 = trained.predict(corpus.audio[:2])
    at_25 = trained.predict(corpus.audio[:2], frame_rate=25)
    expected = Resampler(source_rate=100, target_rate=25).fit_transform(at_100)
    for a, b in zip(at_25, expected):
        np.testing.assert_allclose(a, b)
    single = trained.predict(corpus.audio[0], frame_rate=25)
    np.testing.assert_allclose(single, at_25[0])
    with pytest.raises(ValueError, match="frame_rate must be positive"):
        trained.predict(corpus.audio[0], frame_rate=0)


def test_predict_names_the_recording_that_fails(system, tmp_path):
    trained, _ = system
    broken = tmp_path / "broken.wav"
    broken.write_bytes(b"RIFF, not really")
    with pytest.raises(ValueError, match="broken.wav"):
        trained.predict([str(broken)])


def test_save_and_load_round_trip_and_never_replace_silently(system, tmp_path):
    pytest.importorskip("skops")
    trained, corpus = system
    path = tmp_path / "m.skops"
    trained.save(path)
    with pytest.raises(FileExistsError, match="m.skops exists"):
        trained.save(path)
    trained.save(path, overwrite=True)
    loaded = load_model(path)
    assert isinstance(loaded, TrainedSystem) and loaded.sr == trained.sr
    assert (loaded.name, loaded.frame_rate) == ("mlp-paper", 100.0)
    np.testing.assert_array_equal(
        loaded.predict(corpus.audio[0]), trained.predict(corpus.audio[0])
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.skops"]  # no temporaries left


def test_a_stale_temporary_of_a_killed_writer_is_cleaned_on_the_next_write(system, tmp_path):
    import subprocess
    import sys

    trained, _ = system
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    ).stdout.strip()
    stale = tmp_path / f".m.joblib.{dead}-0123456789ab.partial"
    stale.write_bytes(b"half a model")
    foreign = tmp_path / "m.joblib.partial"  # not ours: never touched
    foreign.write_bytes(b"user file")
    trained.save(tmp_path / "m.joblib")
    assert not stale.exists() and foreign.exists()


def test_a_trained_system_samples_takes_and_names_a_system_without_them(small_corpus):
    natural = train_system("natural", small_corpus)
    audio = small_corpus.audio[:2]
    takes = natural.sample(audio, n_samples=2, random_state=0, frame_rate=25)
    again = natural.sample(audio, n_samples=2, random_state=0, frame_rate=25)
    predicted = natural.predict(audio, frame_rate=25)
    for take, same, one in zip(takes, again, predicted):
        assert take.shape == (2, *one.shape)
        np.testing.assert_array_equal(take, same)
        assert not np.allclose(take[0], take[1])
    assert natural.sample(audio[0]).shape[0] == 1
    mlp = train_system("mlp-paper", small_corpus, quick=True)
    with pytest.raises(ValueError, match="'mlp-paper' .* generates one trajectory, not takes"):
        mlp.sample(audio)


def test_train_systems_fits_a_global_variance_variant_once_with_its_twin(monkeypatch):
    from sklearn_headmotion.models import TrajectoryHMMRegressor
    from sklearn_headmotion.systems import train_systems

    fits = []
    real_fit = TrajectoryHMMRegressor.fit
    monkeypatch.setattr(
        TrajectoryHMMRegressor,
        "fit",
        lambda self, *a, **k: fits.append(1) or real_fit(self, *a, **k),
    )
    corpus = make_talking_head_corpus(n_utterances=8, duration=(3, 4), random_state=2)
    trained = train_systems(["hmm-graf4", "hmm-graf4-gv", "mean-pose"], corpus, quick=True)
    assert list(trained) == ["hmm-graf4", "hmm-graf4-gv", "mean-pose"] and len(fits) == 1
    plain, gv = (trained[n].pipeline.steps[-1][1] for n in ("hmm-graf4", "hmm-graf4-gv"))
    assert plain.global_variance is None and gv.global_variance == "generation"
    assert gv.class_models_ is plain.class_models_  # the same fitted model
    motion = [trained[n].predict(corpus.audio[0]) for n in ("hmm-graf4", "hmm-graf4-gv")]
    true_spread = np.mean([h.std(axis=0) for h in corpus.head], axis=0)
    assert np.all(motion[1].std(axis=0) > 2 * motion[0].std(axis=0))
    assert np.all(motion[1].std(axis=0) > 0.4 * true_spread)
    # Alone, a variant is fitted as itself.
    alone = train_systems(["hmm-graf4-gv"], corpus, quick=True)["hmm-graf4-gv"]
    np.testing.assert_allclose(alone.predict(corpus.audio[0]), motion[1])
