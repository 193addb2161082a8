"""Readers and writers of head-motion files: our CSV, OpenFace 2.x CSV, BVH.

Every reader returns angles in the package's convention: degrees, columns
``[pitch, yaw, roll]``, pitch > 0 nose down, yaw > 0 nose to the subject's left, roll > 0
top of the head to the subject's right. The Euler angles are the intrinsic sequence
yaw (about the vertical axis), then pitch (about the left-right axis), then roll (about
the nose axis).
"""

import contextlib
import csv
import os
import warnings
from numbers import Real

import numpy as np
from scipy.spatial.transform import Rotation

from .._compat import Interval, StrOptions, validate_params
from .._files import atomic_output
from .._sequences import runs

__all__ = ["read_bvh", "read_head_csv", "read_openface_csv", "write_bvh", "write_head_csv"]

HEAD_CSV_COLUMNS = ("time_s", "pitch_deg", "yaw_deg", "roll_deg")
# Frame intervals may deviate from the median by 1% or 1.5 ms (timestamps rounded to
# milliseconds, as OpenFace writes them); more means dropped or irregular frames.
_UNIFORM_RTOL, _UNIFORM_ATOL = 0.01, 1.5e-3


def read_text_lines(path, what="Pose file"):
    """The lines of a UTF-8 text file (a byte-order mark is dropped), or a clear error.

    Only regular files are read: a FIFO or a device named like a data file would block
    or never end.
    """
    if os.path.exists(path) and not os.path.isfile(path):
        raise ValueError(f"{os.fspath(path)!r} is not a regular file; {what.lower()}s must be.")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{what} not found: {os.fspath(path)!r}.")
    try:
        # utf-8-sig: a byte-order mark (spreadsheet exports) is not part of the first name.
        with open(path, newline="", encoding="utf-8-sig") as handle:
            return handle.read().splitlines()
    except UnicodeDecodeError as err:
        raise ValueError(
            f"{os.fspath(path)!r} is not UTF-8 text (byte {err.start}: "
            f"{err.object[err.start : err.start + 1]!r}); save it as UTF-8."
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
        raise ValueError(f"{os.fspath(path)!r} is empty.")
    header = [name.strip() for name in rows[0]]
    return header, [r for r in rows[1:] if any(cell.strip() for cell in r)]


def _columns(path, header, rows, names):
    """Float columns by name, with errors naming the file, the column and the row."""
    missing = [n for n in names if n not in header]
    if missing:
        raise ValueError(f"{os.fspath(path)!r} lacks the column(s) {missing}; it has {header}.")
    if not rows:
        raise ValueError(f"{os.fspath(path)!r} has a header but no data rows.")
    index = [header.index(n) for n in names]
    out = np.empty((len(rows), len(names)))
    for r, row in enumerate(rows):
        for c, i in enumerate(index):
            try:
                out[r, c] = float(row[i])
            except (ValueError, IndexError):
                value = row[i] if i < len(row) else "<missing>"
                raise ValueError(
                    f"{os.fspath(path)!r}, data row {r + 1}: column {names[c]!r} is "
                    f"{value!r}, not a number."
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
        raise ValueError(f"{os.fspath(path)!r} has {len(times)} frame(s); at least 2 needed.")
    steps = np.diff(times)
    bad = np.flatnonzero(steps <= 0)
    if len(bad):
        raise ValueError(
            f"{os.fspath(path)!r}: timestamps are not increasing at data row {bad[0] + 2} "
            f"({times[bad[0]]} s then {times[bad[0] + 1]} s)."
        )
    step = np.median(steps)
    uneven = np.flatnonzero(np.abs(steps - step) > max(_UNIFORM_RTOL * step, _UNIFORM_ATOL))
    if len(uneven):
        raise ValueError(
            f"{os.fspath(path)!r}: frames are not evenly spaced ({len(uneven)} interval(s) "
            f"differ from {step:.6g} s by more than 1% or 1.5 ms, first after "
            f"{times[uneven[0]]} s). "
            "Resample the recording to a constant frame rate first."
        )
    # Over the whole span (more precise than one interval).
    return snap_frame_rate((len(times) - 1) / (times[-1] - times[0]))


#: Larger angles are not a head's rotation in degrees (wrong units or a broken file).
_MAX_ABS_DEGREES = 360.0


def _check_finite(angles, path, first_row=1):
    bad = np.flatnonzero(~np.all(np.isfinite(angles), axis=1))
    if len(bad):
        raise ValueError(
            f"{os.fspath(path)!r}: {len(bad)} row(s) with NaN or infinite angles, first at "
            f"data row {bad[0] + first_row}."
        )


def _check_degrees(angles, path, first_row=1):
    """Angles of a head's rotation: finite and within +-360 degrees."""
    _check_finite(angles, path, first_row)
    large = np.flatnonzero(np.any(np.abs(angles) > _MAX_ABS_DEGREES, axis=1))
    if len(large):
        row = large[0]
        raise ValueError(
            f"{os.fspath(path)!r}: {len(large)} row(s) with angles beyond +-360 degrees, "
            f"first at data row {row + first_row} ({angles[row].tolist()}): not head "
            "rotations in degrees."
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
        raise ValueError(
            f"{os.fspath(path)!r}: no frame is tracked with confidence >= {min_confidence}."
        )
    gaps = [(a, b) for a, b, bad in runs(~good) if bad]
    long_gaps = [
        (times[a], times[b - 1])
        for a, b in gaps
        if max_gap is not None and (b - a) / frame_rate > max_gap
    ]
    if long_gaps:
        shown = ", ".join(f"{s:.2f}-{e:.2f} s" for s, e in long_gaps[:5])
        raise ValueError(
            f"{os.fspath(path)!r}: {len(long_gaps)} tracking gap(s) longer than "
            f"max_gap={max_gap} s ({shown}). Raise max_gap to interpolate them, or cut "
            "the recording."
        )
    index = np.flatnonzero(good)
    filled = np.column_stack(
        [np.interp(np.arange(len(times)), index, angles[index, d]) for d in range(3)]
    )
    return filled, frame_rate, [(float(times[a]), float(times[b - 1])) for a, b in gaps]


def _parse_bvh(path):
    tokens_by_line = [line.split() for line in read_text_lines(path, "BVH file")]
    joints, parents, stack, channel_count = {}, {}, [], 0
    offsets, children = {}, {}
    line_no = 0
    for line_no, tokens in enumerate(tokens_by_line):
        if not tokens:
            continue
        key = tokens[0].upper()
        if key in ("ROOT", "JOINT"):
            name = " ".join(tokens[1:])
            if name in parents:
                raise ValueError(
                    f"{os.fspath(path)!r}, line {line_no + 1}: a second joint named {name!r}; "
                    "joint names must be unique to say which one is the head."
                )
            parents[name] = next((j for j in reversed(stack) if j is not None), None)
            children.setdefault(parents[name], []).append(name)
            stack.append(name)
        elif key == "END":
            stack.append(None)
            children.setdefault(next((j for j in reversed(stack) if j), None), []).append(None)
        elif key == "OFFSET" and stack:
            offsets[_offset_key(stack)] = _offset(tokens, path, line_no)
        elif key == "}":
            if not stack:
                raise ValueError(f"{os.fspath(path)!r}, line {line_no + 1}: unbalanced '}}'.")
            stack.pop()
        elif key == "CHANNELS":
            try:
                n = int(tokens[1])
            except (IndexError, ValueError):
                raise ValueError(
                    f"{os.fspath(path)!r}, line {line_no + 1}: CHANNELS needs a count, got "
                    f"{' '.join(tokens)!r}."
                ) from None
            if not stack or stack[-1] is None:
                raise ValueError(
                    f"{os.fspath(path)!r}, line {line_no + 1}: CHANNELS outside a joint."
                )
            joints[stack[-1]] = (channel_count, tokens[2 : 2 + n])
            channel_count += n
        elif key == "MOTION":
            break
    else:
        raise ValueError(f"{os.fspath(path)!r} has no MOTION section.")
    header = {}
    rows, row_lines = [], []
    for number, tokens in enumerate(tokens_by_line[line_no + 1 :], start=line_no + 2):
        if not tokens:
            continue
        key = tokens[0].lower()
        if key.startswith("frames") or (key == "frame" and tokens[1].lower().startswith("time")):
            name = "frames" if key.startswith("frames") else "frame_time"
            try:
                header[name] = (int if name == "frames" else float)(tokens[-1])
            except ValueError:
                raise ValueError(
                    f"{os.fspath(path)!r}, line {number}: {' '.join(tokens)!r} does not end "
                    f"in a {'whole number' if name == 'frames' else 'number'}."
                ) from None
        else:
            rows.append(tokens)
            row_lines.append(number)
    if header.get("frames") == 0 or not rows:
        raise ValueError(f"{os.fspath(path)!r} has no motion frames (Frames: 0 or no rows).")
    for tokens, number in zip(rows, row_lines):
        if len(tokens) != channel_count:
            raise ValueError(
                f"{os.fspath(path)!r}, line {number}: {len(tokens)} values, but the "
                f"hierarchy declares {channel_count} channels (a row cut short?)."
            )
    if "frame_time" not in header:
        raise ValueError(f"{os.fspath(path)!r} has no 'Frame Time' line.")
    if not (np.isfinite(header["frame_time"]) and header["frame_time"] > 0):
        raise ValueError(
            f"{os.fspath(path)!r}: Frame Time is {header['frame_time']}; it must be a "
            "positive number of seconds per frame."
        )
    try:
        motion = np.array(rows, dtype=float)
    except ValueError:
        for tokens, number in zip(rows, row_lines):
            try:
                np.array(tokens, dtype=float)
            except ValueError:
                raise ValueError(
                    f"{os.fspath(path)!r}, line {number}: the MOTION row holds a value that "
                    f"is not a number ({' '.join(tokens[:6])} ...)."
                ) from None
        raise
    if motion.ndim != 2 or motion.shape[1] != channel_count:
        raise ValueError(
            f"{os.fspath(path)!r}: MOTION rows have {motion.shape[-1]} values but the "
            f"hierarchy declares {channel_count} channels."
        )
    if header.get("frames", len(motion)) != len(motion):
        raise ValueError(
            f"{os.fspath(path)!r} declares {header['frames']} frames but has {len(motion)}."
        )
    skeleton = {"offsets": offsets, "children": children}
    return joints, parents, motion, header["frame_time"], skeleton


def _offset_key(stack):
    """A joint's name, or ``(parent, "end")`` for the End Site of ``parent``."""
    if stack[-1] is not None:
        return stack[-1]
    return (next((j for j in reversed(stack) if j is not None), None), "end")


def _offset(tokens, path, line_no):
    try:
        return np.array([float(v) for v in tokens[1:4]])
    except ValueError:
        raise ValueError(
            f"{os.fspath(path)!r}, line {line_no + 1}: OFFSET needs three numbers, got "
            f"{' '.join(tokens)!r}."
        ) from None


def _dominant_axis(vector, share=0.7):
    """``"x"``, ``"y"`` or ``"z"`` if that axis holds ``share`` of ``vector``'s length."""
    norm = np.linalg.norm(vector)
    if not norm > 0:
        return None
    k = int(np.argmax(np.abs(vector)))
    return "xyz"[k] if abs(vector[k]) >= share * norm else None


def _skeleton_up_axis(parents, skeleton, head):
    """The up axis the offsets from the root to ``head`` run along, or None.

    A standing skeleton's spine and neck point up: their offsets, summed from the root's
    child down to the head, lie along the skeleton's up axis.
    """
    chain, name = [], head
    while parents.get(name) is not None:
        chain.append(name)
        name = parents[name]
    offsets = [skeleton["offsets"][j] for j in chain if j in skeleton["offsets"]]
    return _dominant_axis(np.sum(offsets, axis=0)) if offsets else None


def _head_bone_axis(skeleton, head):
    """The axis the head's bone (towards its first child or End Site) lies along."""
    child = (skeleton["children"].get(head) or [None])[0]
    offset = skeleton["offsets"].get(child if child is not None else (head, "end"))
    return None if offset is None else _dominant_axis(offset, share=0.9)


def _check_up_axis(path, parents, skeleton, head, up_axis):
    """The up axis to read with: the skeleton's when not given; a mismatch refused."""
    found = _skeleton_up_axis(parents, skeleton, head)
    if up_axis is None:
        return found if found in ("y", "z") else "y"
    if found in ("y", "z") and found != up_axis:
        raise ValueError(
            f"{os.fspath(path)!r}: its spine and neck run along {found.upper()} (a "
            f"{found.upper()}-up skeleton), but up_axis={up_axis!r} was given; read it with "
            f"up_axis={found!r}, or leave up_axis unset to follow the skeleton."
        )
    return up_axis


def _find_joint(path, joints, name, what="joint"):
    """The joint called ``name``, ignoring case and a namespace prefix (``mixamorig:``)."""
    wanted = name.lower()
    exact = [j for j in joints if j.lower() == wanted]
    matches = exact or [j for j in joints if j.split(":")[-1].lower() == wanted.split(":")[-1]]
    if len(matches) != 1:
        problem = "no" if not matches else f"{len(matches)} matching ({matches})"
        raise ValueError(
            f"{os.fspath(path)!r} has {problem} {what} {name!r}; its joints are {list(joints)}."
        )
    return matches[0]


def _local_rotation(path, joints, name, motion):
    """The rotation of one joint relative to its parent, from its Euler channels."""
    start, channels = joints[name]
    rotation = [
        (i, c[0].upper()) for i, c in enumerate(channels) if c.lower().endswith("rotation")
    ]
    if len(rotation) != 3:
        raise ValueError(
            f"{os.fspath(path)!r}: joint {name!r} has channels {channels}; three rotation "
            "channels are needed."
        )
    order = "".join(axis for _, axis in rotation)
    values = motion[:, [start + i for i, _ in rotation]]
    _check_finite(values, path)
    return Rotation.from_euler(order, values, degrees=True)


def _pitch_yaw_roll(rotation):
    """Pitch, yaw, roll (degrees) of rotations in the package's frame.

    The frame is X to the subject's left, Y up, Z the direction the subject faces; the
    angles are the intrinsic yaw-pitch-roll decomposition ``R = R_y(yaw) R_x(pitch)
    R_z(roll)``, the one every reader uses.
    """
    yaw, pitch, roll = rotation.as_euler("YXZ", degrees=True).T
    return np.column_stack([pitch, yaw, roll])


#: A Z-up skeleton facing -Y (Blender's convention) in the package's Y-up frame facing
#: +Z: x stays x (the character's left), y becomes -z, z becomes y.
_Z_UP_TO_Y_UP = Rotation.from_matrix([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


@validate_params(
    {
        "path": [str, os.PathLike],
        "joint": [str],
        "relative_to": [str, None],
        "up_axis": [StrOptions({"y", "z"}), None],
    },
    prefer_skip_nested_validation=True,
)
def read_bvh(path, *, joint="Head", relative_to=None, up_axis=None):
    """Read the rotation of a head joint of a BVH file, alone or down a chain of joints.

    Conversion: BVH is Y-up and right-handed with the character facing +Z, so its left
    is +X. A positive X rotation turns the nose down (pitch), a positive Y rotation
    turns it to the character's left (yaw) and a positive Z rotation tilts the top of the
    head to its right (roll). Each joint's Euler channels are composed in the order they
    are listed (BVH's intrinsic convention), and the result is decomposed as intrinsic
    yaw-pitch-roll, ``R = R_y(yaw) R_x(pitch) R_z(roll)`` (the decomposition of every
    reader of the package). A Z-up skeleton (``up_axis="z"``, as Blender and some
    motion-capture exports write them) faces -Y with its left at +X; its rotations are
    re-expressed in the Y-up frame first (``R' = C R C^T``, ``C`` taking +Z to +Y and -Y
    to +Z), so a nod is a pitch whichever way up the file was written.

    Parameters
    ----------
    path : str or path-like
        BVH file.
    joint : str, default="Head"
        Name of the head joint; case and a namespace prefix are ignored, so ``"Head"``
        finds ``mixamorig:Head``.
    relative_to : str, default=None
        An ancestor of ``joint``: the rotations of every joint below it down to
        ``joint`` (e.g. ``Neck`` and ``Head`` for ``relative_to="Spine2"``) are composed
        into one rotation of the head relative to that ancestor. On real skeletons the
        neck carries much of the head's motion. None reads ``joint`` alone, relative to
        its parent.
    up_axis : {"y", "z"} or None, default=None
        The skeleton's up axis: ``"y"`` (BVH's own convention; BEAT, GENEA, ZEGGS) or
        ``"z"`` (facing -Y). None follows the skeleton: the axis its joint offsets from
        the root to ``joint`` (spine and neck) run along, ``"y"`` where they say
        nothing. An axis given that the offsets contradict is an error naming both.

    Warns
    -----
    UserWarning
        The head joint's bone lies along X: a rotation about X twists that bone, so
        the pitch may not be a nod.

    Returns
    -------
    angles : ndarray of shape (n_frames, 3)
        Pitch, yaw, roll in degrees.
    frame_rate : float
        ``1 / Frame Time``, snapped to a nominal rate within 0.1%.
    """
    joints, parents, motion, frame_time, skeleton = _parse_bvh(path)
    head = _find_joint(path, joints, joint)
    up_axis = _check_up_axis(path, parents, skeleton, head, up_axis)
    if _head_bone_axis(skeleton, head) == "x":
        warnings.warn(
            f"{os.fspath(path)!r}: the bone of {head!r} lies along X, so a rotation about X "
            "is a twist of that bone, not a nod: check that the pitch is the head's nod "
            "(or read another joint).",
            UserWarning,
            stacklevel=2,
        )
    chain = [head]
    if relative_to is not None:
        ancestor = _find_joint(path, {j: None for j in parents}, relative_to, "ancestor")
        while parents.get(chain[-1]) not in (ancestor, None):
            chain.append(parents[chain[-1]])
        if parents.get(chain[-1]) != ancestor:
            raise ValueError(
                f"{os.fspath(path)!r}: {ancestor!r} is not an ancestor of {head!r}; its "
                f"ancestors are {chain[1:]}."
            )
    rotation = None
    for name in reversed(chain):  # from the ancestor's child down to the head
        local = (
            _local_rotation(path, joints, name, motion)
            if name in joints
            else Rotation.identity(len(motion))
        )
        rotation = local if rotation is None else rotation * local
    if up_axis == "z":
        rotation = _Z_UP_TO_Y_UP * rotation * _Z_UP_TO_Y_UP.inv()
    return _pitch_yaw_roll(rotation), snap_frame_rate(1.0 / frame_time)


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


@validate_params(
    {
        "path": [str, os.PathLike],
        "head": ["array-like"],
        "frame_rate": [Interval(Real, 0, 10000, closed="neither")],
        "start_time": [Interval(Real, None, None, closed="neither")],
        "overwrite": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def write_head_csv(path, head, frame_rate, *, start_time=0.0, overwrite=False):
    """Write head motion as CSV: ``time_s, pitch_deg, yaw_deg, roll_deg``.

    Parameters
    ----------
    path : str or path-like
        Output file.
    head : array-like of shape (n_frames, 3)
        Pitch, yaw, roll in degrees.
    frame_rate : float
        Frame rate; frame ``i`` is written at ``start_time + i / frame_rate``.
    start_time : float, default=0.0
        Time of the first frame.
    overwrite : bool, default=False
        Replace an existing file; without it an existing ``path`` is an error.
    """
    head = _check_angles(head, os.fspath(path))
    times = start_time + np.arange(len(head)) / frame_rate
    with _atomic_open(path, overwrite=overwrite, newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(HEAD_CSV_COLUMNS)
        for t, row in zip(times, head):
            writer.writerow([f"{t:.6f}"] + [f"{v:.6f}" for v in row])


# A minimal upright skeleton (centimeters): hips, spine, neck, head.
_SKELETON = (
    ("Hips", (0.0, 100.0, 0.0)),
    ("Spine", (0.0, 20.0, 0.0)),
    ("Neck", (0.0, 30.0, 0.0)),
    ("Head", (0.0, 10.0, 0.0)),
)


@validate_params(
    {
        "path": [str, os.PathLike],
        "head": ["array-like"],
        "frame_rate": [Interval(Real, 0, 10000, closed="neither")],
        "overwrite": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def write_bvh(path, head, frame_rate, *, overwrite=False):
    """Write head motion as a BVH animation of a small skeleton.

    The skeleton (Hips, Spine, Neck, Head, and an end site at the top of the head) stands
    still; the Head joint carries the rotation, as ``Zrotation Xrotation Yrotation``
    channels (the common BVH order), converted from the package's convention as
    :func:`read_bvh` describes. The file reads back with :func:`read_bvh` and opens in
    common BVH importers (Blender, MotionBuilder).

    Parameters
    ----------
    path : str or path-like
        Output file.
    head : array-like of shape (n_frames, 3)
        Pitch, yaw, roll in degrees.
    frame_rate : float
        Frame rate.
    overwrite : bool, default=False
        Replace an existing file; without it an existing ``path`` is an error.
    """
    head = _check_angles(head, os.fspath(path))
    pitch, yaw, roll = head.T
    zxy = Rotation.from_euler("YXZ", np.column_stack([yaw, pitch, roll]), degrees=True).as_euler(
        "ZXY", degrees=True
    )
    lines = ["HIERARCHY"]
    indent = ""
    for depth, (name, offset) in enumerate(_SKELETON):
        lines.append(f"{indent}{'ROOT' if depth == 0 else 'JOINT'} {name}")
        lines.append(f"{indent}{{")
        inner = indent + "  "
        lines.append(f"{inner}OFFSET {offset[0]:.2f} {offset[1]:.2f} {offset[2]:.2f}")
        channels = "Zrotation Xrotation Yrotation"
        if depth == 0:
            lines.append(f"{inner}CHANNELS 6 Xposition Yposition Zposition {channels}")
        else:
            lines.append(f"{inner}CHANNELS 3 {channels}")
        indent = inner
    lines += [
        f"{indent}End Site",
        f"{indent}{{",
        f"{indent}  OFFSET 0.00 15.00 0.00",
        f"{indent}}}",
    ]
    for depth in range(len(_SKELETON) - 1, -1, -1):
        lines.append("  " * depth + "}")
    lines += ["MOTION", f"Frames: {len(head)}", f"Frame Time: {1.0 / frame_rate:.8f}"]
    root = "0.000000 100.000000 0.000000 0.000000 0.000000 0.000000"
    still = " ".join(["0.000000"] * 3 * (len(_SKELETON) - 2))
    for z, x, y in zxy:
        lines.append(f"{root} {still} {z:.6f} {x:.6f} {y:.6f}")
    with _atomic_open(path, overwrite=overwrite) as handle:
        handle.write("\n".join(lines) + "\n")
