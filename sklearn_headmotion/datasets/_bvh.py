"""BVH files: the head's rotation read down a chain of joints, and head motion written.

:func:`read_bvh` composes each joint's Euler channels in the order the file lists them,
follows the skeleton's up axis (its spine and neck offsets) and converts to the
package's convention; :func:`write_bvh` writes a small skeleton whose head carries the
motion.
"""

import os
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from .._compat import StrOptions, validate_params
from .._docstrings import Substitution
from ..exceptions import PoseFileError
from ._io import (
    WRITER_CONSTRAINTS,
    WRITER_DOCS,
    _atomic_open,
    _check_angles,
    _check_finite,
    _pitch_yaw_roll,
    read_text_lines,
    snap_frame_rate,
)

__all__ = ["read_bvh", "write_bvh"]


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
                raise PoseFileError(
                    f"{os.fspath(path)!r}, line {line_no + 1}: a second joint named {name!r}; "
                    "joint names must be unique to say which one is the head.",
                    path=path,
                    line=line_no + 1,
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
                raise PoseFileError(
                    f"{os.fspath(path)!r}, line {line_no + 1}: unbalanced '}}'.",
                    path=path,
                    line=line_no + 1,
                )
            stack.pop()
        elif key == "CHANNELS":
            try:
                n = int(tokens[1])
            except (IndexError, ValueError):
                raise PoseFileError(
                    f"{os.fspath(path)!r}, line {line_no + 1}: CHANNELS needs a count, got "
                    f"{' '.join(tokens)!r}.",
                    path=path,
                    line=line_no + 1,
                ) from None
            if not stack or stack[-1] is None:
                raise PoseFileError(
                    f"{os.fspath(path)!r}, line {line_no + 1}: CHANNELS outside a joint.",
                    path=path,
                    line=line_no + 1,
                )
            joints[stack[-1]] = (channel_count, tokens[2 : 2 + n])
            channel_count += n
        elif key == "MOTION":
            break
    else:
        raise PoseFileError(f"{os.fspath(path)!r} has no MOTION section.", path=path)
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
                raise PoseFileError(
                    f"{os.fspath(path)!r}, line {number}: {' '.join(tokens)!r} does not end "
                    f"in a {'whole number' if name == 'frames' else 'number'}.",
                    path=path,
                    line=number,
                ) from None
        else:
            rows.append(tokens)
            row_lines.append(number)
    if header.get("frames") == 0 or not rows:
        raise PoseFileError(
            f"{os.fspath(path)!r} has no motion frames (Frames: 0 or no rows).", path=path
        )
    for tokens, number in zip(rows, row_lines):
        if len(tokens) != channel_count:
            raise PoseFileError(
                f"{os.fspath(path)!r}, line {number}: {len(tokens)} values, but the "
                f"hierarchy declares {channel_count} channels (a row cut short?).",
                path=path,
                line=number,
            )
    if "frame_time" not in header:
        raise PoseFileError(f"{os.fspath(path)!r} has no 'Frame Time' line.", path=path)
    if not (np.isfinite(header["frame_time"]) and header["frame_time"] > 0):
        raise PoseFileError(
            f"{os.fspath(path)!r}: Frame Time is {header['frame_time']}; it must be a "
            "positive number of seconds per frame.",
            path=path,
        )
    try:
        motion = np.array(rows, dtype=float)
    except ValueError:
        for tokens, number in zip(rows, row_lines):
            try:
                np.array(tokens, dtype=float)
            except ValueError:
                raise PoseFileError(
                    f"{os.fspath(path)!r}, line {number}: the MOTION row holds a value that "
                    f"is not a number ({' '.join(tokens[:6])} ...).",
                    path=path,
                    line=number,
                ) from None
        raise
    if motion.ndim != 2 or motion.shape[1] != channel_count:
        raise PoseFileError(
            f"{os.fspath(path)!r}: MOTION rows have {motion.shape[-1]} values but the "
            f"hierarchy declares {channel_count} channels.",
            path=path,
        )
    if header.get("frames", len(motion)) != len(motion):
        raise PoseFileError(
            f"{os.fspath(path)!r} declares {header['frames']} frames but has {len(motion)}.",
            path=path,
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
        raise PoseFileError(
            f"{os.fspath(path)!r}, line {line_no + 1}: OFFSET needs three numbers, got "
            f"{' '.join(tokens)!r}.",
            path=path,
            line=line_no + 1,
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
        raise PoseFileError(
            f"{os.fspath(path)!r}: its spine and neck run along {found.upper()} (a "
            f"{found.upper()}-up skeleton), but up_axis={up_axis!r} was given; read it with "
            f"up_axis={found!r}, or leave up_axis unset to follow the skeleton.",
            path=path,
        )
    return up_axis


def _find_joint(path, joints, name, what="joint"):
    """The joint called ``name``, ignoring case and a namespace prefix (``mixamorig:``)."""
    wanted = name.lower()
    exact = [j for j in joints if j.lower() == wanted]
    matches = exact or [j for j in joints if j.split(":")[-1].lower() == wanted.split(":")[-1]]
    if len(matches) != 1:
        problem = "no" if not matches else f"{len(matches)} matching ({matches})"
        raise PoseFileError(
            f"{os.fspath(path)!r} has {problem} {what} {name!r}; its joints are {list(joints)}.",
            path=path,
        )
    return matches[0]


def _local_rotation(path, joints, name, motion):
    """The rotation of one joint relative to its parent, from its Euler channels."""
    start, channels = joints[name]
    rotation = [
        (i, c[0].upper()) for i, c in enumerate(channels) if c.lower().endswith("rotation")
    ]
    if len(rotation) != 3:
        raise PoseFileError(
            f"{os.fspath(path)!r}: joint {name!r} has channels {channels}; three rotation "
            "channels are needed.",
            path=path,
        )
    order = "".join(axis for _, axis in rotation)
    values = motion[:, [start + i for i, _ in rotation]]
    _check_finite(values, path)
    return Rotation.from_euler(order, values, degrees=True)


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

    Returns
    -------
    angles : ndarray of shape (n_frames, 3)
        Pitch, yaw, roll in degrees.
    frame_rate : float
        ``1 / Frame Time``, snapped to a nominal rate within 0.1%.

    Warns
    -----
    UserWarning
        The head joint's bone lies along X: a rotation about X twists that bone, so
        the pitch may not be a nod.

    Examples
    --------
    >>> import os
    >>> import tempfile
    >>> import numpy as np
    >>> from sklearn_headmotion.datasets import read_bvh, write_bvh
    >>> nod = [[10.0 * np.sin(t / 4), 0.0, 0.0] for t in range(50)]
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     write_bvh(os.path.join(folder, "nod.bvh"), nod, frame_rate=25)
    ...     angles, frame_rate = read_bvh(os.path.join(folder, "nod.bvh"), joint="Head")
    >>> bool(np.allclose(angles, nod, atol=1e-4)), frame_rate
    (True, 25.0)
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
            raise PoseFileError(
                f"{os.fspath(path)!r}: {ancestor!r} is not an ancestor of {head!r}; its "
                f"ancestors are {chain[1:]}.",
                path=path,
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


# A minimal upright skeleton (centimeters): hips, spine, neck, head.
_SKELETON = (
    ("Hips", (0.0, 100.0, 0.0)),
    ("Spine", (0.0, 20.0, 0.0)),
    ("Neck", (0.0, 30.0, 0.0)),
    ("Head", (0.0, 10.0, 0.0)),
)


@validate_params(WRITER_CONSTRAINTS, prefer_skip_nested_validation=True)
@Substitution(**WRITER_DOCS)
def write_bvh(path, head, frame_rate, *, overwrite=False):  # noqa: D417 (shared doc)
    """Write head motion as a BVH animation of a small skeleton.

    The skeleton (Hips, Spine, Neck, Head, and an end site at the top of the head) stands
    still; the Head joint carries the rotation, as ``Zrotation Xrotation Yrotation``
    channels (the common BVH order), converted from the package's convention as
    :func:`read_bvh` describes. The file reads back with :func:`read_bvh` and opens in
    common BVH importers (Blender, MotionBuilder).

    Parameters
    ----------
    {path}
    {head}
    frame_rate : float
        Frame rate.
    {overwrite}

    Examples
    --------
    >>> import os
    >>> import tempfile
    >>> from sklearn_headmotion.datasets import write_bvh
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     write_bvh(os.path.join(folder, "still.bvh"), [[0.0, 0.0, 0.0]] * 10, frame_rate=30)
    ...     print(open(os.path.join(folder, "still.bvh")).readline().strip())
    HIERARCHY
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
