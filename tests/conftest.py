"""Shared test settings and fixtures.

``python -m pytest`` runs every test a user needs to trust the package, in a few
minutes. Tests marked ``slow`` (several processes compiling librosa's numba code, long
runs) are skipped unless ``--run-slow`` is given; CI runs them as a second step.
"""

import os

import pytest
import soundfile

from sklearn_headmotion import make_talking_head_corpus
from sklearn_headmotion.cli import main
from sklearn_headmotion.datasets import write_head_csv
from tests.extras import EXTRA_MODULES, require_extra


def pytest_addoption(parser):
    parser.addoption(
        "--run-slow", action="store_true", help="also run the tests marked slow (CI does)"
    )


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "slow: minutes of work; skipped unless --run-slow (run by CI)"
    )
    config.addinivalue_line(
        "markers",
        f"extra(*names): needs these extras of pyproject.toml ({', '.join(EXTRA_MODULES)}); "
        "skipped with the install command where they are missing",
    )


def pytest_runtest_setup(item):
    for marker in item.iter_markers("extra"):
        require_extra(*marker.args)


def pytest_collection_modifyitems(config, items):
    if config.getoption("--run-slow"):
        return
    skip = pytest.mark.skip(reason="slow: run with --run-slow (CI does)")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session", autouse=True)
def feature_cache(tmp_path_factory):
    """The commands' default feature cache in a temporary folder, not the user's."""
    folder = tmp_path_factory.mktemp("feature-cache")
    before = os.environ.get("HEADMOTION_CACHE")
    os.environ["HEADMOTION_CACHE"] = str(folder)
    yield folder
    if before is None:
        del os.environ["HEADMOTION_CACHE"]
    else:
        os.environ["HEADMOTION_CACHE"] = before


@pytest.fixture(scope="session")
def small_corpus():
    """Ten synthetic utterances of 4-5 s, one speaker (read-only: copy before changing)."""
    return make_talking_head_corpus(n_utterances=10, duration=(4, 5), random_state=4)


@pytest.fixture(scope="session")
def corpus_dir(tmp_path_factory, small_corpus):
    """``small_corpus`` as a folder: ``<id>.wav`` and ``<id>.csv`` (25 frames/s)."""
    folder = tmp_path_factory.mktemp("corpus")
    for uid, audio, head in zip(small_corpus.utterance_ids, small_corpus.audio, small_corpus.head):
        soundfile.write(folder / f"{uid}.wav", audio, small_corpus.sr)
        write_head_csv(folder / f"{uid}.csv", head, small_corpus.frame_rate)
    return folder


@pytest.fixture
def corpus_copy(tmp_path, corpus_dir):
    """A writable copy of the shared corpus folder."""
    folder = tmp_path / "corp"
    folder.mkdir()
    for path in corpus_dir.iterdir():
        (folder / path.name).write_bytes(path.read_bytes())
    return folder


@pytest.fixture(scope="session")
def mean_model(corpus_dir, tmp_path_factory):
    """A mean-pose model file trained on ``corpus_dir``."""
    require_extra("secure")
    model = tmp_path_factory.mktemp("model") / "mean.skops"
    argv = ["train", "--corpus", str(corpus_dir), "--model", "mean-pose", "-o", str(model)]
    assert main([*argv, "--quiet"]) == 0
    return model
