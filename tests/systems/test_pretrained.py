"""The built-in models of real speech: small, parameters only, rebuilt from the clips."""

import json
from importlib import resources

import numpy as np
import pytest

from sklearn_headmotion import PRETRAINED, TrainedSystem, load_model, load_pretrained
from sklearn_headmotion.cli import main
from sklearn_headmotion.systems._pretrained import (
    MAX_ARRAY_SIZE,
    build_pretrained,
    pretrained_document,
    read_pretrained,
)
from tests.shared_data import (
    REAL_DEV,
    REAL_DEV_VIDEOS,
    assert_rebuilt_as_shipped,
    needs_real_dev,
)


def _shipped(name):
    folder = resources.files("sklearn_headmotion.systems").joinpath("pretrained")
    return json.loads(folder.joinpath(f"{name}.json").read_text())


def _arrays(node):
    """Every list of values in a JSON document."""
    if isinstance(node, list):
        yield node
        for item in node:
            yield from _arrays(item)
    elif isinstance(node, dict):
        for value in node.values():
            yield from _arrays(value)


def test_the_files_are_small_and_hold_parameters_only():
    folder = resources.files("sklearn_headmotion.systems").joinpath("pretrained")
    sizes = [folder.joinpath(f"{name}.json").stat().st_size for name in PRETRAINED]
    assert sum(sizes) < 200_000
    for name in PRETRAINED:
        longest = max(len(values) for values in _arrays(_shipped(name)))
        assert longest <= MAX_ARRAY_SIZE, f"{name}: a list of {longest} values"


@pytest.mark.parametrize("name", PRETRAINED)
def test_a_built_in_model_predicts_and_samples_any_voice(name):
    system = load_pretrained(name)
    assert isinstance(system, TrainedSystem) and system.name == name
    speech = np.random.default_rng(0).uniform(-0.2, 0.2, 3 * 16000)
    motion = system.predict(speech, frame_rate=25)
    assert motion.shape == (76, 3) and np.all(np.isfinite(motion))
    assert np.ptp(motion, axis=0).min() > 0.1  # it moves
    takes = system.sample(speech, n_samples=2, random_state=0, frame_rate=25)
    assert takes.shape == (2, 76, 3) and not np.allclose(takes[0], takes[1])


def test_a_file_wins_over_a_name_and_a_misspelt_name_lists_them(tmp_path, monkeypatch):
    with pytest.raises(ValueError, match="'natral' is not a built-in model.*natural, energy"):
        load_pretrained("natral")
    with pytest.raises(FileNotFoundError, match="natral.*built-in model: natural, energy"):
        load_model("natral")
    assert load_model("natural").name == "natural"
    monkeypatch.chdir(tmp_path)
    load_pretrained("energy-timed").save(tmp_path / "natural", overwrite=False)  # a pickle
    with pytest.raises(
        ValueError, match="natural is not a .skops file, so it is read as a pickle"
    ):
        load_model("natural")  # the file of that name, not the built-in model


def test_a_document_naming_another_type_is_refused():
    document = _shipped("natural")
    document["pipeline"]["params"]["steps"][0]["tuple"][1]["estimator"] = "os.system"
    with pytest.raises(ValueError, match="the type 'os.system' is not built"):
        read_pretrained(document, "a changed file")
    document = _shipped("natural")
    document["format"] = "something else"
    with pytest.raises(ValueError, match="is not a sklearn_headmotion built-in model"):
        read_pretrained(document, "a changed file")


def test_per_frame_data_cannot_be_written_as_a_built_in_model():
    system = load_pretrained("natural")
    system.pipeline[-1].mean_ = np.zeros(10_000)
    with pytest.raises(ValueError, match="10000 values: a built-in model holds parameters"):
        pretrained_document(system, data={})


def test_every_command_that_takes_a_model_takes_a_built_in_name(tmp_path, capsys, corpus_dir):
    wav = str(sorted(corpus_dir.glob("*.wav"))[0])
    assert main(["predict", "natural", wav, "-o", str(tmp_path / "out"), "--quiet"]) == 0
    capsys.readouterr()
    assert (tmp_path / "out" / f"{sorted(corpus_dir.glob('*.wav'))[0].stem}.csv").is_file()
    argv = ["stream", "energy-timed", wav, "--output-format", "csv", "--quiet"]
    assert main(argv) == 0
    assert capsys.readouterr().out.startswith("time_s,")
    assert main(["predict", "natral", wav, "-o", str(tmp_path / "o2")]) == 1
    assert "built-in model: natural, energy-timed" in capsys.readouterr().err
    pytest.importorskip("av")
    argv = ["render", "--audio", wav, "--model", "natural", "--size", "32"]
    assert main([*argv, "-o", str(tmp_path / "n.mp4"), "--quiet"]) == 0
    argv = ["rating-kit", wav, "--system", "natural=natural", "--size", "32", "--quiet"]
    assert main([*argv, "-o", str(tmp_path / "kit")]) == 0


@pytest.mark.slow
@needs_real_dev
@pytest.mark.skipif(not REAL_DEV_VIDEOS.is_dir(), reason="the real videos are not here")
def test_the_shipped_parameters_are_what_the_build_script_gives():
    from sklearn_headmotion.systems._pretrained import _library_versions

    pytest.importorskip("mediapipe")
    built_with = _shipped("natural")["built_with"]
    if built_with != _library_versions():
        # Other versions sum floats in other orders; the order the rhythm's information
        # criterion picks may then differ: the rebuild is checked where it was built.
        pytest.skip(f"built with {built_with}, here {_library_versions()}")
    systems, data = build_pretrained(REAL_DEV, videos=REAL_DEV_VIDEOS)
    for name, system in systems.items():
        rebuilt = json.loads(json.dumps(pretrained_document(system, data=data)))
        shipped = _shipped(name)
        shipped.pop("version"), rebuilt.pop("version")
        assert_rebuilt_as_shipped(shipped, rebuilt, name)


def test_the_training_data_of_a_candidate_balances_speakers_and_kinds():
    from sklearn.utils import Bunch

    from sklearn_headmotion.systems._pretrained import training_data

    seconds = [4, 4, 4, 6, 3, 3]
    corpus = Bunch(
        audio=[np.zeros(16000 * s) for s in seconds],
        head=[np.zeros((25 * s, 3)) for s in seconds],
        speakers=["a/one", "a/one", "a/one", "a/two", "videos/v", "videos/v"],
        sr=16000,
        frame_rate=25.0,
    )
    every = training_data(corpus, "every recording", None)
    assert every.speakers == corpus.speakers
    capped = training_data(corpus, "every recording", 8.0)
    assert capped.speakers == ["a/one", "a/one", "a/two", "videos/v", "videos/v"]
    assert [len(a) / 16000 for a in capped.audio] == [4, 4, 6, 3, 3]
    # At least one clip of each speaker, however long.
    assert training_data(corpus, "every recording", 1.0).speakers == ["a/one", "a/two", "videos/v"]
    assert training_data(corpus, "clips with pose", None).speakers == corpus.speakers[:4]
