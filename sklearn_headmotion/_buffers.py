"""Arrays of a corpus's size that live in files mapped into memory, not in memory.

A model that must see every training frame each epoch (the networks trained by SCG,
the HMMs' EM) keeps one copy of its frames, scaled or rearranged. The buffers of a
process hold at most :data:`SPILL_BYTES` in memory together; past that,
:func:`frame_buffer` makes the copy a memory-mapped file in the temporary folder
(``TMPDIR``), removed from the folder at once: the operating system keeps as much of it
in memory as there is room for and reads the rest from disk, and the space is freed
when the array is. The values are the same either way.
"""

import os
import tempfile
import threading
import weakref

import numpy as np

__all__ = ["SPILL_BYTES", "frame_buffer", "spilled_copy"]

#: Bytes of buffers that a process keeps in memory at once; beyond, they map files.
SPILL_BYTES = 64 * 2**20

_held = {"bytes": 0}
_lock = threading.Lock()


def _release(n_bytes):
    with _lock:
        _held["bytes"] -= n_bytes


def frame_buffer(shape, dtype=np.float64):
    """An uninitialised array: in memory within :data:`SPILL_BYTES`, else in a mapped file.

    Parameters
    ----------
    shape : tuple of int
        The array's shape.
    dtype : dtype, default=np.float64
        Its type.

    Returns
    -------
    ndarray or numpy.memmap
    """
    dtype = np.dtype(dtype)
    n_bytes = int(np.prod(shape)) * dtype.itemsize
    with _lock:
        in_memory = _held["bytes"] + n_bytes <= SPILL_BYTES
        if in_memory:
            _held["bytes"] += n_bytes
    if in_memory:
        array = np.empty(shape, dtype=dtype)
        weakref.finalize(array, _release, n_bytes)
        return array
    handle, path = tempfile.mkstemp(prefix="headmotion-frames-", suffix=".npy")
    os.close(handle)
    try:
        return np.lib.format.open_memmap(path, mode="w+", dtype=dtype, shape=shape)
    finally:
        os.remove(path)  # the mapping keeps the data until the array is freed


def spilled_copy(array):
    """A C-contiguous copy of ``array`` made by :func:`frame_buffer`."""
    out = frame_buffer(array.shape, array.dtype)
    out[...] = array
    return out
