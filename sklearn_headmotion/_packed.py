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
import os
import threading
import weakref
import zlib

import numpy as np

from ._files import _temporary_name, _uninterrupted, reserve_space
from ._sequences import LazyRecordings

__all__ = ["PackWriter", "packed_sequences", "read_rows", "write_packed"]

#: The mappings of packed files open in this process, by path and file (a file
#: written again under the same name is mapped anew): one each, kept while any view
#: of it lives.
_OPEN = weakref.WeakValueDictionary()
_OPEN_LOCK = threading.Lock()


def _mapping(path):
    stat = os.stat(path)
    key = (path, stat.st_ino, stat.st_mtime_ns, stat.st_size)
    with _OPEN_LOCK:
        mapped = _OPEN.get(key)
        if mapped is None:
            mapped = np.load(path, mmap_mode="r", allow_pickle=False)
            _OPEN[key] = mapped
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


#: Bytes of a packed file's header: room for any shape, so that it is written last.
_HEADER_BYTES = 128


def _header(n_rows, width):
    """A ``.npy`` (1.0) header of ``_HEADER_BYTES`` for float64 rows of ``width``."""
    text = repr({"descr": "<f8", "fortran_order": False, "shape": (int(n_rows), int(width))})
    body = text.encode("latin1").ljust(_HEADER_BYTES - 11) + b"\n"
    return b"\x93NUMPY\x01\x00" + len(body).to_bytes(2, "little") + body


class PackWriter:
    """Sequences appended one at a time to a packed file, which appears whole at the end.

    The sequences are written as they come (only one is in memory) under a temporary
    name; :meth:`close` writes the header (the count of rows is known then) and renames
    the file into place; an error, or :meth:`discard`, removes the temporary.

    Parameters
    ----------
    path : str or path-like
        The file to write.
    reserve : int, default=0
        Bytes of data to reserve first (a full disk is then an error at once).
    """

    def __init__(self, path, reserve=0):
        self.path = os.fspath(path)
        self._temporary = _temporary_name(self.path)
        self._handle = open(self._temporary, "wb")  # noqa: SIM115 (closed in close/discard)
        self.offsets, self.checksum, self.width = [0], 0, None
        try:
            reserve_space(self._handle, _HEADER_BYTES + int(reserve))
            self._handle.write(bytes(_HEADER_BYTES))
        except BaseException:
            self.discard()
            raise

    def append(self, sequence):
        """Write one sequence (2-D; every one of the same width), converted to float64."""
        data = np.ascontiguousarray(sequence, dtype="<f8")
        if data.ndim != 2 or (self.width is not None and data.shape[1] != self.width):
            raise ValueError(
                f"sequence {len(self.offsets) - 1} has shape {data.shape}; the packed "
                f"sequences are 2-D of one width ({self.width})"
            )
        self.width = data.shape[1]
        raw = data.view(np.uint8).reshape(-1)
        try:
            self._handle.write(raw)
        except BaseException:
            self.discard()
            raise
        self.checksum = zlib.crc32(raw, self.checksum)
        self.offsets.append(self.offsets[-1] + len(data))

    def close(self):
        """Write the header and put the file in place.

        Returns
        -------
        LazyRecordings
            The sequences, read back as views of one mapping of the file.
        """
        try:
            self._handle.seek(0)
            self._handle.write(_header(self.offsets[-1], self.width or 0))
            self._handle.close()
            with _uninterrupted():
                os.replace(self._temporary, self.path)
        except BaseException:
            self.discard()
            raise
        return packed_sequences(self.path, self.offsets)

    def discard(self):
        """Give up: the temporary is removed, nothing is put in place."""
        self._handle.close()
        if os.path.lexists(self._temporary):
            os.remove(self._temporary)


def write_packed(path, sequences, lengths, width):
    """Write ``sequences`` one after another into the ``.npy`` file ``path`` (float64).

    Parameters
    ----------
    path : str or path-like
        The file, replaced in one step when every sequence is written.
    sequences : iterable of ndarray of shape (lengths[i], width)
        The sequences, read one at a time (a generator keeps one in memory).
    lengths : sequence of int
        Their lengths, known before (the file's room is reserved for them).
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
    writer = PackWriter(path, reserve=int(np.sum(lengths, dtype=np.int64)) * int(width) * 8)
    for i, (sequence, length) in enumerate(zip(sequences, lengths)):
        if np.shape(sequence) != (length, width):
            writer.discard()
            raise ValueError(
                f"sequence {i} has shape {np.shape(sequence)}, expected ({length}, {width})"
            )
        writer.append(sequence)
    if len(writer.offsets) - 1 != len(lengths):
        writer.discard()
        raise ValueError(f"{len(writer.offsets) - 1} sequences given, {len(lengths)} announced")
    writer.width = int(width)
    writer.close()
    return np.asarray(writer.offsets, dtype=np.int64), writer.checksum
