"""Talking-head generators' own pose files: LivePortrait, AniTalker, AniPortrait,
StyleTalk and DreamTalk, SadTalker.

Every reader returns ``(angles, frame_rate)``: pitch, yaw, roll in degrees in the
package's convention (pitch > 0 nose down, yaw > 0 nose to the subject's left, roll > 0
top of the head to the subject's right); every writer takes them. Each format's
rotation is rebuilt as the generator builds it and decomposed again in the package's
frame (x to the subject's left, y up, z the way the face looks), so that no angle is
copied across conventions by hand; the table of conventions, and how each was checked,
is in :data:`CONVENTIONS`.
"""

import os
import pickle
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from .._files import atomic_output, raise_if_unreadable
from .._safe_pickle import load_plain_pickle
from ..exceptions import PoseFileError
from ..features import Resampler
from ._io import _check_angles, _pitch_yaw_roll

__all__ = [
    "CONVENTIONS",
    "read_anitalker",
    "read_aniportrait",
    "read_liveportrait",
    "read_sadtalker",
    "read_styletalk",
    "write_anitalker",
    "write_aniportrait",
    "write_liveportrait",
    "write_sadtalker",
    "write_styletalk",
]

#: Frames per second each generator reads its pose files at (they store no rate).
ANITALKER_RATE = 25.0
ANIPORTRAIT_RATE = 30.0
STYLETALK_RATE = 25.0
SADTALKER_RATE = 25.0
#: LivePortrait's ``output_fps`` where no template gives one (its default).
LIVEPORTRAIT_RATE = 25.0
#: AniTalker divides its angles by 90 and clamps them to [-1, 1].
ANITALKER_LIMIT = 90.0
#: Deep3DFaceRecon's coefficients (StyleTalk, DreamTalk): 257 per frame, the angles
#: (radians) and the translation.
D3DFR_COEFFICIENTS, D3DFR_ANGLES, D3DFR_TRANSLATION = 257, slice(224, 227), slice(254, 257)
#: The face crop of a 256-pixel frame (``transform_params``: width, height, scale, and
#: the centre), written where no template gives one.
D3DFR_CROP = (256.0, 256.0, 1.0, 128.0, 128.0)
#: SadTalker's ``coeff_3dmm``: 64 expression coefficients, the angles (radians) and the
#: translation.
SADTALKER_COEFFICIENTS, SADTALKER_ANGLES = 70, slice(64, 67)

#: Per format: axis order, signs (as seen in the image), unit, rate, first-frame
#: convention, and how each was checked. The documentation shows this table.
CONVENTIONS = {
    "liveportrait": {
        "holds": "per frame a rotation matrix R (1, 3, 3), expression, scale, translation",
        "axes": "R is the transpose of Rz(roll) Ry(yaw) Rx(pitch) in keypoint space "
        "(x to the image's right, y down, z away from the camera)",
        "signs": "pitch > 0 nose down; yaw > 0 nose to the image's left (the subject's "
        "right); roll > 0 top of the head to the image's right (the subject's left)",
        "unit": "degrees (in get_rotation_matrix)",
        "rate": "output_fps of the template",
        "first_frame": "absolute (LivePortrait moves the source by the change from the "
        "first frame)",
        "checked": "the axes against get_rotation_matrix in src/utils/camera.py and the "
        "example templates (shake_face.pkl is a head shake: yaw); the signs from the code "
        "only (its keypoints' y axis points down)",
    },
    "anitalker": {
        "holds": "(T, 3) yaw, pitch, roll",
        "axes": "3DDFA_V2's matrix2angle of the face model's rotation Rz(roll) "
        "Ry(-yaw) Rx(pitch) (x to the image's right, y up, z towards the camera)",
        "signs": "pitch > 0 nose down; yaw > 0 nose to the image's left (the subject's "
        "right); roll > 0 top of the head to the image's left",
        "unit": "degrees, within +-90 (AniTalker divides by 90 and clamps to +-1)",
        "rate": "25 frames/s",
        "first_frame": "absolute",
        "checked": "the order, unit and range against AniTalker's code/demo.py; the signs "
        "from the code only (talking_face_preprocessing's extract_face_orientation.py, "
        "3DDFA_V2's utils/pose.py): no file with its video was available",
    },
    "aniportrait": {
        "holds": "(T, 6) three Euler angles and a translation",
        "axes": "scipy's as_euler('xyz') (R = Rz Ry Rx) of MediaPipe's facial "
        "transformation matrix (x to the image's right, y up, z towards the camera), "
        "relative to the first frame",
        "signs": "angle 1 > 0 nose down; angle 2 > 0 nose to the image's right; angle 3 > 0 "
        "top of the head to the image's left",
        "unit": "degrees; translation in MediaPipe's metric units",
        "rate": "30 frames/s",
        "first_frame": "relative to the first frame (R0^-1 Ri)",
        "checked": "against scripts/generate_ref_pose.py; the frame is MediaPipe's face "
        "geometry, the one of the package's own tracker",
    },
    "styletalk": {
        "holds": "coeff (T, 257) of Deep3DFaceRecon and transform_params (T, 5)",
        "axes": "Rz(z) Ry(y) Rx(x) of the face model (x to the image's right, y up, z "
        "towards the camera), angles at columns 224-226",
        "signs": "x > 0 nose down; y > 0 nose to the image's right; z > 0 top of the head "
        "to the image's left",
        "unit": "radians",
        "rate": "25 frames/s (one pose per output frame; the example files were cut from "
        "30-frames/s videos)",
        "first_frame": "absolute",
        "checked": "against Deep3DFaceRecon's compute_rotation, which the package's tracker "
        "follows on StyleTalk's videos, and DreamTalk's get_pose_params (core/utils.py)",
    },
    "sadtalker": {
        "holds": "coeff_3dmm (T, 70): 64 expression coefficients, 3 angles, 3 translations",
        "axes": "as styletalk (Deep3DFaceRecon's), angles at columns 64-66",
        "signs": "as styletalk",
        "unit": "radians",
        "rate": "25 frames/s",
        "first_frame": "absolute",
        "checked": "against SadTalker's use of Deep3DFaceRecon's coefficients "
        "(src/face3d, the pose at columns 64-69)",
    },
}


# ----------------------------------------------------------------- conventions


def _package_rotations(angles):
    """The rotations of the package's angles: R = Ry(yaw) Rx(pitch) Rz(roll)."""
    pitch, yaw, roll = np.asarray(angles, dtype=float).T
    return Rotation.from_euler("YXZ", np.column_stack([yaw, pitch, roll]), degrees=True)


#: A half turn about x: from a frame with y down and z away to the package's.
_HALF_TURN_X = np.diag([1.0, -1.0, -1.0])


def _liveportrait_matrices(angles):
    """LivePortrait's stored R per frame: (Rz Ry Rx)^T in keypoint space (y down)."""
    in_keypoint_space = _HALF_TURN_X @ _package_rotations(angles).as_matrix() @ _HALF_TURN_X
    return np.transpose(in_keypoint_space, (0, 2, 1))


def _liveportrait_angles(matrices):
    rotation = _HALF_TURN_X @ np.transpose(matrices, (0, 2, 1)) @ _HALF_TURN_X
    return _pitch_yaw_roll(Rotation.from_matrix(rotation))


def _xyz_angles(angles, signs=(1.0, 1.0, 1.0), degrees=True):
    """Extrinsic x, y, z angles (R = Rz Ry Rx) of the package's angles, signed."""
    return _package_rotations(angles).as_euler("xyz", degrees=degrees) * np.array(signs)


def _from_xyz(xyz, signs=(1.0, 1.0, 1.0), degrees=True):
    rotation = Rotation.from_euler("xyz", np.asarray(xyz, dtype=float) * signs, degrees=degrees)
    return _pitch_yaw_roll(rotation)


# ----------------------------------------------------------------- shared parts


def _check_file(path, suffix):
    raise_if_unreadable(path, "pose file")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"Pose file not found: {os.fspath(path)!r}.")
    if not os.fspath(path).lower().endswith(suffix):
        raise PoseFileError(f"{os.fspath(path)!r} is not a {suffix} file.", path=path)


def _resampled(angles, frame_rate, rate):
    """``angles`` at ``frame_rate`` resampled to ``rate`` (as long as the speech)."""
    if abs(frame_rate - rate) <= 1e-9 * rate:
        return angles
    return Resampler(source_rate=frame_rate, target_rate=rate).fit_transform([angles])[0]


def _template_frames(n_frames, n_template, template):
    """Which template frame each written frame takes: all of them, or warned.

    A longer template is used from its start (the rest is left out); a shorter one is
    played forwards and backwards, so that its expression never jumps.
    """
    if n_template == n_frames:
        return np.arange(n_frames)
    if n_template > n_frames:
        warnings.warn(
            f"the template {os.fspath(template)!r} has {n_template} frames and the motion "
            f"{n_frames}: its first {n_frames} are used.",
            UserWarning,
            stacklevel=4,
        )
        return np.arange(n_frames)
    warnings.warn(
        f"the template {os.fspath(template)!r} has {n_template} frames and the motion "
        f"{n_frames}: it is played forwards and backwards to the motion's length.",
        UserWarning,
        stacklevel=4,
    )
    cycle = np.concatenate([np.arange(n_template), np.arange(n_template - 2, 0, -1)])
    return cycle[np.arange(n_frames) % max(len(cycle), 1)]


def _write_bytes(path, write, overwrite):
    """Call ``write(handle)`` into ``path`` through a temporary: whole or not at all."""
    with atomic_output(path, overwrite=overwrite) as temporary, open(temporary, "wb") as out:
        write(out)
    return os.fspath(path)


def _load_npy(path, columns):
    _check_file(path, ".npy")
    try:
        table = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as err:
        raise PoseFileError(
            f"{os.fspath(path)!r} is not a readable .npy file ({err}).", path=path
        ) from None
    if table.ndim != 2 or table.shape[1] != columns or not len(table):
        raise PoseFileError(
            f"{os.fspath(path)!r} holds an array of shape {table.shape}; a (frames, "
            f"{columns}) array was expected.",
            path=path,
        )
    if not np.all(np.isfinite(table)):
        raise PoseFileError(f"{os.fspath(path)!r} holds NaN or infinite values.", path=path)
    return np.asarray(table, dtype=float)


def _load_mat(path, key, columns):
    from scipy.io import loadmat
    from scipy.io.matlab import MatReadError

    _check_file(path, ".mat")
    try:
        content = loadmat(path)
    except (MatReadError, ValueError, OSError, TypeError) as err:
        raise PoseFileError(
            f"{os.fspath(path)!r} is not a readable .mat file ({err}).", path=path
        ) from None
    table = content.get(key)
    if table is None or table.ndim != 2 or table.shape[1] != columns or not len(table):
        found = {k: getattr(v, "shape", None) for k, v in content.items() if not k.startswith("_")}
        raise PoseFileError(
            f"{os.fspath(path)!r} has no {key!r} of shape (frames, {columns}); it holds {found}.",
            path=path,
        )
    if not np.all(np.isfinite(table)):
        raise PoseFileError(
            f"{os.fspath(path)!r}: {key!r} holds NaN or infinite values.", path=path
        )
    return content


# ----------------------------------------------------------------- LivePortrait


def _template_motion(template):
    content = load_plain_pickle(template)
    motion = content.get("motion") if isinstance(content, dict) else None
    if not isinstance(motion, list) or not motion or not all(isinstance(m, dict) for m in motion):
        raise PoseFileError(
            f"{os.fspath(template)!r} is not a LivePortrait template: no 'motion' list of "
            "per-frame dicts.",
            path=template,
        )
    for i, frame in enumerate(motion):
        key = "R" if "R" in frame else "R_d"
        matrix = np.asarray(frame.get(key, np.empty(0)))
        if matrix.shape != (1, 3, 3):
            raise PoseFileError(
                f"{os.fspath(template)!r}: frame {i} has no rotation 'R' (or 'R_d') of "
                f"shape (1, 3, 3).",
                path=template,
            )
    return content, motion


def read_liveportrait(path, *, frame_rate=None):
    """A LivePortrait driving template (``.pkl``): its head angles and ``output_fps``.

    Read with an unpickler that builds only NumPy arrays and plain containers.
    """
    _check_file(path, ".pkl")
    content, motion = _template_motion(path)
    matrices = np.concatenate([np.asarray(m.get("R", m.get("R_d")), float) for m in motion])
    rate = frame_rate or float(content.get("output_fps") or LIVEPORTRAIT_RATE)
    return _liveportrait_angles(matrices), float(rate)


def _neutral_frame():
    """A frame of a face without expression, as LivePortrait's templates hold it."""
    return {
        "scale": np.array([[1.2]], dtype=np.float32),
        "exp": np.zeros((1, 21, 3), dtype=np.float32),
        "t": np.zeros((1, 3), dtype=np.float32),
    }


def write_liveportrait(path, head, frame_rate, *, template=None, overwrite=False):
    """Write a LivePortrait driving template with ``head``'s rotation.

    With ``template`` (a template of the user's own driving video) every field but the
    rotation is kept as it is, frame by frame, at the template's ``output_fps``;
    without, a face without expression at 25 frames/s.
    """
    head = _check_angles(head, os.fspath(path))
    if template is None:
        rate, content = LIVEPORTRAIT_RATE, None
    else:
        content, motion = _template_motion(template)
        rate = float(content.get("output_fps") or LIVEPORTRAIT_RATE)
    angles = _resampled(head, frame_rate, rate)
    matrices = _liveportrait_matrices(angles).astype(np.float32)
    if content is None:
        frames = [{**_neutral_frame(), "R": matrix[None]} for matrix in matrices]
        written = {
            "n_frames": len(frames),
            "output_fps": int(rate),
            "motion": frames,
            "c_eyes_lst": [np.array([[0.3, 0.3]], dtype=np.float32) for _ in frames],
            "c_lip_lst": [np.zeros((1, 1), dtype=np.float32) for _ in frames],
        }
    else:
        index = _template_frames(len(matrices), len(motion), template)
        frames = []
        for matrix, i in zip(matrices, index):
            frame = dict(motion[i])
            key = "R" if "R" in frame else "R_d"
            frame[key] = matrix[None].astype(np.asarray(frame[key]).dtype)
            frames.append(frame)
        written = {key: value for key, value in content.items() if key != "motion"}
        for key, value in content.items():
            if key.endswith("_lst") and isinstance(value, list) and len(value) == len(motion):
                written[key] = [value[i] for i in index]
        written.update(n_frames=len(frames), motion=frames)
    return _write_bytes(path, lambda out: pickle.dump(written, out, protocol=4), overwrite)


# ----------------------------------------------------------------- AniTalker


def read_anitalker(path, *, frame_rate=None):
    """AniTalker's pose ``.npy`` (T, 3): yaw, pitch, roll in degrees, 25 frames/s."""
    table = _load_npy(path, 3)
    yaw, pitch, roll = table.T
    return _from_xyz(np.column_stack([pitch, -yaw, roll])), float(frame_rate or ANITALKER_RATE)


def write_anitalker(path, head, frame_rate, *, template=None, overwrite=False):
    """AniTalker's pose ``.npy`` at 25 frames/s; angles beyond +-90 degrees are clipped
    (AniTalker clamps them there), with a warning."""
    head = _check_angles(head, os.fspath(path))
    pitch, minus_yaw, roll = _xyz_angles(_resampled(head, frame_rate, ANITALKER_RATE)).T
    table = np.column_stack([-minus_yaw, pitch, roll])
    beyond = np.abs(table) > ANITALKER_LIMIT
    if beyond.any():
        warnings.warn(
            f"{os.fspath(path)}: {int(beyond.any(axis=1).sum())} frame(s) turn beyond "
            f"+-{ANITALKER_LIMIT:g} degrees, AniTalker's range: clipped there.",
            UserWarning,
            stacklevel=3,
        )
        table = np.clip(table, -ANITALKER_LIMIT, ANITALKER_LIMIT)
    return _write_bytes(path, lambda out: np.save(out, table.astype(np.float32)), overwrite)


# ----------------------------------------------------------------- AniPortrait


def read_aniportrait(path, *, frame_rate=None):
    """AniPortrait's head-pose template ``.npy`` (T, 6), relative to its first frame."""
    table = _load_npy(path, 6)
    return _from_xyz(table[:, :3]), float(frame_rate or ANIPORTRAIT_RATE)


def write_aniportrait(path, head, frame_rate, *, template=None, overwrite=False):
    """AniPortrait's head-pose template at 30 frames/s, relative to the first frame; the
    translation is zero (the head turns in place)."""
    head = _check_angles(head, os.fspath(path))
    rotations = _package_rotations(_resampled(head, frame_rate, ANIPORTRAIT_RATE))
    relative = (rotations[0].inv() * rotations).as_euler("xyz", degrees=True)
    table = np.column_stack([relative, np.zeros((len(relative), 3))])
    return _write_bytes(path, lambda out: np.save(out, table), overwrite)


# ----------------------------------------------------------- StyleTalk, DreamTalk


def read_styletalk(path, *, frame_rate=None):
    """StyleTalk's and DreamTalk's pose ``.mat``: Deep3DFaceRecon's ``coeff`` (T, 257)."""
    coeff = _load_mat(path, "coeff", D3DFR_COEFFICIENTS)["coeff"]
    angles = _from_xyz(coeff[:, D3DFR_ANGLES], degrees=False)
    return angles, float(frame_rate or STYLETALK_RATE)


def _save_mat(path, arrays, overwrite):
    from scipy.io import savemat

    return _write_bytes(path, lambda out: savemat(out, arrays), overwrite)


def write_styletalk(path, head, frame_rate, *, template=None, overwrite=False):
    """StyleTalk's and DreamTalk's pose ``.mat`` at 25 frames/s.

    With ``template`` (such a file), every coefficient but the angles and the crop are
    kept; without, the other coefficients are 0, the translation 0 and the crop
    :data:`D3DFR_CROP` (a centred face of a 256-pixel frame), all that these generators
    read of the file being the angles, the translation and the crop.
    """
    head = _check_angles(head, os.fspath(path))
    radians = _xyz_angles(_resampled(head, frame_rate, STYLETALK_RATE), degrees=False)
    if template is None:
        coeff = np.zeros((len(radians), D3DFR_COEFFICIENTS), dtype=np.float32)
        crop = np.tile(np.array(D3DFR_CROP, dtype=np.float32), (len(radians), 1))
    else:
        content = _load_mat(template, "coeff", D3DFR_COEFFICIENTS)
        index = _template_frames(len(radians), len(content["coeff"]), template)
        coeff = content["coeff"][index].copy()
        crop = content.get("transform_params")
        if crop is None or len(crop) != len(content["coeff"]):
            raise PoseFileError(
                f"{os.fspath(template)!r} has no 'transform_params' beside its 'coeff'.",
                path=template,
            )
        crop = crop[index]
    coeff[:, D3DFR_ANGLES] = radians
    return _save_mat(path, {"coeff": coeff, "transform_params": crop}, overwrite)


# ----------------------------------------------------------------- SadTalker


def read_sadtalker(path, *, frame_rate=None):
    """SadTalker's coefficients ``.mat``: ``coeff_3dmm`` (T, 70), the angles at 64-66."""
    coeff = _load_mat(path, "coeff_3dmm", SADTALKER_COEFFICIENTS)["coeff_3dmm"]
    angles = _from_xyz(coeff[:, SADTALKER_ANGLES], degrees=False)
    return angles, float(frame_rate or SADTALKER_RATE)


def write_sadtalker(path, head, frame_rate, *, template=None, overwrite=False):
    """SadTalker's coefficients ``.mat`` at 25 frames/s.

    With ``template`` (SadTalker's own coefficients of the speech), the expression and
    the translation are kept; without, both are 0 (a face without expression, the head
    centred).
    """
    head = _check_angles(head, os.fspath(path))
    radians = _xyz_angles(_resampled(head, frame_rate, SADTALKER_RATE), degrees=False)
    if template is None:
        coeff = np.zeros((len(radians), SADTALKER_COEFFICIENTS), dtype=np.float32)
    else:
        content = _load_mat(template, "coeff_3dmm", SADTALKER_COEFFICIENTS)["coeff_3dmm"]
        coeff = content[_template_frames(len(radians), len(content), template)].copy()
    coeff[:, SADTALKER_ANGLES] = radians
    return _save_mat(path, {"coeff_3dmm": coeff}, overwrite)
