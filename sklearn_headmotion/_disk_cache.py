"""The package's one on-disk cache: keyed, versioned entries written whole or not at all.

Every cache of the package (the features of :func:`~sklearn_headmotion.features.
cached_features`, a corpus's features, motion and onsets of
:func:`~sklearn_headmotion.systems.cache_corpus`, the poses of tracked videos) is a
:class:`DiskCache`: an entry is a few named arrays in one file, named by a key that
:func:`entry_key` makes from the inputs' identity (:func:`identity`: a hash of a file's
content, or an array's bytes), the settings, the package's version and
:data:`CACHE_FORMAT`, so a changed input or setting never reads a stale entry. Entries
sit in 256 subfolders (the key's first two characters), so that no folder holds a whole
large corpus's files.

An entry is written under a unique temporary name and renamed into place, so an
interrupted run leaves no half-written file and two processes sharing a folder write
identical files under their own names; nothing lists the folder, so a write costs the
same however many entries it holds. It holds the checksums of its arrays: an entry that
is not there, not readable or not as written counts as missing (a damaged one with a
warning) and is computed again.

A corpus read back is one array of each entry packed into one file
(:meth:`DiskCache.packed`, itself an entry keyed by the entries it holds): a process
maps that file once, so the mappings it holds do not grow with the utterance count
(Linux allows 65,530 by default).
"""

import errno
import hashlib
import io
import math
import os
import warnings
import zlib
from pathlib import Path

import numpy as np

from ._files import (
    _temporary_name,
    _uninterrupted,
    is_no_space,
    no_space_error,
    remove_stale_temporaries,
    reserve_space,
)
from ._packed import packed_sequences, write_packed
from ._version import __version__

__all__ = [
    "CACHE_ENV",
    "CACHE_FORMAT",
    "CONTENT_ENV",
    "DiskCache",
    "check_cache_folder",
    "default_cache_folder",
    "entry_key",
    "identity",
]

#: The environment variable naming the default cache folder.
CACHE_ENV = "HEADMOTION_CACHE"
#: The layout of the entries (bump on a change: every older entry is computed again).
CACHE_FORMAT = 4


def default_cache_folder():
    """The cache folder used when none is given.

    ``$HEADMOTION_CACHE`` if set, else ``sklearn-headmotion/features`` in
    ``$XDG_CACHE_HOME`` (``~/.cache`` when unset), as other tools keep their caches.

    Returns
    -------
    Path
    """
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "sklearn-headmotion" / "features"


def check_cache_folder(folder, flag="--cache"):
    """Create ``folder`` if needed and check that files can be written there.

    Parameters
    ----------
    folder : str or path-like
        The cache folder.
    flag : str, default="--cache"
        The option that chose it, named in the error.

    Raises
    ------
    OSError
        The folder cannot be created or written (the message names it and ``flag``).
    """
    folder = Path(folder)
    try:
        if folder.exists() and not folder.is_dir():
            raise NotADirectoryError(errno.ENOTDIR, "it is a file, not a folder")
        folder.mkdir(parents=True, exist_ok=True)
        probe = _temporary_name(folder / "write-check")
        with open(probe, "wb") as handle:
            handle.write(b"ok")
        os.remove(probe)
    except OSError as err:
        reason = err.strerror or str(err)
        raise type(err)(
            err.errno,
            f"the feature cache folder {os.fspath(folder)} cannot be written ({reason}); "
            f"choose another with {flag} DIR",
        ) from None


#: The environment variable that, set to 0, identifies files by their path, size and
#: modification time only (not their content): faster on slow disks, blind to a file
#: changed in place with its size and time kept (as ``cp -p`` and ``rsync -t`` do).
CONTENT_ENV = "HEADMOTION_CACHE_BY_CONTENT"


def _content_digest(path):
    """A hash of a file's bytes (BLAKE2b, 128 bits), read in blocks."""
    digest = hashlib.blake2b(digest_size=16)
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def identity(part):
    """What identifies one input of an entry, the same in every process.

    Parameters
    ----------
    part : str, path-like or array-like
        A file (by a hash of its content and its size; with ``$HEADMOTION_CACHE_BY_CONTENT``
        set to 0, by its absolute path, size and modification time), another string
        (itself), or an array (by its dtype, shape and a hash of its bytes).

    Returns
    -------
    str
    """
    if isinstance(part, (str, os.PathLike)) and os.path.isfile(part):
        stat = os.stat(part)
        if os.environ.get(CONTENT_ENV, "1") != "0":
            return f"file:{stat.st_size}:{_content_digest(part)}"
        return f"{os.path.abspath(part)}:{stat.st_size}:{stat.st_mtime_ns}"
    if isinstance(part, (str, os.PathLike)):
        return repr(os.fspath(part))
    data = np.ascontiguousarray(np.asarray(part))
    return f"{data.dtype}{data.shape}:{hashlib.sha1(data.view(np.uint8)).hexdigest()}"


def entry_key(settings, inputs):
    """The key of an entry: a hash of the settings, the inputs' identity and the versions.

    Parameters
    ----------
    settings : str
        What the entry depends on besides its inputs (parameters, options).
    inputs : str
        The inputs' identity (:func:`identity` of each, joined).

    Returns
    -------
    str
        40 hexadecimal digits.
    """
    text = f"{__version__}|{CACHE_FORMAT}|{settings}\n{inputs}"
    return hashlib.sha1(text.encode()).hexdigest()


def _crc32(array):
    """CRC-32 of an array's data."""
    if not array.size:
        return 0
    return zlib.crc32(np.ascontiguousarray(array).view(np.uint8).reshape(-1))


def _npy_bytes(array):
    """``array``'s ``.npy`` header (version 1.0) and data, as two byte strings' worth:
    the header and a view of the data (C order)."""
    array = np.ascontiguousarray(array)
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, np.lib.format.header_data_from_array_1_0(array))
    return header.getvalue(), array.view(np.uint8).reshape(-1)


#: The headers of ``.npy`` arrays read so far, parsed (``shape, dtype``): the entries
#: of a corpus repeat a few (parsing one costs as much as reading a small array).
_PARSED_HEADERS = {}
_MAX_PARSED_HEADERS = 65536


def _read_array(handle, *, skip=False):
    """The ``.npy`` array (version 1.0) at ``handle``'s position, read into memory
    (writable), or only its shape with ``skip`` (the position left after it either way).

    Raises
    ------
    ValueError, EOFError
        Not such an array, or cut short.
    """
    prefix = handle.read(10)
    if len(prefix) < 10 or prefix[:8] != b"\x93NUMPY\x01\x00":
        raise ValueError("not an array of the .npy format 1.0")
    text = handle.read(int.from_bytes(prefix[8:10], "little"))
    layout = _PARSED_HEADERS.get(text)
    if layout is None:
        buffer = io.BytesIO(prefix + text)
        np.lib.format.read_magic(buffer)
        try:
            shape, fortran_order, dtype = np.lib.format.read_array_header_1_0(buffer)
        except Exception as err:  # NumPy's parser of damaged bytes raises several kinds
            raise ValueError(f"an unreadable .npy header ({type(err).__name__}: {err})") from None
        if fortran_order or dtype.hasobject:
            raise ValueError(f"an array of dtype {dtype} not written by this package")
        layout = shape, dtype
        if len(_PARSED_HEADERS) < _MAX_PARSED_HEADERS:
            _PARSED_HEADERS[text] = layout
    shape, dtype = layout
    n_bytes = math.prod(shape) * dtype.itemsize
    if n_bytes > os.fstat(handle.fileno()).st_size - handle.tell():  # before allocating
        raise EOFError(f"an array of shape {shape} cut short")
    if skip:
        handle.seek(n_bytes, os.SEEK_CUR)
        return shape
    data = bytearray(n_bytes)
    if handle.readinto(data) != n_bytes:
        raise EOFError(f"an array of shape {shape} cut short")
    return np.frombuffer(data, dtype=dtype).reshape(shape)


class DiskCache:
    """Entries of named arrays in a folder (see the module's description).

    An entry is one file, ``<key[:2]>/<key>.entry``: the arrays' names, their
    checksums, then the arrays, each in the ``.npy`` format one after another.

    Parameters
    ----------
    folder : str or path-like
        The cache folder (created when an entry is written).
    what : str
        What the entries hold, for messages ("an utterance's features").
    """

    def __init__(self, folder, what):
        self.folder = Path(folder)
        self.what = what
        # The shapes of the arrays of the entries this object found intact or wrote:
        # a pack of them needs no second reading of their headers.
        self._shapes = {}

    def __getstate__(self):
        # A task sent to a worker carries the folder, not what this process has read.
        return {**self.__dict__, "_shapes": {}}

    def remove_dead_writers_temporaries(self):
        """Remove what writers that died left in the folder's subfolders (once per
        process); a live writer's temporaries are kept, so runs may share the folder."""
        if not self.folder.is_dir():
            return
        for sub in self.folder.iterdir():
            if len(sub.name) == 2 and sub.is_dir():
                remove_stale_temporaries(sub / "entry")

    def path(self, key):
        """The file of the entry ``key``."""
        return self.folder / key[:2] / f"{key}.entry"

    def missing(self, key, names, *, check=None, warn=True):
        """Whether the entry is not there whole and intact (a damaged one is named).

        Every array named must be there, load, pass ``check(array)`` (None for a
        usable array, else why not) and have the checksum written with it: damage
        inside the data, where the headers still read, is found too.
        """
        path = self.path(key)
        try:
            arrays, sums = self._read_all(path)
        except FileNotFoundError:
            return True
        except (ValueError, OSError, EOFError) as err:
            return self._damaged(path, f"{type(err).__name__}: {err}", warn)
        absent = [name for name in names if name not in arrays]
        if absent:
            return self._damaged(path, f"no array {absent[0]!r}", warn)
        for name, array in arrays.items():
            reason = None if check is None or name not in names else check(array)
            if reason is None and _crc32(array) != int(sums[name]):
                reason = f"the data of {name!r} differ from what was written (checksum)"
            if reason is not None:
                return self._damaged(path, reason, warn)
        self._shapes[key] = {name: array.shape for name, array in arrays.items()}
        return False

    @staticmethod
    def _read_all(path, wanted=None):
        """The arrays of the entry file ``path`` by name (those ``wanted``, or all),
        and every array's checksum by name."""
        with open(path, "rb") as handle:
            names = [str(n) for n in _read_array(handle)]
            sums = _read_array(handle)
            if sums.shape != (len(names),):
                raise ValueError(f"{sums.shape} checksums for {len(names)} arrays")
            arrays = {}
            for name in names:
                skip = wanted is not None and name not in wanted
                array = _read_array(handle, skip=skip)
                if not skip:
                    arrays[name] = array
            if wanted is None and handle.read(1):
                raise ValueError("more data after the last array")
        return arrays, dict(zip(names, sums))

    @staticmethod
    def _damaged(path, reason, warn):
        if warn:
            warnings.warn(
                f"cache file {os.fspath(path)} is damaged ({reason}); it is computed again.",
                UserWarning,
                stacklevel=4,
            )
        return True

    def read(self, key, names):
        """The entry's arrays ``names`` (``name -> array``), read into memory."""
        arrays, _ = self._read_all(self.path(key), wanted=names)
        return {name: arrays[name] for name in names}

    def shapes(self, key):
        """``name -> shape`` of the entry's arrays, from their headers alone."""
        if key not in self._shapes:
            with open(self.path(key), "rb") as handle:
                names = [str(n) for n in _read_array(handle)]
                _read_array(handle, skip=True)
                self._shapes[key] = {name: _read_array(handle, skip=True) for name in names}
        return self._shapes[key]

    def packed(self, keys, name):
        """The arrays ``name`` of the entries ``keys``, packed into one file, read lazily.

        The pack is an entry of its own (keyed by ``name`` and ``keys``) whose rows
        are in a file beside it, written the first time and read back after, checksum
        included. Every item is a read-only view of the process's one mapping of it.

        Parameters
        ----------
        keys : sequence of str
            Entries already written, in the order wanted.
        name : str
            Which of their arrays (2-D, of one width).

        Returns
        -------
        LazyRecordings
            One array per key.

        Raises
        ------
        OSError
            The disk is full (named as such; nothing half-written is kept).
        ValueError
            The arrays are not 2-D of one width.
        """
        pack = entry_key(f"a pack of {name!r}", "\n".join(keys))
        rows = self.path(pack).with_suffix(".rows.npy")
        names = ["offsets", "rows_checksum"]
        stored = None if self.missing(pack, names) else self.read(pack, names)
        if stored is None or not self._rows_intact(rows, stored):
            self._write_pack(pack, keys, name, rows)
            stored = self.read(pack, names)
        return packed_sequences(rows, stored["offsets"])

    def _rows_intact(self, rows, pack):
        """Whether the rows file of the pack (its entry's arrays ``pack``) is as written."""
        (expected,) = pack["rows_checksum"]
        try:
            reason = None if _crc32(_mapped(rows)) == int(expected) else "checksum"
        except Exception as err:  # a damaged header: NumPy's parser raises several kinds
            reason = f"{type(err).__name__}: {err}"
        if reason is not None:
            self._damaged(rows, f"its data differ from what was written ({reason})", True)
        return reason is None

    def _write_pack(self, pack, keys, name, rows):
        shapes = [tuple(self.shapes(key)[name]) for key in keys]
        widths = {shape[1:] for shape in shapes}
        if len(widths) != 1 or any(len(shape) != 2 for shape in shapes):
            raise ValueError(
                f"the arrays of a pack must be 2-D of one width, got shapes {sorted(widths)}"
            )
        rows.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(rows)
        arrays = (self.read(key, [name])[name] for key in keys)
        try:
            offsets, checksum = write_packed(rows, arrays, [s[0] for s in shapes], shapes[0][1])
        except OSError as err:
            raise self._write_error(err, rows) from None
        self.write(pack, {"offsets": offsets, "rows_checksum": np.array([checksum], np.uint64)})

    def write(self, key, arrays):
        """Write the entry's arrays (``name -> array``) into its file, whole or not at all.

        Returns
        -------
        Path
            The entry's file.

        Raises
        ------
        OSError
            The disk is full (named as such; nothing half-written is kept), or the
            folder cannot be written.
        """
        arrays = {name: np.ascontiguousarray(array) for name, array in arrays.items()}
        names = np.array(list(arrays), dtype=str)
        sums = np.array([_crc32(a) for a in arrays.values()], dtype=np.uint64)
        parts = [_npy_bytes(names), _npy_bytes(sums)] + [_npy_bytes(a) for a in arrays.values()]
        path = self.path(key)
        self._save(path, parts)
        self._shapes[key] = {name: array.shape for name, array in arrays.items()}
        return path

    def _save(self, path, parts):
        """``parts`` (byte strings) into ``path``, whole or not at all; a full disk is
        named as such.

        The data are written by ``write`` (whose errors carry their reason; NumPy's
        own short writes carry none), a large file's room reserved first; dead
        writers' temporaries in the entry's subfolder are removed (once per subfolder
        and process).
        """
        path.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(path)
        temporary = _temporary_name(path)
        size = sum(len(part) for pair in parts for part in pair)
        try:
            with open(temporary, "wb") as handle:
                if size >= _RESERVED_FROM:
                    reserve_space(handle, size)
                for header, data in parts:
                    handle.write(header)
                    handle.write(data)
            with _uninterrupted():
                os.replace(temporary, path)
        except BaseException as err:
            if os.path.lexists(temporary):
                os.remove(temporary)
            if isinstance(err, OSError):
                raise self._write_error(err, path) from None
            raise

    def _write_error(self, err, path):
        """What a failed write of ``path`` raises: a full disk and a folder that cannot
        be written named as such, the way out given; any other error as it is."""
        if is_no_space(err):
            return no_space_error(err, f"the cache {self.folder}", self.what, "--cache DIR")
        if isinstance(err, PermissionError):
            return PermissionError(
                err.errno,
                f"the cache folder {path.parent} cannot be written (permission "
                "denied): give this user the right to write there, or choose another "
                "folder with --cache DIR",
            )
        return err


#: Files from this size up get their room reserved before they are written (a small
#: file's reservation costs more than its writes).
_RESERVED_FROM = 1 << 20


def _mapped(path):
    return np.load(path, mmap_mode="r", allow_pickle=False)
