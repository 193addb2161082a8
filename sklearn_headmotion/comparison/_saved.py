"""A system's predictions of a fold, saved by the task that made them, read where needed.

The comparison's fitting tasks write each condition's test predictions into one
``.npy`` file (the utterances' frames one after another) and return a
:class:`SavedSequences`: the file's name and the utterances' offsets. The parent then
holds views of the file mapped into memory, not the predictions, however long the
corpus; the scoring tasks are sent them as arrays.
"""

import contextlib
import os
import re
import shutil
import tempfile
from collections.abc import Sequence

import numpy as np

from .._files import (
    _process_is_alive,
    _temporary_name,
    _uninterrupted,
    is_no_space,
    no_space_error,
    reserve_space,
)

__all__ = ["SavedSequences", "new_predictions_folder", "save_sequences"]


class SavedSequences(Sequence):
    """Sequences stored one after another in an ``.npy`` file, each read as a view.

    Parameters
    ----------
    path : str
        The file.
    offsets : sequence of int
        Where each sequence starts, and the end of the last one.
    """

    def __init__(self, path, offsets):
        self.path = os.fspath(path)
        self.offsets = np.asarray(offsets, dtype=np.int64)
        self._mapped = None

    def __len__(self):
        return len(self.offsets) - 1

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self)))]
        index = int(index) + (len(self) if index < 0 else 0)
        if not 0 <= index < len(self):
            raise IndexError(f"sequence index out of range ({len(self)} sequences)")
        if self._mapped is None:  # one mapping of the file, however many views
            self._mapped = np.load(self.path, mmap_mode="r", allow_pickle=False)
        return self._mapped[self.offsets[index] : self.offsets[index + 1]]

    def __reduce__(self):
        return SavedSequences, (self.path, self.offsets)


#: The name of a run's predictions folder, before the process id of the run.
PREDICTIONS_PREFIX = "headmotion-predictions-"


def remove_dead_runs_predictions(folder):
    """Remove the predictions folders in ``folder`` of runs whose process has died.

    A run killed before its result was collected leaves its folder behind; a live run
    (this machine's process ids) keeps its own, so runs sharing a cache are safe.
    """
    folder = folder if folder is not None else tempfile.gettempdir()
    pattern = re.compile(rf"^{re.escape(PREDICTIONS_PREFIX)}(\d+)-")
    with contextlib.suppress(OSError):
        for entry in os.scandir(folder):
            match = pattern.match(entry.name)
            if match and entry.is_dir(follow_symlinks=False):
                pid = int(match.group(1))
                if pid != os.getpid() and not _process_is_alive(pid):
                    shutil.rmtree(entry.path, ignore_errors=True)


def new_predictions_folder(parent):
    """A new folder for a run's predictions in ``parent`` (None: the temporary folder),
    after removing those of dead runs there."""
    remove_dead_runs_predictions(parent)
    return tempfile.mkdtemp(prefix=f"{PREDICTIONS_PREFIX}{os.getpid()}-", dir=parent)


def save_sequences(folder, name, sequences):
    """``sequences`` (2-D arrays of equal width) into ``folder/name.npy``, whole or not at all.

    The file's room is reserved before anything is written and the data written in
    order (not through a memory map), so that a full disk is an error that names the
    folder, never a crash (a mapped write to a sparse file's missing room is SIGBUS).

    Returns
    -------
    SavedSequences

    Raises
    ------
    OSError
        The disk is full (the folder named; nothing half-written is kept).
    """
    path = os.path.join(folder, f"{name}.npy")
    lengths = [len(s) for s in sequences]
    offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
    width = sequences[0].shape[1]
    header = {"descr": "<f8", "fortran_order": False, "shape": (int(offsets[-1]), width)}
    temporary = _temporary_name(path)
    try:
        with open(temporary, "wb") as handle:
            reserve_space(handle, int(offsets[-1]) * width * 8 + 4096)
            np.lib.format.write_array_header_1_0(handle, header)
            for sequence in sequences:
                handle.write(np.ascontiguousarray(sequence, dtype="<f8").tobytes())
            handle.truncate(handle.tell())
        with _uninterrupted():
            os.replace(temporary, path)
    except OSError as err:
        if is_no_space(err):
            raise no_space_error(err, folder, f"the predictions {name!r}", "--cache DIR") from None
        raise
    finally:
        if os.path.lexists(temporary):
            os.remove(temporary)
    return SavedSequences(path, offsets)
