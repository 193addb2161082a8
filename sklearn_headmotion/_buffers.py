"""Arrays of a corpus's size that live in files mapped into memory, not in memory.

A model that must see every training frame each epoch (the networks trained by SCG,
the HMMs' EM) keeps one copy of its frames, scaled or rearranged. The buffers of a
process hold at most :data:`SPILL_BYTES` in memory together; past that,
:func:`frame_buffer` makes the copy a memory-mapped file in the temporary folder
(``TMPDIR``), removed from the folder at once: the operating system keeps as much of it
in memory as there is room for and reads the rest from disk, and the space is freed
when the array is. The values are the same either way.
"""

import mmap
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
    ndarray
        In memory, or backed by a file mapped into memory.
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
    return _mapped_array(shape, dtype, n_bytes)


def _mapped_array(shape, dtype, n_bytes):
    """An array in a file mapped into memory, the file removed from its folder at once.

    The mapping is a plain ``mmap``, not a :class:`numpy.memmap`: joblib sends a
    ``numpy.memmap`` to its workers by file name, which a removed file no longer has,
    and sends this array as any other (by value, or through its own mapped files).
    """
    with tempfile.TemporaryFile(prefix="headmotion-frames-") as handle:
        size = max(n_bytes, 1)
        try:
            # Reserved now, so that a full disk is an error here, not a crash on a write.
            os.posix_fallocate(handle.fileno(), 0, size)
        except OSError as err:
            raise OSError(
                err.errno,
                f"No room for a {n_bytes / 2**20:.0f} MiB training buffer in the temporary "
                f"folder {tempfile.gettempdir()!r} ({err.strerror}); set TMPDIR to a folder "
                "on a disk with more space",
            ) from err
        mapping = mmap.mmap(handle.fileno(), size)
    return np.frombuffer(mapping, dtype=dtype, count=int(np.prod(shape))).reshape(shape)


def spilled_copy(array):
    """A C-contiguous copy of ``array`` made by :func:`frame_buffer`."""
    out = frame_buffer(array.shape, array.dtype)
    out[...] = array
    return out
