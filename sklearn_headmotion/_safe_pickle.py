"""Pickles of plain data read without running anything they name.

A pickle can name any importable callable and have it called while it loads, so a
template that a talking-head generator wrote (LivePortrait's driving ``.pkl``) is read
here with an unpickler that builds only NumPy arrays, their dtypes and NumPy scalars,
besides what pickle builds itself (dicts, lists, tuples, strings, numbers). A file that
names anything else is refused before that thing is imported, with the file and the
name in the message; arrays of Python objects are refused too, as their items would be
any object.
"""

import io
import os
import pickle
from pathlib import Path

import numpy as np

from ._files import raise_if_unreadable
from .exceptions import PoseFileError

__all__ = ["load_plain_pickle"]

#: The only callables a plain-data pickle may name: how NumPy pickles arrays, dtypes
#: and scalars (``numpy.core`` before NumPy 2, ``numpy._core`` since).
_ALLOWED = {
    (module, name)
    for module in ("numpy.core.multiarray", "numpy._core.multiarray")
    for name in ("_reconstruct", "scalar")
} | {("numpy", "ndarray"), ("numpy", "dtype")}


def _multiarray():
    """NumPy's ``multiarray`` module (``numpy._core`` since NumPy 2, ``numpy.core`` before)."""
    try:
        from numpy._core import multiarray
    except ImportError:  # NumPy < 2
        from numpy.core import multiarray
    return multiarray


class _PlainUnpickler(pickle.Unpickler):
    def __init__(self, handle, path):
        super().__init__(handle)
        self.path = path

    def find_class(self, module, name):
        if (module, name) not in _ALLOWED:
            raise PoseFileError(
                f"{os.fspath(self.path)!r} names {module}.{name}, which a file of plain "
                "data (NumPy arrays, numbers, lists and dicts) never does: it is not read, "
                "and nothing in it ran.",
                path=self.path,
            )
        if module == "numpy":
            return getattr(np, name)
        return getattr(_multiarray(), name)

    def persistent_load(self, pid):
        raise PoseFileError(
            f"{os.fspath(self.path)!r} refers to persistent objects: not plain data.",
            path=self.path,
        )


def _check_plain(value, path):
    """Refuse arrays of Python objects anywhere in the loaded data."""
    if isinstance(value, np.ndarray) and value.dtype.hasobject:
        raise PoseFileError(
            f"{os.fspath(path)!r} holds an array of Python objects: not plain data.", path=path
        )
    if isinstance(value, dict):
        for item in value.values():
            _check_plain(item, path)
    elif isinstance(value, (list, tuple)):
        for item in value:
            _check_plain(item, path)


def load_plain_pickle(path):
    """Read a pickle of plain data (NumPy arrays, numbers, strings, lists, dicts).

    Parameters
    ----------
    path : str or path-like
        The file.

    Returns
    -------
    object
        What the file holds.

    Raises
    ------
    PoseFileError
        The file names any other type or callable (nothing in it runs), holds arrays of
        objects, or is not a pickle (damaged or cut short).
    """
    raise_if_unreadable(path, "pose file")
    data = Path(path).read_bytes()
    try:
        value = _PlainUnpickler(io.BytesIO(data), path).load()
    except PoseFileError:
        raise
    except Exception as err:  # noqa: BLE001 - any failure of a damaged pickle
        raise PoseFileError(
            f"{os.fspath(path)!r} is not a readable pickle ({type(err).__name__}: {err}).",
            path=path,
        ) from None
    _check_plain(value, path)
    return value
