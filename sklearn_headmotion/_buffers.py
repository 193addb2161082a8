"""Arrays of a corpus's size that live in files mapped into memory, not in memory.

A model that must see every training frame each epoch (the networks trained by SCG,
the HMMs' EM) keeps one copy of its frames, scaled or rearranged. Above
:data:`SPILL_BYTES`, :func:`frame_buffer` makes that copy a memory-mapped file in the
temporary folder (``TMPDIR``), removed from the folder at once: the operating system
keeps as much of it in memory as there is room for and reads the rest from disk, and
the space is freed when the array is. Smaller arrays are ordinary ones; the values are
the same either way.
"""

import os
import tempfile

import numpy as np

__all__ = ["SPILL_BYTES", "frame_buffer", "spilled_copy"]

#: Bytes above which :func:`frame_buffer` maps a file instead of allocating memory.
SPILL_BYTES = 64 * 2**20


def frame_buffer(shape, dtype=np.float64):
    """An uninitialised array of ``shape``: in memory, or in a mapped file when large.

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
    if int(np.prod(shape)) * dtype.itemsize <= SPILL_BYTES:
        return np.empty(shape, dtype=dtype)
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
