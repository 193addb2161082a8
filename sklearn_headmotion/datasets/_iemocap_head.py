"""IEMOCAP's head-motion files (``sentences/MOCAP_head/<dialog>/<sentence>.txt``)."""

import os

import numpy as np

from .._compat import validate_params
from ..exceptions import PoseFileError
from ._io import read_text_lines, snap_frame_rate

__all__ = ["IEMOCAP_COLUMNS", "read_iemocap_head"]

#: The columns of a ``MOCAP_head`` file, as its header names them.
IEMOCAP_COLUMNS = ("Frame#", "Time", "pitch", "roll", "yaw", "tra_x", "tra_y", "tra_z")


def _is_number(token):
    try:
        float(token)
    except ValueError:
        return False
    return True


@validate_params({"path": [str, os.PathLike]}, prefer_skip_nested_validation=True)
def read_iemocap_head(path):
    """Read one IEMOCAP ``MOCAP_head`` file: head angles, frame rate and translation.

    The file (``sentences/MOCAP_head/<dialog>/<sentence>.txt``) has header lines, the
    first naming the columns ``Frame# Time pitch roll yaw tra_x tra_y tra_z``
    (whitespace-separated; IEMOCAP's ``README.txt``); a second header line under it, as
    some releases have (text, or one or two values), is skipped, as other readers skip
    two lines. Then one row per motion-capture
    frame at 120 frames/s: the frame number, its time in seconds, the head's rotation in
    degrees and its translation in millimetres, both relative to the head's reference
    pose. Conversion: the columns are reordered to the package's [pitch, yaw, roll],
    signs kept; the frame rate comes from the ``Time`` column (snapped to a nominal rate
    within 0.1%, so 120 frames/s). Check the signs once with a known nod or turn, as for
    any tracker; ``center="utterance"`` in :func:`load_iemocap` removes the offsets.

    Parameters
    ----------
    path : str or path-like
        A ``MOCAP_head`` text file.

    Returns
    -------
    angles : ndarray of shape (n_frames, 3)
        Pitch, yaw, roll in degrees.
    frame_rate : float
        Frames per second, from the ``Time`` column.
    translation : ndarray of shape (n_frames, 3)
        ``tra_x, tra_y, tra_z`` in millimetres.

    Raises
    ------
    ValueError
        No header naming the columns, a row with another number of values (its line
        named), non-numeric or non-finite values, fewer than 2 frames, or times that do
        not increase.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from sklearn_headmotion.datasets import read_iemocap_head
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = Path(folder.name) / "Ses01F_impro01_F000.txt"
    >>> rows = [f"{i} {i / 120:.4f} 1.0 0.5 -2.0 0.0 0.0 0.0" for i in range(240)]
    >>> _ = path.write_text("Frame# Time pitch roll yaw tra_x tra_y tra_z\\n" + "\\n".join(rows))
    >>> angles, frame_rate, translation = read_iemocap_head(path)
    >>> angles[0], frame_rate  # reordered to pitch, yaw, roll
    (array([ 1. , -2. ,  0.5]), 120.0)
    >>> folder.cleanup()
    """
    lines = read_text_lines(path, "IEMOCAP head-motion file")
    header, rows, after_header = None, [], False
    for number, line in enumerate(lines, start=1):
        tokens = line.split()
        if not tokens:
            continue
        second_header_line, after_header = after_header, False
        if not _is_number(tokens[0]):
            if header is None and rows:
                raise PoseFileError(
                    f"{os.fspath(path)!r}, line {number}: text among the data.",
                    path=path,
                    line=number,
                )
            if header is None and {"pitch", "roll", "yaw"} <= set(tokens):
                header, after_header = tokens, True
            continue
        if second_header_line and len(tokens) < 3:
            # The line under the column names, before the frames, in files that have one
            # (a count, as other readers skip it): too short to be a frame (number, time,
            # angles), so a header line. A longer short row is a frame cut short: an error.
            continue
        if header is None:
            raise PoseFileError(
                f"{os.fspath(path)!r}: no header line naming the columns "
                f"({' '.join(IEMOCAP_COLUMNS)}) before the data at line {number}.",
                path=path,
                line=number,
            )
        if len(tokens) != len(header):
            raise PoseFileError(
                f"{os.fspath(path)!r}, line {number}: {len(tokens)} values, but the header "
                f"names {len(header)} columns.",
                path=path,
                line=number,
            )
        rows.append((number, tokens))
    if header is None:
        raise PoseFileError(
            f"{os.fspath(path)!r} is not an IEMOCAP MOCAP_head file (no header).", path=path
        )
    if len(rows) < 2:
        raise PoseFileError(
            f"{os.fspath(path)!r} has {len(rows)} frame(s); at least 2 are needed.", path=path
        )
    missing = [c for c in IEMOCAP_COLUMNS[1:] if c not in header]
    if missing:
        raise PoseFileError(
            f"{os.fspath(path)!r}: the header lacks the column(s) {missing}.", path=path
        )
    try:
        table = np.array([[float(t) for t in tokens] for _, tokens in rows])
    except ValueError as err:
        raise PoseFileError(
            f"{os.fspath(path)!r}: a value is not a number ({err}).", path=path
        ) from None
    if not np.all(np.isfinite(table)):
        line = rows[int(np.flatnonzero(~np.isfinite(table).all(axis=1))[0])][0]
        raise PoseFileError(
            f"{os.fspath(path)!r}, line {line}: NaN or infinite values.", path=path, line=line
        )
    column = {name: table[:, header.index(name)] for name in IEMOCAP_COLUMNS[1:]}
    steps = np.diff(column["Time"])
    if np.any(steps <= 0):
        line = rows[int(np.flatnonzero(steps <= 0)[0]) + 1][0]
        raise PoseFileError(
            f"{os.fspath(path)!r}, line {line}: the times do not increase.", path=path, line=line
        )
    frame_rate = snap_frame_rate((len(steps)) / (column["Time"][-1] - column["Time"][0]))
    angles = np.column_stack([column["pitch"], column["yaw"], column["roll"]])
    translation = np.column_stack([column["tra_x"], column["tra_y"], column["tra_z"]])
    return angles, frame_rate, translation
