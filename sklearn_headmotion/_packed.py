"""Sequences of equal width stored one after another in one ``.npy`` file, read as views.

A corpus's features are thousands of short arrays. Memory-mapped one file each, they
cost a process one mapping per utterance, and Linux stops a process at
``vm.max_map_count`` mappings (65,530 by default): about 30,000 utterances of features
and motion. Packed into one file (the frames of every utterance one after another, and
where each starts), they cost one mapping however many utterances a process reads: a
:class:`~sklearn_headmotion.datasets.LazyRecordings` over the file reads each as a view
of that mapping, and travels to parallel workers as the file's name and the bounds.

:func:`write_packed` writes such a file whole or not at all, its room reserved first and
its data written in order, never through a memory map (a mapped write to a sparse
file's missing room is SIGBUS): a full disk is an ``OSError`` with its reason.
"""

import functools
import io
import os
import threading
import weakref
import zlib

import numpy as np

from ._files import _temporary_name, _uninterrupted, reserve_space
from ._sequences import LazyRecordings

__all__ = ["packed_sequences", "read_rows", "write_packed"]

#: The mappings of packed files open in this process, by path: one each, kept while
#: any view of it lives.
_OPEN = weakref.WeakValueDictionary()
_OPEN_LOCK = threading.Lock()


def _mapping(path):
    with _OPEN_LOCK:
        mapped = _OPEN.get(path)
        if mapped is None:
            mapped = np.load(path, mmap_mode="r", allow_pickle=False)
            _OPEN[path] = mapped
    return mapped


def read_rows(path, bounds):
    """Rows ``bounds[0]:bounds[1]`` of the packed file ``path``: a read-only view of the
    process's one mapping of it."""
    start, stop = bounds
    return _mapping(path)[int(start) : int(stop)]


def packed_sequences(path, offsets):
    """The sequences of a packed file, read lazily as views of one mapping.

    Parameters
    ----------
    path : str or path-like
        The file, as :func:`write_packed` wrote it.
    offsets : sequence of int
        Where each sequence starts, and the end of the last one.

    Returns
    -------
    LazyRecordings
        One item per sequence; slicing and subsets stay lazy.
    """
    offsets = [int(o) for o in offsets]
    bounds = list(zip(offsets[:-1], offsets[1:]))
    return LazyRecordings(functools.partial(read_rows, os.fspath(path)), bounds)


def _header(n_rows, width):
    header = io.BytesIO()
    info = {"descr": "<f8", "fortran_order": False, "shape": (int(n_rows), int(width))}
    np.lib.format.write_array_header_1_0(header, info)
    return header.getvalue()


def write_packed(path, sequences, lengths, width):
    """Write ``sequences`` one after another into the ``.npy`` file ``path`` (float64).

    Parameters
    ----------
    path : str or path-like
        The file, replaced in one step when every sequence is written.
    sequences : iterable of ndarray of shape (lengths[i], width)
        The sequences, read one at a time (a generator keeps one in memory).
    lengths : sequence of int
        Their lengths, known before (the file's header holds the total).
    width : int
        Their common number of columns.

    Returns
    -------
    offsets : ndarray of int64
        Where each sequence starts, and the end of the last one.
    checksum : int
        CRC-32 of the data written (as ``zlib.crc32`` of the whole array's bytes).

    Raises
    ------
    OSError
        The disk is full (``errno.ENOSPC``; nothing half-written is kept) or the folder
        cannot be written.
    ValueError
        A sequence has another shape than announced.
    """
    path = os.fspath(path)
    offsets = np.concatenate([[0], np.cumsum(lengths, dtype=np.int64)]).astype(np.int64)
    header = _header(offsets[-1], width)
    temporary = _temporary_name(path)
    checksum = 0
    try:
        with open(temporary, "wb") as handle:
            reserve_space(handle, len(header) + int(offsets[-1]) * int(width) * 8)
            handle.write(header)
            count = 0
            for count, (sequence, length) in enumerate(zip(sequences, lengths), start=1):
                data = np.ascontiguousarray(sequence, dtype="<f8")
                if data.shape != (length, width):
                    raise ValueError(
                        f"sequence {count - 1} has shape {data.shape}, expected "
                        f"({length}, {width})"
                    )
                raw = data.view(np.uint8).reshape(-1)
                checksum = zlib.crc32(raw, checksum)
                handle.write(raw)
            if count != len(lengths):
                raise ValueError(f"{count} sequences given, {len(lengths)} announced")
        with _uninterrupted():
            os.replace(temporary, path)
    finally:
        if os.path.lexists(temporary):
            os.remove(temporary)
    return offsets, checksum
