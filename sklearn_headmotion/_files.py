"""Writing files safely: whole or not at all, never over an input, never by surprise.

Every file or folder the package writes goes through :func:`atomic_output`: the content
is written under a unique temporary name in the same folder
(``.<name>.<pid>-<random>.partial``), then renamed into place in one step, so a reader
sees the old file or the new one, never half of one. A failed write removes its own
temporary and nothing else. An existing file is replaced only when asked
(``overwrite=True``, the command line's ``--overwrite``), and :func:`check_not_an_input`
refuses to write over a file that the same call reads.
"""

import contextlib
import errno
import json
import os
import re
import secrets
import shutil
import signal
import threading

__all__ = [
    "MANIFEST_NAME",
    "OutputFolder",
    "atomic_output",
    "check_not_an_input",
    "check_output_directory",
    "check_output_file",
    "check_output_folder",
    "raise_if_unreadable",
]


def _temporary_name(path):
    folder, name = os.path.split(os.path.abspath(path))
    return os.path.join(folder, f".{name}.{os.getpid()}-{secrets.token_hex(6)}.partial")


def _process_is_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def _remove(path):
    if os.path.isdir(path) and not os.path.islink(path):
        shutil.rmtree(path, ignore_errors=True)
    elif os.path.lexists(path):
        with contextlib.suppress(OSError):
            os.remove(path)


#: The folders whose dead writers' temporaries this process has removed already.
_SWEPT_FOLDERS = set()
#: A temporary's name: ``.<name>.<pid>-<12 hex digits>.partial``.
_TEMPORARY_PID = re.compile(r"^\..+\.(\d+)-[0-9a-f]{12}\.partial$")


def remove_stale_temporaries(path):
    """Remove the temporaries left in ``path``'s folder by writers that died mid-write.

    Only names of this module's pattern whose process no longer exists are removed. A
    folder is swept once per process, so writing n files into one folder lists it once.
    """
    folder = os.path.dirname(os.path.abspath(path))
    if folder in _SWEPT_FOLDERS:
        return
    with contextlib.suppress(OSError):
        for entry in os.listdir(folder):
            match = _TEMPORARY_PID.match(entry)
            pid = int(match.group(1)) if match else None
            if pid is not None and pid != os.getpid() and not _process_is_alive(pid):
                _remove(os.path.join(folder, entry))
        _SWEPT_FOLDERS.add(folder)


#: Errors of a disk without room: no space, or the user's quota.
_NO_SPACE = (errno.ENOSPC, errno.EDQUOT)


def is_no_space(err):
    """Whether ``err`` says the disk is full (NumPy's short writes carry no errno)."""
    if not isinstance(err, OSError):
        return False
    return err.errno in _NO_SPACE or (
        err.errno is None and "requested and" in str(err) and "written" in str(err)
    )


def reserve_space(handle, n_bytes):
    """Reserve ``n_bytes`` for the open file ``handle``, so that a full disk is an error
    now (ENOSPC), not a crash on a mapped write (SIGBUS) or a short write later.

    Where the file system cannot reserve (``posix_fallocate`` missing or refused for
    another reason than space), nothing is reserved.
    """
    if n_bytes <= 0 or not hasattr(os, "posix_fallocate"):
        return
    try:
        os.posix_fallocate(handle.fileno(), 0, int(n_bytes))
    except OSError as err:
        if err.errno in _NO_SPACE:
            raise
        # EINVAL/EOPNOTSUPP: a file system that cannot reserve; the writes will tell.


#: How the line a full disk gives begins (an error that begins so is named already).
NAMED_FULL_DISK = "no space left on the device of "


def no_space_error(err, folder, what, flag=None):
    """The one line a full disk gives: the folder, what was being written, the way out."""
    choose = f", or choose another folder with {flag}" if flag else ""
    return OSError(
        err.errno or errno.ENOSPC,
        f"{NAMED_FULL_DISK}{os.fspath(folder)} while writing {what} "
        f"(nothing half-written is kept): free some space{choose}",
    )


def _missing_folders(folder, path):
    """The nearest folder of ``folder`` (itself or an ancestor) that exists, and those
    below it to create, outermost first; an ancestor that is a file is an error."""
    missing, current = [], os.path.abspath(folder)
    while not os.path.isdir(current):
        if os.path.lexists(current):
            raise NotADirectoryError(
                f"{current} exists and is not a folder, so {os.fspath(path)} cannot be "
                "written below it"
            )
        missing.append(current)
        parent = os.path.dirname(current)
        if parent == current:
            break
        current = parent
    return current, missing[::-1]


def check_output_folder(path):
    """The folder that will hold ``path`` can be made and written, or a clear error.

    A folder that does not exist yet is created when the file is written, with its
    missing parents (as ``mkdir -p``): the nearest folder that exists must be writable.

    Parameters
    ----------
    path : str or path-like
        A file or folder about to be written.

    Raises
    ------
    NotADirectoryError
        A folder on the way exists as a file.
    PermissionError
        The folder, or the nearest existing one above it, cannot be written.
    """
    existing, _ = _missing_folders(os.path.dirname(os.path.abspath(path)), path)
    if not os.access(existing, os.W_OK | os.X_OK):
        raise PermissionError(
            f"permission denied: cannot write in {existing} (to create {os.fspath(path)})"
        )


def make_output_folders(folder):
    """Create ``folder`` and its missing parents; return those created, outermost first."""
    _, missing = _missing_folders(folder, folder)
    created = []
    for name in missing:
        try:
            os.mkdir(name)
        except FileExistsError:
            if not os.path.isdir(name):
                raise
        else:
            created.append(name)
    return created


def remove_created_folders(created):
    """Remove the folders :func:`make_output_folders` created, innermost first, if empty."""
    for name in reversed(created):
        with contextlib.suppress(OSError):
            os.rmdir(name)


def check_output_directory(folder):
    """An output folder that exists must be writable; a new one must be creatable.

    Parameters
    ----------
    folder : str or path-like
        The folder about to be written into (created if missing).
    """
    if not os.path.isdir(folder):
        check_output_folder(folder)  # its parent, where it will be created
    elif not os.access(folder, os.W_OK | os.X_OK):
        raise PermissionError(f"permission denied: cannot write in {os.fspath(folder)}")


def raise_if_unreadable(path, what, *, folder=False):
    """A ``PermissionError`` naming ``path`` if it exists but cannot be read; else nothing.

    Called before a "not found" check, so that a file or folder this process may not
    read (or reach: a folder above it cannot be searched) is named as a permission
    problem, not as missing; a path that does not exist passes through.

    Parameters
    ----------
    path : str or path-like
        The input.
    what : str
        What it is, for the message ("audio file", "corpus folder").
    folder : bool, default=False
        A folder must also be searchable.
    """
    try:
        os.stat(path)
    except PermissionError:
        raise PermissionError(
            f"permission denied: cannot reach {what} {os.fspath(path)} (a folder above it "
            "cannot be searched by this user)"
        ) from None
    except (OSError, ValueError):
        return
    if not os.access(path, os.R_OK | (os.X_OK if folder else 0)):
        raise PermissionError(
            f"permission denied: {what} {os.fspath(path)} exists but this user cannot read it"
        )


def check_not_an_input(output, inputs):
    """Refuse to write ``output`` over one of the files the same call reads.

    Parameters
    ----------
    output : str or path-like
        The file about to be written.
    inputs : iterable of str or path-like
        The files the call reads.

    Raises
    ------
    ValueError
        ``output`` is one of ``inputs`` (the same file, by any path).
    """
    target = os.path.realpath(output)
    for source in inputs:
        if os.path.realpath(source) == target:
            raise ValueError(
                f"{os.fspath(output)} is also an input of this command; it is never written "
                "over: choose another output name or folder."
            )


def check_output_file(path, inputs=(), *, overwrite=False):
    """Refuse, before any work, a file that cannot be written, the first reason first.

    Parameters
    ----------
    path : str or path-like
        The file about to be written.
    inputs : iterable of str or path-like, default=()
        The files the call reads.
    overwrite : bool, default=False
        Whether an existing file (not an input) may be replaced.

    Raises
    ------
    ValueError
        ``path`` is a folder or one of ``inputs``.
    FileExistsError
        ``path`` exists and ``overwrite`` is False.
    """
    if os.path.isdir(path):
        raise ValueError(f"{os.fspath(path)} is a folder; name a file to write.")
    check_output_folder(path)
    check_not_an_input(path, inputs)
    if os.path.lexists(path) and not overwrite:
        raise FileExistsError(
            f"{os.fspath(path)} exists; it is not replaced without overwrite=True"
        )


#: Endings of the files the package reads or writes: a new output *folder* named so
#: (``-o result.wav``) is a mistake for a file name, and refused.
FILE_SUFFIXES = (
    ".wav", ".flac", ".ogg", ".mp3", ".mp4", ".mov", ".mkv", ".webm", ".avi", ".gif",
    ".csv", ".bvh", ".glb", ".gltf", ".json", ".skops", ".pkl", ".joblib", ".png", ".md",
    ".txt", ".html",
)  # fmt: skip

#: The files this process has written (whole), in order: what a command that is
#: interrupted kept.
WRITTEN = []


@contextlib.contextmanager
def _uninterrupted():
    """Hold Ctrl-C (SIGINT) back while files are renamed or removed, then deliver it."""
    blockable = hasattr(signal, "pthread_sigmask")
    blockable = blockable and threading.current_thread() is threading.main_thread()
    if not blockable:
        yield
        return
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


@contextlib.contextmanager
def atomic_output(path, *, overwrite=False, directory=False):
    """Write ``path`` whole or not at all, through a unique temporary name.

    Parameters
    ----------
    path : str or path-like
        The file (or folder, with ``directory``) to create.
    overwrite : bool, default=False
        Replace an existing ``path``; without it an existing one is an error.
    directory : bool, default=False
        Create a folder: the temporary is an empty folder to fill.

    Yields
    ------
    str
        The temporary path to write; renamed to ``path`` when the block succeeds,
        removed when it fails.

    Raises
    ------
    FileExistsError
        ``path`` exists and ``overwrite`` is False.
    """
    path = os.fspath(path)
    if os.path.lexists(path) and not overwrite:
        raise FileExistsError(f"{path} exists; it is not replaced without overwrite=True")
    check_output_folder(path)
    created = make_output_folders(os.path.dirname(os.path.abspath(path)))
    remove_stale_temporaries(path)
    temporary = _temporary_name(path)
    if directory:
        os.mkdir(temporary)
    try:
        yield temporary
        with _uninterrupted():
            if directory and os.path.isdir(path):
                # A folder cannot be renamed over a full one: move the old one aside first.
                old = _temporary_name(path)
                os.replace(path, old)
                os.replace(temporary, path)
                _remove(old)
            else:
                os.replace(temporary, path)
            if os.path.basename(path) != MANIFEST_NAME:
                WRITTEN.append(path)
    except BaseException:
        with _uninterrupted():  # a second Ctrl-C waits until the temporary is gone
            _remove(temporary)
            remove_created_folders(created)
        raise


#: The file in a folder the package writes that lists what it wrote there.
MANIFEST_NAME = ".headmotion-manifest.json"
#: Names recorded since the manifest was last written, one per line: a name is
#: appended here (not the whole manifest written again), so that writing n files
#: into a folder costs O(n); the manifest takes them in when the journal grows as
#: long as it.
JOURNAL_NAME = ".headmotion-manifest.journal"
#: The package's own bookkeeping files in a folder it writes.
_BOOKKEEPING = {MANIFEST_NAME, JOURNAL_NAME}
#: The names of :func:`atomic_output`'s temporaries.
_TEMPORARY = re.compile(r"^\..+\.\d+-[0-9a-f]{12}\.partial$")
_MANIFEST_FORMAT = "sklearn_headmotion output folder"


@contextlib.contextmanager
def _folder_lock(folder):
    """Hold an exclusive lock on ``folder`` itself (no lock file in the user's folder)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not on the platforms CI runs
        yield
        return
    descriptor = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(descriptor, fcntl.LOCK_EX)
        yield
    finally:
        os.close(descriptor)


def _is_same_or_ancestor(folder, path):
    """Whether ``folder`` is ``path`` or one of the folders that contain it."""
    folder, path = os.path.realpath(folder), os.path.realpath(path)
    return path == folder or path.startswith(folder.rstrip(os.sep) + os.sep)


class OutputFolder:
    """A folder that a command writes files into, keeping a manifest of what it wrote.

    The rules, checked when it is created (before any work) and for every name written:

    - a folder that does not exist is created with its missing parents (as ``mkdir
      -p``; removed again if nothing is written); an empty one is taken; either gets a
      manifest (``.headmotion-manifest.json``) listing every file the package writes in
      it;
    - a folder that holds files but no manifest was not made by the package and is
      refused, even with ``overwrite``: nothing in it is ever replaced or deleted;
    - the current folder and the folders that contain it are refused, and so is a
      folder inside one of the call's input folders;
    - a name is written only where nothing exists, or, with ``overwrite``, over a file
      (or a sub-folder whose every file) the manifest lists; other files, and the
      call's own inputs wherever they lie, are never replaced.

    Parameters
    ----------
    path : str or path-like
        The folder.
    overwrite : bool, default=False
        Replace what the package wrote in the folder before.
    inputs : iterable of str or path-like, default=()
        The files the call reads (never written over) and the folders it reads (never
        written into).

    Raises
    ------
    ValueError
        The folder is a file, is the current folder or contains it, or is not the
        package's (files but no manifest).
    PermissionError
        The folder cannot be written.
    """

    def __init__(self, path, *, overwrite=False, inputs=()):
        self.path = os.fspath(path)
        self.overwrite = overwrite
        self.inputs = [os.fspath(p) for p in inputs]
        self._created = []
        # The manifest as last read: its file's identity, its names, the journal's
        # length read so far and its lines.
        self._known = None
        for source in self.inputs:
            if os.path.isdir(source) and _is_same_or_ancestor(source, self.path):
                raise ValueError(
                    f"{self.path!r} is inside {source!r}, an input of this command: the "
                    "package never writes into its inputs; name a folder elsewhere."
                )
        if _is_same_or_ancestor(self.path, os.getcwd()):
            raise ValueError(
                f"{self.path!r} is the current folder or contains it: the package writes "
                "only into a folder of its own; name a new folder."
            )
        if os.path.lexists(self.path) and not os.path.isdir(self.path):
            raise ValueError(f"{self.path!r} exists and is not a folder.")
        suffix = os.path.splitext(os.path.normpath(self.path))[1].lower()
        if suffix in FILE_SUFFIXES and not os.path.isdir(self.path):
            raise ValueError(
                f"{self.path!r} would be a folder named like a {suffix} file: this output "
                "is a folder; name it without a file extension (e.g. "
                f"{os.path.splitext(os.path.normpath(self.path))[0]!r})."
            )
        check_output_directory(self.path)
        if os.path.isdir(self.path):
            self._check_is_ours()

    @property
    def manifest_path(self):
        """Where the manifest is."""
        return os.path.join(self.path, MANIFEST_NAME)

    @property
    def journal_path(self):
        """Where the names recorded since the manifest was written are."""
        return os.path.join(self.path, JOURNAL_NAME)

    def _entries(self):
        """The folder's entries but the bookkeeping files and the package's temporaries."""
        return [
            e for e in os.listdir(self.path) if e not in _BOOKKEEPING and not _TEMPORARY.match(e)
        ]

    def _check_is_ours(self):
        if os.path.isfile(self.manifest_path):  # the folder is the package's: no listing
            self._read_manifest()
            return
        entries = self._entries()
        if entries:
            shown = ", ".join(sorted(entries)[:3]) + (", ..." if len(entries) > 3 else "")
            raise ValueError(
                f"{self.path!r} holds files ({shown}) that this package did not write (it "
                f"has no {MANIFEST_NAME}): it is never written into, even with "
                "overwrite=True, so that nothing in it is lost; name a new or empty folder."
            )
        self._read_manifest()

    def _read_manifest(self):
        """Every name the package recorded in the folder: the manifest's and the
        journal's (each read again only where it changed since)."""
        try:
            stat = os.stat(self.manifest_path)
        except FileNotFoundError:
            return set()
        identity = (stat.st_ino, stat.st_mtime_ns, stat.st_size)
        if self._known is None or self._known[0] != identity:
            self._known = [identity, self._manifest_names(), 0, 0]
        _, names, offset, lines = self._known
        with contextlib.suppress(FileNotFoundError), open(self.journal_path, "rb") as journal:
            journal.seek(offset)
            added = journal.read()
            # A line cut short (a writer killed mid-line) recorded nothing: not read.
            complete = added[: added.rfind(b"\n") + 1]
            names.update(line.decode("utf-8") for line in complete.splitlines() if line)
            self._known[2:] = [offset + len(complete), lines + complete.count(b"\n")]
        return names

    def _manifest_names(self):
        try:
            with open(self.manifest_path, encoding="utf-8") as handle:
                document = json.load(handle)
            files = document["files"]
            if document.get("format") != _MANIFEST_FORMAT or not isinstance(files, list):
                raise ValueError
        except (OSError, ValueError, KeyError, TypeError) as err:
            raise ValueError(
                f"{self.manifest_path!r} is not this package's manifest of the folder (or is "
                "damaged): the folder is not written into; name a new folder."
            ) from err
        return {str(f) for f in files}

    def _write_manifest(self, files):
        document = {"format": _MANIFEST_FORMAT, "files": sorted(files)}
        with (
            atomic_output(self.manifest_path, overwrite=True) as temporary,
            open(temporary, "w", encoding="utf-8") as handle,
        ):
            json.dump(document, handle, indent=1)
            handle.write("\n")

    def _files_under(self, relative):
        """The files under the sub-folder ``relative``, relative to the folder."""
        root = os.path.join(self.path, relative)
        return {
            os.path.relpath(os.path.join(where, name), self.path).replace(os.sep, "/")
            for where, folders, names in os.walk(root)
            for name in names + [f for f in folders if os.path.islink(os.path.join(where, f))]
        }

    def check(self, names, *, overwrite=None):
        """Refuse, before any work, names that cannot be written.

        Parameters
        ----------
        names : iterable of str
            Names relative to the folder (``"report.md"``, ``"rating"``).
        overwrite : bool, default=None
            Whether the package's own files may be replaced (None: the folder's
            ``overwrite``); an index the package keeps up to date passes True.

        Raises
        ------
        ValueError
            A name is one of the call's inputs, or exists and was not written by the
            package.
        FileExistsError
            A name exists, the package wrote it, and ``overwrite`` is False.
        """
        listed = self._read_manifest()
        for name in names:
            target = os.path.join(self.path, name)
            for source in self.inputs:
                if _is_same_or_ancestor(target, source):
                    raise ValueError(
                        f"{target} is (or holds) {source}, an input of this command; it is "
                        "never written over: choose another output folder."
                    )
            if not os.path.lexists(target):
                continue
            if os.path.isdir(target) and not os.path.islink(target):
                foreign = sorted(self._files_under(name) - listed)
                owned = name.replace(os.sep, "/") + "/" in listed
            else:
                foreign = [] if name.replace(os.sep, "/") in listed else [name]
                owned = not foreign
            if foreign or not owned:
                shown = ", ".join(os.path.join(self.path, f) for f in (foreign or [name])[:3])
                raise ValueError(
                    f"{shown} was not written by this package: it is never replaced, even "
                    "with overwrite=True; move it away or choose another output folder."
                )
            if not (self.overwrite if overwrite is None else overwrite):
                raise FileExistsError(
                    f"{target} exists; it is not replaced without overwrite=True"
                )

    def _record(self, relatives):
        self._created += make_output_folders(self.path)
        with _folder_lock(self.path):
            self._check_is_ours()
            listed = self._read_manifest()
            new = sorted(set(relatives) - listed)
            journalled = 0 if self._known is None else self._known[3]
            if not os.path.isfile(self.manifest_path) or journalled + len(new) > max(
                len(listed) - journalled, 64
            ):
                # The manifest takes the journal in (amortised O(1) a name).
                self._write_manifest(listed | set(new))
                with contextlib.suppress(FileNotFoundError):
                    os.remove(self.journal_path)
                self._known = None
            elif new:
                with open(self.journal_path, "a", encoding="utf-8") as journal:
                    journal.write("".join(f"{name}\n" for name in new))

    def claim(self, name, *, overwrite=None):
        """Check ``name`` and record it in the manifest; the caller then writes it.

        The file must then be written whole (an atomic write with ``overwrite=True``):
        the manifest records it first, so a file the package wrote is always listed.

        Parameters
        ----------
        name : str
            A file name relative to the folder.
        overwrite : bool, default=None
            As :meth:`check`'s.

        Returns
        -------
        str
            Its path.
        """
        self.check([name], overwrite=overwrite)
        self._record([name.replace(os.sep, "/")])
        return os.path.join(self.path, name)

    @contextlib.contextmanager
    def new_folder(self, name):
        """Write the sub-folder ``name`` whole: the old one stays until the new is complete.

        Yields
        ------
        str
            A temporary folder to fill; it replaces ``name`` in two renames when the
            block succeeds, and is removed when it fails.
        """
        self.check([name])
        self._record([])
        target = os.path.join(self.path, name)
        try:
            with atomic_output(target, overwrite=True, directory=True) as temporary:
                yield temporary
                root = os.path.relpath(temporary, self.path)
                inside = {f"{name}/" + os.path.relpath(f, root) for f in self._files_under(root)}
                self._record({f"{name}/", *(f.replace(os.sep, "/") for f in inside)})
        except BaseException:
            self.remove_if_unused()
            raise

    def remove_if_unused(self):
        """Remove the folders this call created if nothing but the manifest is in them."""
        if not self._created:
            return
        with contextlib.suppress(OSError):
            if not self._entries() and set(os.listdir(self.path)) <= _BOOKKEEPING:
                for name in _BOOKKEEPING & set(os.listdir(self.path)):
                    os.remove(os.path.join(self.path, name))
        remove_created_folders(self._created)
