"""Corpus-sized training copies in mapped files: the same fits as in memory."""

import os

import numpy as np
import pytest

from sklearn_headmotion import _buffers, make_features, make_talking_head_corpus
from sklearn_headmotion.features import Resampler
from sklearn_headmotion.systems import make_system


def test_a_large_buffer_is_a_mapped_file_already_unlinked(monkeypatch):
    monkeypatch.setattr(_buffers, "SPILL_BYTES", 100)
    small = _buffers.frame_buffer((3, 4))
    large = _buffers.frame_buffer((100, 4), np.float32)
    assert not isinstance(small, np.memmap) and isinstance(large, np.memmap)
    assert large.dtype == np.float32 and not os.path.exists(large.filename)
    large[:] = 1.5
    assert float(large.sum()) == 600.0


@pytest.fixture(scope="module")
def features():
    corpus = make_talking_head_corpus(n_utterances=8, duration=(3, 4), random_state=2)
    X = make_features().fit_transform(corpus.audio)
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    return X, y


@pytest.mark.parametrize("name", ["mlp-paper", "mlp-context", "hmm-graf4"])
def test_systems_fit_the_same_bits_from_mapped_buffers(name, features, monkeypatch):
    X, y = features
    in_memory = make_system(name, random_state=0, quick=True).fit(X[:6], y[:6])
    monkeypatch.setattr(_buffers, "SPILL_BYTES", 1000)
    spilled = make_system(name, random_state=0, quick=True).fit(X[:6], y[:6])
    for a, b in zip(spilled.predict(X[6:]), in_memory.predict(X[6:])):
        np.testing.assert_array_equal(a, b)


def test_buffers_in_memory_share_one_budget(monkeypatch):
    import gc

    monkeypatch.setattr(_buffers, "SPILL_BYTES", 8000)
    monkeypatch.setattr(_buffers, "_held", {"bytes": 0})  # whatever earlier tests hold
    first = _buffers.frame_buffer((500,))  # 4000 bytes
    second = _buffers.frame_buffer((500,))  # 8000 in all: still in memory
    third = _buffers.frame_buffer((500,))  # over the budget: a mapped file
    assert not isinstance(first, np.memmap) and not isinstance(second, np.memmap)
    assert isinstance(third, np.memmap)
    del first
    gc.collect()
    assert not isinstance(_buffers.frame_buffer((500,)), np.memmap)  # its bytes are free
