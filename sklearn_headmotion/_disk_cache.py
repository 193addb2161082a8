"""The package's one on-disk cache: keyed, versioned entries written whole or not at all.

Every cache of the package (the features of :func:`~sklearn_headmotion.features.
cached_features`, a corpus's features, motion and onsets of
:func:`~sklearn_headmotion.systems.cache_corpus`, the poses of tracked videos) is a
:class:`DiskCache`: an entry is a few named arrays, each an ``.npy`` file, named by a
key that :func:`entry_key` makes from the inputs' identity (:func:`identity`: a hash
of a file's content, or an array's bytes), the settings, the
package's version and :data:`CACHE_FORMAT`, so a changed input or setting never reads a
stale entry. Entries sit in 256 subfolders (the key's first two characters), so that
no folder holds a whole large corpus's files.

An array is written under a unique temporary name and renamed into place, so an
interrupted run leaves no half-written file and two processes sharing a folder write
identical files under their own names; nothing lists the folder, so a write costs the
same however many entries it holds. An entry's files are written in order and the
first named last, and the checksums of their data after them: an entry whose files are
not all there, readable and as written counts as missing (a damaged one with a
warning) and is computed again.

A corpus read back is one array of each entry packed into one file
(:meth:`DiskCache.packed`, itself an entry keyed by the entries it holds): a process
maps that file once, so the mappings it holds do not grow with the utterance count
(Linux allows 65,530 by default).
"""

import errno
import hashlib
import io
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
CACHE_FORMAT = 3

#: Readers of a ``.npy`` file's header, by format version.
_HEADER_READERS = {
    (1, 0): np.lib.format.read_array_header_1_0,
    (2, 0): np.lib.format.read_array_header_2_0,
}


def _npy_shape(path):
    """The shape of the array in the ``.npy`` file ``path``, from its header alone."""
    with open(path, "rb") as handle:
        version = np.lib.format.read_magic(handle)
        reader = _HEADER_READERS.get(version)
        if reader is not None:
            return reader(handle)[0]
    return np.load(path, mmap_mode="r", allow_pickle=False).shape


def _npy_size(array):
    """The size of ``array``'s ``.npy`` file (a version 1.0 header), to reserve it exactly:
    a file reserved larger must be cut back after the write, which costs as much again."""
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, np.lib.format.header_data_from_array_1_0(array))
    return header.tell() + array.nbytes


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


def _readable(path, check, expected=None):
    """None if ``path`` holds a readable array that passes ``check`` and has the
    checksum ``expected`` (when given), else why not; the file is read once."""
    try:
        array = np.load(path, mmap_mode="r", allow_pickle=False)
    except (ValueError, OSError, EOFError) as err:
        return f"{type(err).__name__}: {err}"
    reason = None if check is None else check(array)
    if reason is None and expected is not None and _crc32(array) != int(expected):
        reason = "its data differ from what was written (checksum)"
    return reason


class DiskCache:
    """Entries of named arrays in a folder (see the module's description).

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

    def remove_dead_writers_temporaries(self):
        """Remove what writers that died left in the folder's subfolders (once per
        process); a live writer's temporaries are kept, so runs may share the folder."""
        if not self.folder.is_dir():
            return
        for sub in self.folder.iterdir():
            if len(sub.name) == 2 and sub.is_dir():
                remove_stale_temporaries(sub / "entry")

    def paths(self, key, names):
        """``name -> path`` of the files of the entry ``key``."""
        return {name: self.folder / key[:2] / f"{key}.{name}.npy" for name in names}

    def _sums_path(self, key):
        return self.folder / key[:2] / f"{key}.sums.npy"

    def missing(self, key, names, *, check=None, warn=True):
        """Whether the entry is not there whole and intact (a damaged one is named).

        Every file must load, pass ``check(array)`` (None for a usable array, else why
        not) and have the checksum written with it: damage inside the data, where the
        header still reads, is found too.
        """
        paths = self.paths(key, names)
        sums_path = self._sums_path(key)
        if not sums_path.exists() or not all(p.exists() for p in paths.values()):
            return True
        try:
            sums = np.load(sums_path, allow_pickle=False)
        except (ValueError, OSError, EOFError) as err:
            return self._damaged(sums_path, f"{type(err).__name__}: {err}", warn)
        if sums.shape != (len(paths),):
            return self._damaged(sums_path, f"{sums.shape} checksums", warn)
        for (_, path), expected in zip(sorted(paths.items()), sums):
            reason = _readable(path, check, expected)
            if reason is not None:
                return self._damaged(path, reason, warn)
        return False

    @staticmethod
    def _damaged(path, reason, warn):
        if warn:
            warnings.warn(
                f"cache file {os.fspath(path)} is damaged ({reason}); it is computed again.",
                UserWarning,
                stacklevel=4,
            )
        return True

    def read(self, key, names, *, mmap=False):
        """The entry's arrays (``name -> array``), memory-mapped read-only if ``mmap``."""
        mode = "r" if mmap else None
        return {
            name: np.load(path, mmap_mode=mode, allow_pickle=False)
            for name, path in self.paths(key, names).items()
        }

    def packed(self, keys, name):
        """The arrays ``name`` of the entries ``keys``, packed into one file, read lazily.

        The pack is an entry of its own (keyed by ``name`` and ``keys``), written the
        first time and read back after, checksum included. Every item is a read-only
        view of the process's one mapping of it.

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
        paths = self.paths(pack, ["offsets", "rows"])
        if self.missing(pack, ["offsets", "rows"]):
            self._write_pack(pack, [self.paths(k, [name])[name] for k in keys], paths)
        offsets = np.load(paths["offsets"], allow_pickle=False)
        return packed_sequences(paths["rows"], offsets)

    def _write_pack(self, pack, sources, paths):
        shapes = [tuple(_npy_shape(path)) for path in sources]
        widths = {shape[1:] for shape in shapes}
        if len(widths) != 1 or any(len(shape) != 2 for shape in shapes):
            raise ValueError(
                f"the arrays of a pack must be 2-D of one width, got shapes {sorted(widths)}"
            )
        lengths = [shape[0] for shape in shapes]
        rows = paths["rows"]
        rows.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(rows)
        arrays = (np.load(path, allow_pickle=False) for path in sources)
        try:
            offsets, checksum = write_packed(rows, arrays, lengths, shapes[0][1])
        except OSError as err:
            raise self._write_error(err, rows) from None
        self._save(paths["offsets"], offsets)
        sums = [_crc32(offsets), checksum]  # in the order of the names, sorted
        self._save(self._sums_path(pack), np.asarray(sums, dtype=np.uint64))

    def write(self, key, arrays):
        """Write the entry's arrays (``name -> array``), the first named last.

        Raises
        ------
        OSError
            The disk is full (named as such; nothing half-written is kept), or the
            folder cannot be written.
        """
        items = list(arrays.items())
        paths = self.paths(key, arrays)
        for name, array in items[1:] + items[:1]:
            self._save(paths[name], np.asarray(array))
        # The checksums last: an entry counts as written when they are there.
        sums = [_crc32(np.asarray(arrays[name])) for name in sorted(paths)]
        self._save(self._sums_path(key), np.asarray(sums, dtype=np.uint64))
        return paths

    def _save(self, path, array):
        """``array`` into ``path``, whole or not at all; a full disk is named as such.

        The file's room is reserved first, so that a full disk is an error with its
        reason (NumPy's own short writes carry none); dead writers' temporaries in the
        entry's subfolder are removed (once per subfolder and process).
        """
        path.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(path)
        temporary = _temporary_name(path)
        try:
            with open(temporary, "wb") as handle:
                room = _npy_size(array)
                reserve_space(handle, room)
                np.save(handle, array, allow_pickle=False)
                if handle.tell() != room:  # a header of another version than 1.0
                    handle.truncate(handle.tell())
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
