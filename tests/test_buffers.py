"""Corpus-sized training copies in mapped files: the same fits as in memory."""

import mmap
import os
import tempfile

import numpy as np
import pytest

from sklearn_headmotion import _buffers, make_features, make_talking_head_corpus
from sklearn_headmotion.features import Resampler
from sklearn_headmotion.systems import make_system


def _mapped(array):
    """Whether ``array``'s memory is a mapped file."""
    while array is not None and not isinstance(array, mmap.mmap):
        array = getattr(array, "base", None) if isinstance(array, np.ndarray) else array.obj
    return array is not None


def _open_temporary_files():
    """The files in the temporary folder that this process holds open, as /proc says."""
    folder = os.path.realpath(tempfile.gettempdir())
    found = []
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
        if target.startswith(folder) and "headmotion-frames" in target:
            found.append(target)
    return found


@pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="reads /proc")
def test_a_large_buffer_is_a_mapped_file_already_unlinked(monkeypatch):
    monkeypatch.setattr(_buffers, "SPILL_BYTES", 100)
    small = _buffers.frame_buffer((3, 4))
    large = _buffers.frame_buffer((100, 4), np.float32)
    assert not _mapped(small) and _mapped(large)
    assert large.dtype == np.float32 and large.shape == (100, 4)
    assert _open_temporary_files() == []  # no file left in the folder, none held open
    large[:] = 1.5
    assert float(large.sum()) == 600.0


def test_a_mapped_buffer_reaches_joblib_workers(monkeypatch):
    # joblib sends a numpy.memmap by file name; a buffer whose file is already removed
    # must travel as an ordinary array.
    from joblib import Parallel, delayed

    monkeypatch.setattr(_buffers, "SPILL_BYTES", 100)
    large = _buffers.spilled_copy(np.arange(300_000, dtype=np.float64).reshape(-1, 3))
    assert _mapped(large)
    sums = Parallel(n_jobs=2, backend="loky")(delayed(np.sum)(large) for _ in range(2))
    assert sums == [float(np.arange(300_000).sum())] * 2


def test_a_full_temporary_folder_is_an_error_naming_it(monkeypatch):
    import errno

    def no_room(fd, offset, length):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(_buffers, "SPILL_BYTES", 100)
    monkeypatch.setattr(os, "posix_fallocate", no_room)
    with pytest.raises(OSError, match=r"No room for a .* MiB training buffer .* TMPDIR"):
        _buffers.frame_buffer((1000, 3))


@pytest.fixture(scope="module")
def features():
    corpus = make_talking_head_corpus(n_utterances=8, duration=(3, 4), random_state=2)
    X = make_features().fit_transform(corpus.audio)
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    return X, y


@pytest.mark.parametrize(
    ("name", "n_jobs"),
    [("mlp-paper", None), ("mlp-context", None), ("hmm-graf4", None), ("hmm-graf4", 2)],
)
def test_systems_fit_the_same_bits_from_mapped_buffers(name, n_jobs, features, monkeypatch):
    X, y = features
    # The same n_jobs both ways: workers run one BLAS thread, which may round otherwise.
    in_memory = make_system(name, random_state=0, n_jobs=n_jobs, quick=True).fit(X[:6], y[:6])
    monkeypatch.setattr(_buffers, "SPILL_BYTES", 1000)
    # With n_jobs=2 the HMM classes' mapped training matrices go to worker processes.
    spilled = make_system(name, random_state=0, n_jobs=n_jobs, quick=True).fit(X[:6], y[:6])
    for a, b in zip(spilled.predict(X[6:]), in_memory.predict(X[6:])):
        np.testing.assert_array_equal(a, b)


def test_buffers_in_memory_share_one_budget(monkeypatch):
    import gc

    monkeypatch.setattr(_buffers, "SPILL_BYTES", 8000)
    monkeypatch.setattr(_buffers, "_held", {"bytes": 0})  # whatever earlier tests hold
    first = _buffers.frame_buffer((500,))  # 4000 bytes
    second = _buffers.frame_buffer((500,))  # 8000 in all: still in memory
    third = _buffers.frame_buffer((500,))  # over the budget: a mapped file
    assert not _mapped(first) and not _mapped(second)
    assert _mapped(third)
    del first
    gc.collect()
    assert not _mapped(_buffers.frame_buffer((500,)))  # its bytes are free
