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
import os
import re
import secrets
import shutil

__all__ = ["atomic_output", "check_not_an_input", "check_output_directory", "check_output_folder"]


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


def remove_stale_temporaries(path):
    """Remove temporaries of ``path`` left by writers that died (killed mid-write).

    Only names of this module's pattern whose process no longer exists are removed.
    """
    folder, name = os.path.split(os.path.abspath(path))
    pattern = re.compile(rf"^\.{re.escape(name)}\.(\d+)-[0-9a-f]{{12}}\.partial$")
    with contextlib.suppress(OSError):
        for entry in os.listdir(folder):
            match = pattern.match(entry)
            pid = int(match.group(1)) if match else None
            if pid is not None and pid != os.getpid() and not _process_is_alive(pid):
                _remove(os.path.join(folder, entry))


def check_output_folder(path):
    """The folder that will hold ``path`` exists and can be written, or a clear error.

    Parameters
    ----------
    path : str or path-like
        A file or folder about to be written.

    Raises
    ------
    FileNotFoundError
        The folder does not exist.
    PermissionError
        The folder cannot be written.
    """
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise FileNotFoundError(
            f"the folder to write {os.fspath(path)} in does not exist: {folder}"
        )
    if not os.access(folder, os.W_OK | os.X_OK):
        raise PermissionError(f"cannot write in {folder} (to create {os.fspath(path)})")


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
        raise PermissionError(f"cannot write in {os.fspath(folder)}")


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
        raise FileExistsError(
            f"{path} exists; it is not replaced without --overwrite (overwrite=True)"
        )
    check_output_folder(path)
    remove_stale_temporaries(path)
    temporary = _temporary_name(path)
    if directory:
        os.mkdir(temporary)
    try:
        yield temporary
        if directory and os.path.isdir(path):
            # A folder cannot be renamed over a full one: move the old one aside first.
            old = _temporary_name(path)
            os.replace(path, old)
            os.replace(temporary, path)
            _remove(old)
        else:
            os.replace(temporary, path)
    except BaseException:
        _remove(temporary)
        raise
