"""Readers and writers of head-motion tables: our CSV and OpenFace 2.x CSV (BVH: ``_bvh``).

Every reader returns angles in the package's convention: degrees, columns
``[pitch, yaw, roll]``, pitch > 0 nose down, yaw > 0 nose to the subject's left, roll > 0
top of the head to the subject's right. The Euler angles are the intrinsic sequence
yaw (about the vertical axis), then pitch (about the left-right axis), then roll (about
the nose axis).
"""

import contextlib
import csv
import os
from numbers import Real

import numpy as np
from scipy.spatial.transform import Rotation

from .._compat import Interval, validate_params
from .._docstrings import Substitution
from .._files import atomic_output, raise_if_unreadable
from .._sequences import runs
from ..exceptions import PoseFileError

__all__ = ["read_head_csv", "read_openface_csv", "write_head_csv"]

HEAD_CSV_COLUMNS = ("time_s", "pitch_deg", "yaw_deg", "roll_deg")
# Frame intervals may deviate from the median by 1% or 1.5 ms (timestamps rounded to
# milliseconds, as OpenFace writes them); more means dropped or irregular frames.
_UNIFORM_RTOL, _UNIFORM_ATOL = 0.01, 1.5e-3


def read_text_lines(path, what="Pose file", error=PoseFileError):
    """The lines of a UTF-8 text file (a byte-order mark is dropped), or a clear error.

    Only regular files are read: a FIFO or a device named like a data file would block
    or never end. A file that is not text raises ``error`` (a corpus's own tables pass
    :class:`~sklearn_headmotion.exceptions.CorpusError`).
    """
    raise_if_unreadable(path, what.lower())
    if os.path.exists(path) and not os.path.isfile(path):
        raise error(
            f"{os.fspath(path)!r} is not a regular file; {what.lower()}s must be.", path=path
        )
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{what} not found: {os.fspath(path)!r}.")
    try:
        # utf-8-sig: a byte-order mark (spreadsheet exports) is not part of the first name.
        with open(path, newline="", encoding="utf-8-sig") as handle:
            return handle.read().splitlines()
    except UnicodeDecodeError as err:
        raise error(
            f"{os.fspath(path)!r} is not UTF-8 text (byte {err.start}: "
            f"{err.object[err.start : err.start + 1]!r}); save it as UTF-8.",
            path=path,
        ) from None


#: Columns of which one marks a CSV as a pose table (the package's, OpenFace's).
POSE_TABLE_COLUMNS = ("pitch_deg", "yaw_deg", "roll_deg", "pose_Rx", "pose_Ry", "pose_Rz")


def is_pose_table(path):
    """True if the CSV's header names a head-pose column (ours or OpenFace's).

    Corpora keep other tables beside their takes (BEAT's per-take ``.csv`` labels,
    GENEA's ``metadata.csv``); those never count as pose files.
    """
    with open(path, encoding="utf-8-sig", errors="replace") as handle:
        header = handle.readline()
    names = {name.strip() for name in header.split(",")}
    return any(column in names for column in POSE_TABLE_COLUMNS)


def _read_table(path):
    """Header and rows of a CSV file (OpenFace pads names with spaces: stripped)."""
    rows = list(csv.reader(read_text_lines(path)))
    if not rows:
        raise PoseFileError(f"{os.fspath(path)!r} is empty.", path=path)
    header = [name.strip() for name in rows[0]]
    return header, [r for r in rows[1:] if any(cell.strip() for cell in r)]


def _columns(path, header, rows, names):
    """Float columns by name, with errors naming the file, the column and the row."""
    missing = [n for n in names if n not in header]
    if missing:
        raise PoseFileError(
            f"{os.fspath(path)!r} lacks the column(s) {missing}; it has {header}.", path=path
        )
    if not rows:
        raise PoseFileError(f"{os.fspath(path)!r} has a header but no data rows.", path=path)
    index = [header.index(n) for n in names]
    out = np.empty((len(rows), len(names)))
    for r, row in enumerate(rows):
        for c, i in enumerate(index):
            try:
                out[r, c] = float(row[i])
            except (ValueError, IndexError):
                value = row[i] if i < len(row) else "<missing>"
                raise PoseFileError(
                    f"{os.fspath(path)!r}, data row {r + 1}: column {names[c]!r} is "
                    f"{value!r}, not a number.",
                    path=path,
                    line=r + 2,  # the header is line 1
                ) from None
    return out


#: Nominal frame rates of cameras, motion capture and this package; a measured rate within
#: 0.1% of one of them is taken to be it (timestamps rounded to microseconds or a Frame
#: Time of 0.0416667 s otherwise give 23.999981 frames/s).
COMMON_FRAME_RATES = (
    23.976,
    24.0,
    25.0,
    29.97,
    30.0,
    48.0,
    50.0,
    59.94,
    60.0,
    90.0,
    100.0,
    119.88,
    120.0,
    144.0,
    200.0,
    240.0,
    250.0,
    300.0,
    480.0,
    500.0,
    1000.0,
)
_SNAP_RTOL = 1e-3


def snap_frame_rate(rate):
    """The nominal frame rate within 0.1% of a measured one, or the measured one.

    Parameters
    ----------
    rate : float
        Measured frames per second.

    Returns
    -------
    float
        The nearest of :data:`COMMON_FRAME_RATES` when within 0.1% of ``rate``, else
        ``rate`` rounded to 6 decimals.

    Examples
    --------
    >>> snap_frame_rate(1 / 0.0416667), snap_frame_rate(30.0003), snap_frame_rate(27.5)
    (24.0, 30.0, 27.5)
    """
    nearest = min(COMMON_FRAME_RATES, key=lambda r: abs(r - rate))
    if abs(nearest - rate) <= _SNAP_RTOL * nearest:
        return float(nearest)
    return float(np.round(rate, 6))


def frame_rate_from_times(times, path):
    """Frame rate of uniformly spaced, increasing timestamps (seconds).

    Parameters
    ----------
    times : ndarray of shape (n_frames,)
        Timestamps.
    path : str
        File name for error messages.

    Returns
    -------
    float
        Frames per second over the whole span, snapped to a nominal rate within 0.1%
        (:func:`snap_frame_rate`).
    """
    if len(times) < 2:
        raise PoseFileError(
            f"{os.fspath(path)!r} has {len(times)} frame(s); at least 2 needed.", path=path
        )
    steps = np.diff(times)
    bad = np.flatnonzero(steps <= 0)
    if len(bad):
        raise PoseFileError(
            f"{os.fspath(path)!r}: timestamps are not increasing at data row {bad[0] + 2} "
            f"({times[bad[0]]} s then {times[bad[0] + 1]} s).",
            path=path,
        )
    step = np.median(steps)
    uneven = np.flatnonzero(np.abs(steps - step) > max(_UNIFORM_RTOL * step, _UNIFORM_ATOL))
    if len(uneven):
        raise PoseFileError(
            f"{os.fspath(path)!r}: frames are not evenly spaced ({len(uneven)} interval(s) "
            f"differ from {step:.6g} s by more than 1% or 1.5 ms, first after "
            f"{times[uneven[0]]} s). "
            "Resample the recording to a constant frame rate first.",
            path=path,
        )
    # Over the whole span (more precise than one interval).
    return snap_frame_rate((len(times) - 1) / (times[-1] - times[0]))


#: Larger angles are not a head's rotation in degrees (wrong units or a broken file).
_MAX_ABS_DEGREES = 360.0


def _check_finite(angles, path, first_row=1):
    bad = np.flatnonzero(~np.all(np.isfinite(angles), axis=1))
    if len(bad):
        raise PoseFileError(
            f"{os.fspath(path)!r}: {len(bad)} row(s) with NaN or infinite angles, first at "
            f"data row {bad[0] + first_row}.",
            path=path,
        )


def _check_degrees(angles, path, first_row=1):
    """Angles of a head's rotation: finite and within +-360 degrees."""
    _check_finite(angles, path, first_row)
    large = np.flatnonzero(np.any(np.abs(angles) > _MAX_ABS_DEGREES, axis=1))
    if len(large):
        row = large[0]
        raise PoseFileError(
            f"{os.fspath(path)!r}: {len(large)} row(s) with angles beyond +-360 degrees, "
            f"first at data row {row + first_row} ({angles[row].tolist()}): not head "
            "rotations in degrees.",
            path=path,
        )


@validate_params(
    {"path": [str, os.PathLike]},
    prefer_skip_nested_validation=True,
)
def read_head_csv(path):
    """Read a head-motion CSV with columns ``time_s, pitch_deg, yaw_deg, roll_deg``.

    The angles are already in the package's convention (degrees, see the module
    docstring); timestamps must increase evenly.

    Parameters
    ----------
    path : str or path-like
        CSV file.

    Returns
    -------
    angles : ndarray of shape (n_frames, 3)
        Pitch, yaw, roll in degrees.
    frame_rate : float
        Frame rate from the timestamps.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> folder = tempfile.TemporaryDirectory()
    >>> nod = np.column_stack([10 * np.sin(np.linspace(0, 6, 50)), np.zeros((50, 2))])
    >>> from sklearn_headmotion.datasets import read_head_csv, write_head_csv
    >>> write_head_csv(Path(folder.name) / "take.csv", nod, frame_rate=25)
    >>> angles, frame_rate = read_head_csv(Path(folder.name) / "take.csv")
    >>> bool(np.allclose(angles, nod, atol=1e-6)), frame_rate
    (True, 25.0)
    >>> folder.cleanup()
    """
    header, rows = _read_table(path)
    table = _columns(path, header, rows, HEAD_CSV_COLUMNS)
    frame_rate = frame_rate_from_times(table[:, 0], path)
    _check_degrees(table[:, 1:], path)
    return table[:, 1:], frame_rate


@validate_params(
    {
        "path": [str, os.PathLike],
        "min_confidence": [Interval(Real, 0, 1, closed="both")],
        "max_gap": [Interval(Real, 0, None, closed="left"), None],
        "frame_rate": [Interval(Real, 0, None, closed="neither"), None],
    },
    prefer_skip_nested_validation=True,
)
def read_openface_csv(path, *, min_confidence=0.8, max_gap=0.2, frame_rate=None):
    """Read head rotation from an OpenFace 2.x CSV (FeatureExtraction output).

    Conversion: OpenFace gives ``pose_Rx, pose_Ry, pose_Rz`` in radians, the rotation
    ``R = R_x R_y R_z`` in the camera frame (x to the image's right, y down, z away from
    the camera, the subject facing the camera). It is re-expressed in the package's
    frame (a half turn about x) and decomposed as intrinsic yaw-pitch-roll, like every
    reader (see :func:`read_bvh`); for small angles ``pitch = +Rx``, ``yaw = -Ry``,
    ``roll = -Rz``, in degrees.
    Check the signs once on your own data with a known gesture: a camera that is not
    level adds a constant offset (see ``center`` in :func:`load_corpus`).

    Frames with ``success == 0`` or ``confidence < min_confidence`` are gaps. Gaps up to
    ``max_gap`` seconds are filled by linear interpolation (gaps at the ends hold the
    nearest good frame); a longer gap is an error, listing the gaps.

    Parameters
    ----------
    path : str or path-like
        OpenFace CSV file.
    min_confidence : float, default=0.8
        Frames below this tracking confidence are gaps.
    max_gap : float or None, default=0.2
        Longest gap (seconds) that is interpolated; None interpolates every gap.
    frame_rate : float, default=None
        The video's frame rate, overriding the timestamps (some files' timestamps are
        wrong: py-feat's test file steps by 0.001 s); frame ``i`` is then at
        ``i / frame_rate``. None measures it from the timestamps.

    Returns
    -------
    angles : ndarray of shape (n_frames, 3)
        Pitch, yaw, roll in degrees.
    frame_rate : float
        Frame rate from the timestamps (snapped to a nominal rate), or the one given.
    gaps : list of (float, float)
        Start and end times (seconds) of the interpolated gaps.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from sklearn_headmotion.datasets import read_openface_csv
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = Path(folder.name) / "clip.csv"
    >>> rows = [f"{i / 25:.2f}, 0.98, 1, 0.1, 0.0, 0.0" for i in range(25)]
    >>> _ = path.write_text(
    ...     "timestamp, confidence, success, pose_Rx, pose_Ry, pose_Rz\\n" + "\\n".join(rows)
    ... )
    >>> angles, frame_rate, gaps = read_openface_csv(path)
    >>> angles[0].round(2), frame_rate, gaps  # Rx of 0.1 rad is a nod of 5.73 degrees
    (array([5.73, 0.  , 0.  ]), 25.0, [])
    >>> folder.cleanup()
    """
    header, rows = _read_table(path)
    table = _columns(
        path, header, rows, ["timestamp", "confidence", "success", "pose_Rx", "pose_Ry", "pose_Rz"]
    )
    times, confidence, success = table[:, 0], table[:, 1], table[:, 2]
    if frame_rate is None:
        frame_rate = frame_rate_from_times(times, path)
    else:
        frame_rate = float(frame_rate)
        times = np.arange(len(times)) / frame_rate
    radians = table[:, 3:]
    good = (success > 0) & (confidence >= min_confidence) & np.all(np.isfinite(radians), axis=1)
    # OpenFace: R = Rx Ry Rz in the camera frame (x right, y down, z away). The change to
    # the package's frame (x the subject's left, y up, z towards the camera) is a half
    # turn about x, which negates the y and z angles.
    angles = np.full_like(radians, np.nan)
    if good.any():
        angles[good] = _pitch_yaw_roll(
            Rotation.from_euler("XYZ", radians[good] * np.array([1.0, -1.0, -1.0]))
        )
    if not good.any():
        raise PoseFileError(
            f"{os.fspath(path)!r}: no frame is tracked with confidence >= {min_confidence}.",
            path=path,
        )
    gaps = [(a, b) for a, b, bad in runs(~good) if bad]
    long_gaps = [
        (times[a], times[b - 1])
        for a, b in gaps
        if max_gap is not None and (b - a) / frame_rate > max_gap
    ]
    if long_gaps:
        shown = ", ".join(f"{s:.2f}-{e:.2f} s" for s, e in long_gaps[:5])
        raise PoseFileError(
            f"{os.fspath(path)!r}: {len(long_gaps)} tracking gap(s) longer than "
            f"max_gap={max_gap} s ({shown}). Raise max_gap to interpolate them, or cut "
            "the recording.",
            path=path,
        )
    index = np.flatnonzero(good)
    filled = np.column_stack(
        [np.interp(np.arange(len(times)), index, angles[index, d]) for d in range(3)]
    )
    return filled, frame_rate, [(float(times[a]), float(times[b - 1])) for a, b in gaps]


def _pitch_yaw_roll(rotation):
    """Pitch, yaw, roll (degrees) of rotations in the package's frame.

    The frame is X to the subject's left, Y up, Z the direction the subject faces; the
    angles are the intrinsic yaw-pitch-roll decomposition ``R = R_y(yaw) R_x(pitch)
    R_z(roll)``, the one every reader uses.
    """
    yaw, pitch, roll = rotation.as_euler("YXZ", degrees=True).T
    return np.column_stack([pitch, yaw, roll])


@contextlib.contextmanager
def _atomic_open(path, *, overwrite, **kwargs):
    """Write a text file whole or not at all (see ``sklearn_headmotion._files``)."""
    with (
        atomic_output(path, overwrite=overwrite) as temporary,
        open(temporary, "w", encoding="utf-8", **kwargs) as handle,
    ):
        yield handle


def _check_angles(head, what):
    head = np.asarray(head, dtype=float)
    if head.ndim != 2 or head.shape[1] != 3:
        raise ValueError(f"{what}: head motion must have shape (n_frames, 3), got {head.shape}.")
    if len(head) == 0:
        raise ValueError(f"{what}: head motion has 0 frames; at least 1 is needed.")
    if not np.all(np.isfinite(head)):
        raise ValueError(f"{what}: head motion contains NaN or infinite angles.")
    return head


#: The parameters every writer of head motion takes (:func:`write_head_csv`, BVH, glTF,
#: Live Link Face), validated alike.
WRITER_CONSTRAINTS = {
    "path": [str, os.PathLike],
    "head": ["array-like"],
    "frame_rate": [Interval(Real, 0, 10000, closed="neither")],
    "overwrite": ["boolean"],
}

#: Their docstring entries (``{path}``, ``{head}``, ``{overwrite}``).
WRITER_DOCS = {
    "path": "path : str or path-like\n        Output file.",
    "head": "head : array-like of shape (n_frames, 3)\n        Pitch, yaw, roll in degrees.",
    "overwrite": (
        "overwrite : bool, default=False\n        Replace an existing file; without it an "
        "existing ``path`` is an error."
    ),
}


@validate_params(
    {**WRITER_CONSTRAINTS, "start_time": [Interval(Real, None, None, closed="neither")]},
    prefer_skip_nested_validation=True,
)
@Substitution(**WRITER_DOCS)
def write_head_csv(  # noqa: D417 (shared doc)
    path, head, frame_rate, *, start_time=0.0, overwrite=False
):
    """Write head motion as CSV: ``time_s, pitch_deg, yaw_deg, roll_deg``.

    Parameters
    ----------
    {path}
    {head}
    frame_rate : float
        Frame rate; frame ``i`` is written at ``start_time + i / frame_rate``.
    start_time : float, default=0.0
        Time of the first frame.
    {overwrite}

    Examples
    --------
    >>> import os
    >>> import tempfile
    >>> from sklearn_headmotion.datasets import write_head_csv
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = os.path.join(folder, "still.csv")
    ...     write_head_csv(path, [[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]], frame_rate=25)
    ...     print(open(path).read().splitlines()[2])  # the second frame, 40 ms in
    0.040000,1.000000,2.000000,3.000000
    """
    head = _check_angles(head, os.fspath(path))
    times = start_time + np.arange(len(head)) / frame_rate
    with _atomic_open(path, overwrite=overwrite, newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(HEAD_CSV_COLUMNS)
        for t, row in zip(times, head):
            writer.writerow([f"{t:.6f}"] + [f"{v:.6f}" for v in row])
