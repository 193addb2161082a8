"""A system's predictions of a fold, saved by the task that made them, read where needed.

The comparison's fitting tasks write each condition's test predictions into one
``.npy`` file (the utterances' frames one after another) and return them as
:func:`~sklearn_headmotion._packed.packed_sequences`: the file's name and the
utterances' bounds. The parent then holds views of one mapping of the file, not the
predictions, however long the corpus; a task sent them reads the file itself.
"""

import contextlib
import os
import re
import shutil
import tempfile

import numpy as np

from .._files import NAMED_FULL_DISK, _process_is_alive, is_no_space, no_space_error
from .._packed import PackWriter, packed_sequences, write_packed
from ..features import Resampler
from ..systems import FRAME_RATE

__all__ = ["new_predictions_folder", "save_external_predictions", "save_sequences"]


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
    if parent is not None:
        os.makedirs(parent, exist_ok=True)
    remove_dead_runs_predictions(parent)
    return tempfile.mkdtemp(prefix=f"{PREDICTIONS_PREFIX}{os.getpid()}-", dir=parent)


def save_sequences(folder, name, sequences):
    """``sequences`` (2-D arrays of equal width) into ``folder/name.npy``, whole or not at all.

    The file's room is reserved before anything is written and the data written in
    order (not through a memory map), so that a full disk is an error that names the
    folder, never a crash (a mapped write to a sparse file's missing room is SIGBUS).

    Returns
    -------
    LazyRecordings
        The sequences, read back as views of one mapping of the file
        (:func:`~sklearn_headmotion._packed.packed_sequences`).

    Raises
    ------
    OSError
        The disk is full (the folder named; nothing half-written is kept).
    """
    path = os.path.join(folder, f"{name}.npy")
    lengths = [len(s) for s in sequences]
    with a_full_disk_named(folder, f"the predictions {name!r}"):
        offsets, _ = write_packed(path, sequences, lengths, sequences[0].shape[1])
    return packed_sequences(path, offsets)


@contextlib.contextmanager
def a_full_disk_named(folder, what):
    """A full disk while ``what`` is written into ``folder``: one line naming both."""
    try:
        yield
    except OSError as err:
        if is_no_space(err) and not (err.strerror or "").startswith(NAMED_FULL_DISK):
            raise no_space_error(err, folder, what, "--cache DIR") from None
        raise


def save_external_predictions(predictions, corpus, data, names, saved):
    """Other systems' predictions of the scored utterances at 100 frames/s, saved.

    Each prediction (at the corpus's frame rate, one per utterance) is resampled as
    the truth is, one utterance at a time, into a packed file in ``saved``; a
    prediction a frame or a few longer than the truth is cut to it, a shorter one holds
    its last pose (:func:`~sklearn_headmotion.comparison.read_predictions` has checked
    that the durations agree within 0.1 s).

    Returns
    -------
    dict of str to LazyRecordings
        Name -> the saved predictions, views of one mapping of their file.
    """
    if not predictions:
        return {}
    taken = sorted(set(predictions) & {*names, *(f"{n}:true-labels" for n in names)})
    if taken:
        raise ValueError(
            f"The prediction name(s) {taken} are names of compared systems; choose others."
        )
    resampler = Resampler(source_rate=corpus.frame_rate, target_rate=FRAME_RATE)
    external = {}
    for k, (name, motion) in enumerate(predictions.items()):
        if len(motion) != len(corpus.audio):
            raise ValueError(
                f"The predictions {name!r} hold {len(motion)} utterances; the corpus has "
                f"{len(corpus.audio)}."
            )
        with a_full_disk_named(saved, f"the predictions {name!r}"):
            external[name] = _resampled_into(
                os.path.join(saved, f"external-{k}.npy"), motion, data, resampler
            )
    return external


def _resampled_into(path, motion, data, resampler):
    """The scored utterances' ``motion`` resampled as the truth is, into ``path``."""
    writer = PackWriter(path)
    try:
        for i in data.scored:
            (pred,) = resampler.fit_transform([np.asarray(motion[i], dtype=float)])
            n = len(data.y[i])
            if len(pred) < n:
                pred = np.vstack([pred, np.repeat(pred[-1:], n - len(pred), axis=0)])
            writer.append(pred[:n])
    except BaseException:
        writer.discard()
        raise
    return writer.close()
