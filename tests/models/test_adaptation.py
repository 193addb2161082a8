"""Speaker adaptation: a multi-speaker model shrunk towards one speaker's own fit."""

import numpy as np
import pytest
from sklearn.utils import Bunch

from sklearn_headmotion import TimedMotionRegressor, amplitude_ratio, train_system
from sklearn_headmotion.cli import main
from sklearn_headmotion.datasets import write_head_csv
from tests.models.test_timed import _nodding_corpus


@pytest.fixture(scope="module")
def prior_and_speaker():
    X, y = _nodding_corpus(n_utterances=10)
    prior = TimedMotionRegressor(energy_column=0, random_state=0).fit(X[:6], y[:6])
    # The speaker moves three times as much as the prior's speakers, around another posture.
    speaker = [3 * h + np.array([5.0, -2.0, 1.0]) for h in y[6:]]
    return prior, X[6:], speaker


def test_the_weight_of_the_speaker_grows_with_the_data(prior_and_speaker):
    prior, X, y = prior_and_speaker
    none = prior.adapt(X, y, prior_seconds=1e9, random_state=0)
    alone = prior.adapt(X, y, prior_seconds=0.0, random_state=0)
    own = TimedMotionRegressor(energy_column=0, random_state=0).fit(X, y)
    np.testing.assert_allclose(none.intensity_coef_, prior.intensity_coef_, rtol=1e-4)
    np.testing.assert_allclose(none.mean_, prior.mean_, rtol=1e-4)
    np.testing.assert_allclose(alone.intensity_coef_, own.intensity_coef_)
    np.testing.assert_allclose(alone.mean_, own.mean_)
    half = prior.adapt(X, y, prior_seconds=alone.adaptation_seconds_, random_state=0)
    assert half.adaptation_weight_ == pytest.approx(0.5)
    np.testing.assert_allclose(half.mean_, (own.mean_ + prior.mean_) / 2)


def test_the_adapted_takes_move_like_the_speaker(prior_and_speaker):
    prior, X, y = prior_and_speaker
    adapted = prior.adapt(X, y, random_state=0)
    before = amplitude_ratio(y, prior.predict(X))
    after = amplitude_ratio(y, adapted.predict(X))
    assert before < 0.5 and abs(np.log(after)) < abs(np.log(before))


def test_adapting_leaves_the_prior_alone_and_is_reproducible(prior_and_speaker):
    prior, X, y = prior_and_speaker
    coef, take = prior.intensity_coef_.copy(), prior.predict(X[:1])[0]
    a = prior.adapt(X, y, random_state=3)
    b = prior.adapt(X, y, random_state=3)
    np.testing.assert_array_equal(prior.intensity_coef_, coef)
    np.testing.assert_array_equal(prior.predict(X[:1])[0], take)
    np.testing.assert_array_equal(a.predict(X[:1])[0], b.predict(X[:1])[0])
    assert a is not prior and not hasattr(prior, "adaptation_seconds_")


def test_bad_adaptation_data_are_named(prior_and_speaker):
    prior, X, y = prior_and_speaker
    with pytest.raises(ValueError, match=r"hold 3.0 s of speech; at least 5 s are needed"):
        prior.adapt([X[0][:300]], [y[0][:300]])
    with pytest.raises(ValueError, match=r"y\[1\] has 30 frames .*at least 0.52 s"):
        prior.adapt([X[0], X[1][:30]], [y[0], y[1][:30]])
    with pytest.raises(ValueError, match="X\\[0\\] has 2 features; the model was fitted on 1"):
        prior.adapt([np.hstack([x, x]) for x in X], y)
    with pytest.raises(ValueError, match="y\\[0\\] has 2 angles; the model predicts 3"):
        prior.adapt(X, [h[:, :2] for h in y])
    with pytest.raises(ValueError, match="X\\[0\\] has 1000 frames but y\\[0\\] has 900"):
        prior.adapt(X, [h[:900] for h in y])
    smooth = TimedMotionRegressor(energy_column=0, rhythm="smooth", random_state=0)
    with pytest.raises(ValueError, match="adapt needs a model with rhythm='ar'"):
        smooth.fit(X, y).adapt(X, y)


def _corpus_folder(folder, corpus, seconds=None):
    import soundfile

    folder.mkdir()
    for k, (audio, head) in enumerate(zip(corpus.audio, corpus.head)):
        n = len(head) if seconds is None else int(seconds * corpus.frame_rate)
        soundfile.write(
            folder / f"u{k}.wav", audio[: int((n - 1) * corpus.sr / corpus.frame_rate)], corpus.sr
        )
        write_head_csv(folder / f"u{k}.csv", head[:n], corpus.frame_rate)
    return folder


def test_systems_that_cannot_adapt_name_those_that_can(small_corpus):
    system = train_system("energy-timed", small_corpus)
    with pytest.raises(
        ValueError, match="cannot adapt to a speaker; the systems that can: natural"
    ):
        system.adapt(small_corpus)


@pytest.mark.extra("secure")
def test_the_adapt_command(small_corpus, tmp_path, capsys):
    corpus = Bunch(**{k: small_corpus[k] for k in ("audio", "head", "sr", "frame_rate")})
    folder = _corpus_folder(tmp_path / "me", corpus)
    out = tmp_path / "me.skops"
    argv = ["adapt", "natural", "--corpus", str(folder), "-o", str(out), "--quiet"]
    assert main(argv) == 0
    assert "adapted on" in capsys.readouterr().out and out.is_file()
    assert main(argv) == 1
    assert "not replaced without --overwrite" in capsys.readouterr().err
    assert main(["predict", str(out), str(folder / "u0.wav"), "-o", str(tmp_path / "p")]) == 0
    short = _corpus_folder(
        tmp_path / "short",
        Bunch(**{**corpus, "audio": corpus.audio[:1], "head": corpus.head[:1]}),
        seconds=3,
    )
    argv = ["adapt", "natural", "--corpus", str(short), "-o", str(tmp_path / "s.skops")]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "s of speech; at least 5 s are needed" in err and "Traceback" not in err
    assert main([*argv[:-2], "-o", str(tmp_path / "s.skops"), "--prior-seconds", "-1"]) == 1
    assert "--prior-seconds must be" in capsys.readouterr().err
