"""Model files: the exact trust list, refused types, pickles only when asked."""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from sklearn.pipeline import Pipeline, make_pipeline

from sklearn_headmotion import ContextWindow, Resampler, make_features, make_system
from sklearn_headmotion.systems import SYSTEMS, TrainedSystem, load_model, train_system
from sklearn_headmotion.systems._model_files import FORMER_TYPES, TRUSTED_TYPES, TYPE_ALIASES

sio = pytest.importorskip("skops.io")


@pytest.fixture(scope="module")
def tiny_corpus():
    from sklearn_headmotion import make_talking_head_corpus

    return make_talking_head_corpus(n_utterances=6, duration=(3, 4), random_state=0)


def _written_types(estimator, corpus, tmp_path, name):
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    pipeline = Pipeline([*make_features(sr=corpus.sr).steps, ("model", estimator)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # classes dropped on a tiny corpus
        pipeline.fit(corpus.audio, y)
    path = tmp_path / f"{name}.skops"
    TrainedSystem(pipeline, name=name, sr=corpus.sr).save(path)
    return set(sio.get_untrusted_types(file=path))


def test_the_trust_list_is_exactly_what_the_package_writes(tiny_corpus, tmp_path):
    written = set()
    for name in SYSTEMS:
        model = make_system(name, random_state=0, quick=True)
        written |= _written_types(model, tiny_corpus, tmp_path, name)
    # The alternatives of the systems' parameters: one and several Gaussians per HMM
    # state, and the network's other activations.
    for n_mix in (1, 3):
        hmm = make_system("hmm-graf4", random_state=0, quick=True).set_params(n_mix=n_mix)
        written |= _written_types(hmm, tiny_corpus, tmp_path, f"hmm{n_mix}")
    for activation in ("logistic", "relu"):
        mlp = make_system("mlp-paper", random_state=0, quick=True)
        mlp.set_params(activation=activation, max_iter=2)
        written |= _written_types(mlp, tiny_corpus, tmp_path, activation)
    # A context stacked before the network (as mlp-context was built before the network
    # read its context itself).
    stacked = make_pipeline(ContextWindow(width=1, step=1), make_system("mlp-paper", quick=True))
    written |= _written_types(stacked, tiny_corpus, tmp_path, "stacked")
    assert written <= TRUSTED_TYPES, f"written but not trusted: {written - TRUSTED_TYPES}"
    # Beyond what is written today, only the old paths of classes that moved and the
    # classes that earlier versions wrote.
    unwritten = TRUSTED_TYPES - written
    assert unwritten == set(TYPE_ALIASES) | FORMER_TYPES, f"trusted but never written: {unwritten}"
    assert not FORMER_TYPES & written
    assert set(TYPE_ALIASES.values()) <= written
    assert not any(name.endswith(".") or name.endswith("*") for name in TRUSTED_TYPES)


class _Payload:
    """An object whose unpickling would call a function of a trusted package."""

    def __init__(self, function):
        self.function = function

    def __reduce__(self):
        return (self.function, ("open('pwned.txt', 'w').write('x')", {}))


@pytest.mark.parametrize(
    "dangerous",
    [
        "numpy.testing._private.utils.runstring",
        "sklearn.utils._testing.assert_run_python_script_without_output",
    ],
)
def test_a_file_naming_a_function_of_a_trusted_package_is_refused(
    dangerous, tmp_path, monkeypatch
):
    import importlib

    module, _, function = dangerous.rpartition(".")
    path = tmp_path / "evil.skops"
    content = {
        "format": "sklearn_headmotion.model/1",
        "pipeline": getattr(importlib.import_module(module), function),
    }
    sio.dump(content, path)
    assert dangerous in sio.get_untrusted_types(file=path)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match=f"refused.*{dangerous}|{dangerous}.*refused"):
        load_model(path)


def test_an_object_of_a_foreign_type_is_refused_before_it_is_built(tmp_path, monkeypatch):
    from numpy.testing._private.utils import runstring

    path = tmp_path / "evil.skops"
    sio.dump({"format": "sklearn_headmotion.model/1", "pipeline": _Payload(runstring)}, path)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match="_Payload"):
        load_model(path)
    assert not (tmp_path / "pwned.txt").exists()


def test_pickles_need_an_explicit_opt_in(tiny_corpus, tmp_path):
    system = train_system("mean-pose", tiny_corpus)
    path = system.save(tmp_path / "mean.joblib")
    with pytest.raises(ValueError, match="trust_pickle=True"):
        load_model(path)
    loaded = load_model(path, trust_pickle=True)
    np.testing.assert_array_equal(
        loaded.predict(tiny_corpus.audio[0]), system.predict(tiny_corpus.audio[0])
    )


@pytest.mark.parametrize(
    "fields, message",
    [
        ({"pipeline": None}, "the model file has no sr, frame_rate, model"),
        ({"pipeline": 3, "sr": 16000, "frame_rate": 100.0, "model": "x"}, "cannot predict"),
        ({"sr": -1, "frame_rate": 100.0, "model": "x"}, "sr must be a positive"),
        ({"sr": 16000, "frame_rate": float("nan"), "model": "x"}, "frame_rate must be"),
    ],
)
def test_a_bundle_with_missing_or_wrong_fields_is_named(tiny_corpus, tmp_path, fields, message):
    system = train_system("mean-pose", tiny_corpus)
    content = {"format": "sklearn_headmotion.model/1", "pipeline": system.pipeline, **fields}
    if content["pipeline"] is None:
        del content["pipeline"]
        content = {"format": content["format"], "pipeline": system.pipeline}
    path = tmp_path / "bad.skops"
    sio.dump(content, path)
    with pytest.raises(ValueError, match=message):
        load_model(path)


def test_not_a_model_file(tmp_path):
    path = tmp_path / "junk.skops"
    path.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="is not a sklearn_headmotion model file"):
        load_model(path)
    sio.dump({"format": "other"}, path)
    with pytest.raises(ValueError, match="is not a sklearn_headmotion model file"):
        load_model(path)
    with pytest.raises(FileNotFoundError, match="model file not found"):
        load_model(tmp_path / "none.skops")


OLD_FILES = Path(__file__).resolve().parents[1] / "data" / "model_files_0.1.0.dev0"


@pytest.mark.parametrize(
    "name", ["natural.skops", "energy-timed.skops", "energy-timed.pkl", "builtin-natural.json"]
)
def test_model_files_of_0_1_0_dev0_load_and_predict_the_same_poses(name):
    if name.endswith(".skops"):
        pytest.importorskip("skops")
    speech = OLD_FILES.parent / "arctic_a0007.wav"
    expected = np.load(OLD_FILES / "poses.npz")[name]
    if name.endswith(".json"):
        from sklearn_headmotion.systems._pretrained import read_pretrained

        document = json.loads((OLD_FILES / name).read_text())
        assert "models._timed." in json.dumps(document)  # the old type path
        system = read_pretrained(document, name)
    else:
        system = load_model(OLD_FILES / name, trust_pickle=name.endswith(".pkl"))
    model = system.pipeline.steps[-1][1]
    assert type(model).__module__ in (
        "sklearn_headmotion.models._timed_motion",
        "sklearn_headmotion.models._energy_timed",
    )
    # The same poses up to rounding: another machine's BLAS and SIMD paths sum in another
    # order (differences of about 1e-13 relative), while a change of behaviour moves the
    # angles by far more than 1e-9 degrees.
    np.testing.assert_allclose(system.predict(speech), expected, rtol=1e-9, atol=1e-9)


def test_a_moved_type_is_trusted_only_by_its_exact_old_path():
    from sklearn_headmotion.systems._model_files import TRUSTED_TYPES, TYPE_ALIASES

    for old, new in TYPE_ALIASES.items():
        assert old in TRUSTED_TYPES and new in TRUSTED_TYPES
    assert "sklearn_headmotion.models._timed" not in TRUSTED_TYPES
