"""A system's predictions of a fold, saved by the task that made them, read where needed.

The comparison's fitting tasks write each condition's test predictions into one
``.npy`` file (the utterances' frames one after another) and return a
:class:`SavedSequences`: the file's name and the utterances' offsets. The parent then
holds views of the file mapped into memory, not the predictions, however long the
corpus; the scoring tasks are sent them as arrays.
"""

import os
from collections.abc import Sequence

import numpy as np

from .._files import _temporary_name, _uninterrupted

__all__ = ["SavedSequences", "save_sequences"]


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


def save_sequences(folder, name, sequences):
    """``sequences`` (2-D arrays of equal width) into ``folder/name.npy``, whole or not at all.

    Returns
    -------
    SavedSequences
    """
    path = os.path.join(folder, f"{name}.npy")
    lengths = [len(s) for s in sequences]
    offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
    width = sequences[0].shape[1]
    temporary = _temporary_name(path)
    try:
        out = np.lib.format.open_memmap(
            temporary, mode="w+", dtype=np.float64, shape=(int(offsets[-1]), width)
        )
        for start, sequence in zip(offsets, sequences):
            out[start : start + len(sequence)] = sequence
        out.flush()
        del out
        with _uninterrupted():
            os.replace(temporary, path)
    finally:
        if os.path.lexists(temporary):
            os.remove(temporary)
    return SavedSequences(path, offsets)
