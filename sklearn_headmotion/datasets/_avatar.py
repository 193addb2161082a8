"""Files that avatar tools import: an animated glTF head, a Live Link Face CSV.

Axes. The package's frame is right-handed with X to the subject's left, Y up and Z the
direction the subject faces, and a pose is the intrinsic rotation ``R_y(yaw) R_x(pitch)
R_z(roll)`` (see :func:`~sklearn_headmotion.datasets.read_bvh`). glTF 2.0 uses the same
frame (a model faces +Z, +Y is up, right-handed), so a glTF rotation is that rotation
as it is; Unity (and the VMC protocol) is left-handed with X to the right, which
mirrors X: :func:`vmc_quaternions`.
"""

import json
import os
import struct
from numbers import Real

import numpy as np
from scipy.spatial.transform import Rotation

from .._compat import Interval, validate_params
from .._docstrings import Substitution
from .._files import atomic_output
from .._version import __version__
from ._io import WRITER_CONSTRAINTS, WRITER_DOCS, _atomic_open, _check_angles

__all__ = ["head_quaternions", "vmc_quaternions", "write_gltf", "write_live_link_csv"]


@validate_params({"head": ["array-like"]}, prefer_skip_nested_validation=True)
def head_quaternions(head):
    """Unit quaternions ``(x, y, z, w)`` of poses in the package's (and glTF's) frame.

    Parameters
    ----------
    head : array-like of shape (n_frames, 3)
        Pitch, yaw, roll in degrees.

    Returns
    -------
    ndarray of shape (n_frames, 4)
        The rotation ``R_y(yaw) R_x(pitch) R_z(roll)`` of every pose.

    Examples
    --------
    >>> head_quaternions([[90.0, 0.0, 0.0]]).round(4)  # a nod: about +X
    array([[0.7071, 0.    , 0.    , 0.7071]])
    """
    pitch, yaw, roll = _check_angles(head, "head_quaternions").T
    angles = np.column_stack([yaw, pitch, roll])
    return Rotation.from_euler("YXZ", angles, degrees=True).as_quat()


@validate_params({"head": ["array-like"]}, prefer_skip_nested_validation=True)
def vmc_quaternions(head):
    """Unit quaternions ``(x, y, z, w)`` of poses in Unity's axes, as VMC sends them.

    Unity is left-handed, X to the right, Y up, Z forward: mirroring the package's X
    axis keeps the rotation's ``x`` and ``w`` and negates ``y`` and ``z``. So in Unity a
    positive pitch turns the nose down (rotation about +X), a positive yaw turns it to
    the subject's left (about -Y), a positive roll tilts the top of the head to the
    subject's right (about -Z).

    Parameters
    ----------
    head : array-like of shape (n_frames, 3)
        The package's pitch, yaw, roll in degrees.

    Returns
    -------
    ndarray of shape (n_frames, 4)
        For the ``/VMC/Ext/Bone/Pos`` messages of the head bone.

    See Also
    --------
    head_quaternions : The same rotations in the package's axes.

    Examples
    --------
    >>> from sklearn_headmotion.datasets import vmc_quaternions
    >>> vmc_quaternions([[90.0, 0.0, 0.0], [0.0, 90.0, 0.0]]).round(4)  # a nod, a turn
    array([[ 0.7071, -0.    , -0.    ,  0.7071],
           [ 0.    , -0.7071, -0.    ,  0.7071]])
    """
    return head_quaternions(head) * np.array([1.0, -1.0, -1.0, 1.0])


def pitch_yaw_roll_from_vmc(quaternions):
    """The inverse of :func:`vmc_quaternions`: pitch, yaw, roll in degrees."""
    package = np.asarray(quaternions, dtype=float) * np.array([1.0, -1.0, -1.0, 1.0])
    yaw, pitch, roll = Rotation.from_quat(package).as_euler("YXZ", degrees=True).T
    return np.column_stack([pitch, yaw, roll])


# glTF's component type of 32-bit floats, and its chunk types.
_FLOAT = 5126
_JSON_CHUNK, _BIN_CHUNK = 0x4E4F534A, 0x004E4942


@validate_params(WRITER_CONSTRAINTS, prefer_skip_nested_validation=True)
@Substitution(**WRITER_DOCS)
def write_gltf(path, head, frame_rate, *, overwrite=False):  # noqa: D417 (shared doc)
    """Write head motion as a glTF 2.0 binary (``.glb``) with an animated head node.

    The scene has one node, ``Head``, and one animation, ``head motion``: a rotation
    keyframe per frame at ``t = i / frame_rate`` (linear interpolation of unit
    quaternions), so the animation lasts ``(n_frames - 1) / frame_rate`` seconds.
    glTF's axes are the package's (the model faces +Z, +Y up, +X its left), so the
    rotations are the poses as they are. Blender (File > Import > glTF 2.0) and
    three.js (``GLTFLoader``) open it; parent a head model to the ``Head`` node, or
    retarget its animation to your rig's head bone.

    Parameters
    ----------
    {path}
    {head}
    frame_rate : float
        Frames per second.
    {overwrite}

    Examples
    --------
    >>> import os
    >>> import tempfile
    >>> from sklearn_headmotion.datasets import write_gltf
    >>> turn = [[0.0, 10.0 * t, 0.0] for t in range(25)]
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     write_gltf(os.path.join(folder, "turn.glb"), turn, frame_rate=25)
    ...     print(open(os.path.join(folder, "turn.glb"), "rb").read(4))  # glTF's magic
    b'glTF'
    """
    head = _check_angles(head, os.fspath(path))
    times = (np.arange(len(head)) / frame_rate).astype("<f4")
    rotations = head_quaternions(head).astype("<f4")
    binary = times.tobytes() + rotations.tobytes()
    document = {
        "asset": {"version": "2.0", "generator": f"sklearn_headmotion {__version__}"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "Head"}],
        "buffers": [{"byteLength": len(binary)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": times.nbytes},
            {"buffer": 0, "byteOffset": times.nbytes, "byteLength": rotations.nbytes},
        ],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": _FLOAT,
                "count": len(times),
                "type": "SCALAR",
                "min": [float(times[0])],
                "max": [float(times[-1])],
            },
            {"bufferView": 1, "componentType": _FLOAT, "count": len(times), "type": "VEC4"},
        ],
        "animations": [
            {
                "name": "head motion",
                "channels": [{"sampler": 0, "target": {"node": 0, "path": "rotation"}}],
                "samplers": [{"input": 0, "output": 1, "interpolation": "LINEAR"}],
            }
        ],
    }
    content = json.dumps(document, separators=(",", ":")).encode()
    content += b" " * (-len(content) % 4)  # chunks are 4-byte aligned: JSON pads with spaces
    binary += b"\0" * (-len(binary) % 4)
    total = 12 + 8 + len(content) + 8 + len(binary)
    with atomic_output(path, overwrite=overwrite) as temporary, open(temporary, "wb") as handle:
        handle.write(struct.pack("<4sII", b"glTF", 2, total))
        handle.write(struct.pack("<II", len(content), _JSON_CHUNK) + content)
        handle.write(struct.pack("<II", len(binary), _BIN_CHUNK) + binary)


#: The 52 ARKit blend shapes, in the order Live Link Face writes its CSV columns.
ARKIT_BLEND_SHAPES = (
    "EyeBlinkLeft", "EyeLookDownLeft", "EyeLookInLeft", "EyeLookOutLeft", "EyeLookUpLeft",
    "EyeSquintLeft", "EyeWideLeft", "EyeBlinkRight", "EyeLookDownRight", "EyeLookInRight",
    "EyeLookOutRight", "EyeLookUpRight", "EyeSquintRight", "EyeWideRight", "JawForward",
    "JawRight", "JawLeft", "JawOpen", "MouthClose", "MouthFunnel", "MouthPucker", "MouthRight",
    "MouthLeft", "MouthSmileLeft", "MouthSmileRight", "MouthFrownLeft", "MouthFrownRight",
    "MouthDimpleLeft", "MouthDimpleRight", "MouthStretchLeft", "MouthStretchRight",
    "MouthRollLower", "MouthRollUpper", "MouthShrugLower", "MouthShrugUpper", "MouthPressLeft",
    "MouthPressRight", "MouthLowerDownLeft", "MouthLowerDownRight", "MouthUpperUpLeft",
    "MouthUpperUpRight", "BrowDownLeft", "BrowDownRight", "BrowInnerUp", "BrowOuterUpLeft",
    "BrowOuterUpRight", "CheekPuff", "CheekSquintLeft", "CheekSquintRight", "NoseSneerLeft",
    "NoseSneerRight", "TongueOut",
)  # fmt: skip

#: The head and eye columns after the blend shapes.
HEAD_AND_EYE_COLUMNS = (
    "HeadYaw", "HeadPitch", "HeadRoll", "LeftEyeYaw", "LeftEyePitch", "LeftEyeRoll",
    "RightEyeYaw", "RightEyePitch", "RightEyeRoll",
)  # fmt: skip

#: The header of a Live Link Face CSV.
LIVE_LINK_HEADER = ("Timecode", "BlendshapeCount", *ARKIT_BLEND_SHAPES, *HEAD_AND_EYE_COLUMNS)


def live_link_timecode(seconds, timecode_rate):
    """``HH:MM:SS:FF.mmm``: frame ``FF`` at ``timecode_rate`` and its fraction."""
    frames = seconds * timecode_rate
    whole = int(np.floor(frames + 1e-9))
    fraction = min(max(frames - whole, 0.0), 0.999)
    second, frame = divmod(whole, int(round(timecode_rate)))
    minute, second = divmod(second, 60)
    hour, minute = divmod(minute, 60)
    return f"{hour:02d}:{minute:02d}:{second:02d}:{frame:02d}.{int(fraction * 1000):03d}"


@validate_params(
    {**WRITER_CONSTRAINTS, "timecode_rate": [Interval(Real, 0, 1000, closed="neither")]},
    prefer_skip_nested_validation=True,
)
@Substitution(**WRITER_DOCS)
def write_live_link_csv(  # noqa: D417 (shared doc)
    path, head, frame_rate, *, timecode_rate=60.0, overwrite=False
):
    """Write head motion as the CSV that Unreal's Live Link Face app records.

    The columns are those of the app's recordings: ``Timecode`` (``HH:MM:SS:FF.mmm``,
    frame ``FF`` at ``timecode_rate`` and its fraction in thousandths), then
    ``BlendshapeCount`` (61), the 52 ARKit blend shapes, ``HeadYaw``, ``HeadPitch``,
    ``HeadRoll`` and the six eye angles. The head angles are the package's pitch, yaw
    and roll in radians, with its signs (yaw > 0 turns the nose to the subject's left,
    pitch > 0 down, roll > 0 tilts the top of the head to the subject's right); every
    other curve is 0. One row per frame of ``head``. Unreal's Live Link Face importer
    and the Blender and Maya importers for the app's CSV read it; where a rig turns
    the other way, flip the sign in its mapping (the app's own signs depend on how the
    phone is held).

    Parameters
    ----------
    {path}
    {head}
    frame_rate : float
        Frames per second of ``head``.
    timecode_rate : float, default=60.0
        Frame rate of the timecode (the app records at 60).
    {overwrite}

    Examples
    --------
    >>> from pathlib import Path
    >>> from tempfile import TemporaryDirectory
    >>> from sklearn_headmotion.datasets import write_live_link_csv
    >>> with TemporaryDirectory() as folder:
    ...     write_live_link_csv(Path(folder) / "tilt.csv", [[0.0, 0.0, 5.0]] * 60, frame_rate=60)
    ...     print((Path(folder) / "tilt.csv").read_text().split(",")[:2])
    ['Timecode', 'BlendshapeCount']
    """
    head = _check_angles(head, os.fspath(path))
    zeros = ",".join(["0"] * len(ARKIT_BLEND_SHAPES))
    eyes = ",".join(["0"] * 6)
    count = len(ARKIT_BLEND_SHAPES) + len(HEAD_AND_EYE_COLUMNS)
    lines = [",".join(LIVE_LINK_HEADER)]
    for i, (pitch, yaw, roll) in enumerate(np.radians(head)):
        timecode = live_link_timecode(i / frame_rate, timecode_rate)
        lines.append(f"{timecode},{count},{zeros},{yaw:.7f},{pitch:.7f},{roll:.7f},{eyes}")
    with _atomic_open(path, overwrite=overwrite, newline="") as handle:
        handle.write("\n".join(lines) + "\n")
