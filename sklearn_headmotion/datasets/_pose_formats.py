"""The registry of pose formats: every file of head motion the package reads or writes.

Each format (:data:`POSE_FORMATS`) has a name, its file extensions, a reader and/or a
writer, the frame rate of files that store none, and what it holds. :func:`read_pose`
and :func:`write_pose` go through it (the format told from the extension, and from the
content where generators share one: ``.npy`` by its columns, ``.mat`` by its
variables, ``.csv`` by its header); so do :func:`~sklearn_headmotion.datasets.
load_corpus`'s pose files, the readers of a system's outputs (``score``, ``compare
--predictions``), ``headmotion predict --format`` and ``headmotion convert``.
"""

import os
from collections.abc import Callable
from dataclasses import dataclass, field
from numbers import Real
from pathlib import Path

import numpy as np
from sklearn.utils import Bunch

from .._compat import Interval, StrOptions, validate_params
from .._files import raise_if_unreadable
from ..exceptions import PoseFileError
from . import _generator_formats as generators

__all__ = ["POSE_FORMATS", "PoseFormat", "pose_format_of", "read_pose", "write_pose"]

#: Videos, read through the tracker (the ``video`` extra).
VIDEO_SUFFIXES = (".mp4", ".mov", ".webm", ".mkv", ".avi", ".m4v", ".gif")


@dataclass(frozen=True)
class PoseFormat:
    """One format of head-motion files.

    Parameters
    ----------
    name : str
        What ``format=`` and ``--format`` call it.
    suffix : str
        Its file extension.
    holds : str
        What a file holds, in a line.
    read : callable or None
        ``read(path, **options) -> (angles, frame_rate[, gaps])``; None for a format
        written only.
    write : callable or None
        ``write(path, angles, frame_rate, template=None, overwrite=False)``; None for a
        format read only.
    frame_rate : float or None
        The rate a file of this format is read at when it stores none (a generator's).
    template : bool
        Whether a writer takes a template whose other fields it keeps.

    Examples
    --------
    >>> from sklearn_headmotion.datasets import POSE_FORMATS
    >>> POSE_FORMATS["anitalker"].suffix, POSE_FORMATS["anitalker"].frame_rate
    ('.npy', 25.0)
    """

    name: str
    suffix: str
    holds: str
    read: Callable | None = field(default=None, repr=False)
    write: Callable | None = field(default=None, repr=False)
    frame_rate: float | None = None
    template: bool = False


def _read_csv(path, **options):
    from ._io import read_head_csv

    return read_head_csv(path)


def _read_openface(path, *, frame_rate=None, min_confidence=0.8, max_gap=0.2, **options):
    from ._io import read_openface_csv

    return read_openface_csv(
        path, min_confidence=min_confidence, max_gap=max_gap, frame_rate=frame_rate
    )


def _read_bvh(path, *, joint="Head", relative_to=None, up_axis=None, **options):
    from ._bvh import read_bvh

    return read_bvh(path, joint=joint, relative_to=relative_to, up_axis=up_axis)


def _read_video(path, **options):
    from ._video import read_video

    video = read_video(path, with_audio=False)
    return video.head, float(video.frame_rate)


def _writer(module, function):
    """The package's writer ``module.function``, imported when it first writes."""

    def write(path, head, frame_rate, *, overwrite=False):
        from importlib import import_module

        writer = getattr(import_module(f"sklearn_headmotion.datasets.{module}"), function)
        writer(path, head, frame_rate, overwrite=overwrite)
        return os.fspath(path)

    return write


def _generator(name, suffix, holds, rate):
    return PoseFormat(
        name,
        suffix,
        holds,
        read=getattr(generators, f"read_{name}"),
        write=getattr(generators, f"write_{name}"),
        frame_rate=rate,
        template=name in ("liveportrait", "styletalk", "sadtalker"),
    )


#: Every format, by name.
POSE_FORMATS = {
    f.name: f
    for f in (
        PoseFormat(
            "csv",
            ".csv",
            "time_s, pitch_deg, yaw_deg, roll_deg (the package's CSV)",
            read=_read_csv,
            write=_writer("_io", "write_head_csv"),
        ),
        PoseFormat(
            "openface",
            ".csv",
            "OpenFace 2.x FeatureExtraction: pose_Rx/Ry/Rz",
            read=_read_openface,
        ),
        PoseFormat(
            "bvh",
            ".bvh",
            "a BVH skeleton's Head joint",
            read=_read_bvh,
            write=_writer("_bvh", "write_bvh"),
        ),
        PoseFormat(
            "glb",
            ".glb",
            "glTF 2.0 with an animated Head node",
            write=_writer("_avatar", "write_gltf"),
        ),
        PoseFormat(
            "livelink",
            ".csv",
            "Unreal's Live Link Face CSV (head and ARKit blend shapes)",
            write=_writer("_avatar", "write_live_link_csv"),
        ),
        _generator(
            "liveportrait",
            ".pkl",
            "LivePortrait's driving template: a rotation per frame, with expression",
            generators.LIVEPORTRAIT_RATE,
        ),
        _generator(
            "anitalker",
            ".npy",
            "AniTalker's pose (T, 3): yaw, pitch, roll",
            generators.ANITALKER_RATE,
        ),
        _generator(
            "aniportrait",
            ".npy",
            "AniPortrait's head-pose template (T, 6): angles and translation, relative",
            generators.ANIPORTRAIT_RATE,
        ),
        _generator(
            "styletalk",
            ".mat",
            "StyleTalk's and DreamTalk's pose: Deep3DFaceRecon coeff (T, 257)",
            generators.STYLETALK_RATE,
        ),
        _generator(
            "sadtalker",
            ".mat",
            "SadTalker's coefficients coeff_3dmm (T, 70)",
            generators.SADTALKER_RATE,
        ),
        PoseFormat("video", ".mp4", "a video, tracked (the video extra)", read=_read_video),
    )
}
#: The extensions of the files the package writes.
FILE_SUFFIXES = (".csv", ".bvh", ".glb", ".pkl", ".npy", ".mat")
#: Other names people call a format by.
ALIASES = {"dreamtalk": "styletalk", "gltf": "glb", "mp4": "video"}
#: The names ``format=`` takes.
FORMAT_NAMES = tuple(POSE_FORMATS) + tuple(ALIASES)


def _by_content(path, suffix):
    """The format of a file whose extension generators share, from its content."""
    if suffix == ".npy":
        try:
            shape = np.load(path, mmap_mode="r", allow_pickle=False).shape
        except (ValueError, OSError, EOFError) as err:
            raise PoseFileError(
                f"{os.fspath(path)!r} is not a readable .npy file ({err}).", path=path
            ) from None
        by_columns = {3: "anitalker", 6: "aniportrait"}
        if len(shape) == 2 and shape[1] in by_columns:
            return by_columns[shape[1]]
        raise PoseFileError(
            f"{os.fspath(path)!r} holds an array of shape {shape}: neither AniTalker's "
            "(frames, 3) nor AniPortrait's (frames, 6) pose.",
            path=path,
        )
    from scipy.io import whosmat
    from scipy.io.matlab import MatReadError

    try:
        names = {name for name, _, _ in whosmat(path)}
    except (MatReadError, ValueError, OSError, TypeError) as err:
        raise PoseFileError(
            f"{os.fspath(path)!r} is not a readable .mat file ({err}).", path=path
        ) from None
    for variable, name in (("coeff", "styletalk"), ("coeff_3dmm", "sadtalker")):
        if variable in names:
            return name
    raise PoseFileError(
        f"{os.fspath(path)!r} holds {sorted(names)}: neither StyleTalk's or DreamTalk's "
        "'coeff' nor SadTalker's 'coeff_3dmm'.",
        path=path,
    )


def _csv_format(path):
    from ._io import read_text_lines

    first = (read_text_lines(path) or [""])[0]
    header = [name.strip() for name in first.split(",")]
    if "pose_Rx" in header:
        return "openface"
    if header and header[0] == "Timecode":
        return "livelink"
    return "csv"


def pose_format_of(path, format=None, *, for_writing=False):
    """The :class:`PoseFormat` of ``path``: ``format`` if given, else from the file.

    Parameters
    ----------
    path : str or path-like
        The file.
    format : str, default=None
        A name of :data:`POSE_FORMATS` (or ``"dreamtalk"``, ``"gltf"``); None tells it
        from the extension and, for reading, the content.
    for_writing : bool, default=False
        The file is to be written: an extension that several formats share (``.npy``,
        ``.mat``) is an error without ``format``.

    Returns
    -------
    PoseFormat

    Raises
    ------
    ValueError
        An unknown format name or extension, a format whose extension is not the
        file's, or (for writing) an extension several formats share.
    """
    suffix = Path(path).suffix.lower()
    if format is not None:
        name = ALIASES.get(format, format)
        if name not in POSE_FORMATS:
            raise ValueError(f"unknown pose format {format!r}; one of {', '.join(FORMAT_NAMES)}.")
        chosen = POSE_FORMATS[name]
        video = name == "video" and suffix in VIDEO_SUFFIXES
        if suffix and suffix != chosen.suffix and not video:
            raise ValueError(
                f"the {name} format's files are {chosen.suffix}, not {os.fspath(path)!r}."
            )
        return chosen
    if suffix in VIDEO_SUFFIXES:
        return POSE_FORMATS["video"]
    able = "write" if for_writing else "read"
    sharing = [
        f.name
        for f in POSE_FORMATS.values()
        if f.suffix == suffix and getattr(f, able) is not None
    ]
    if not sharing:
        known = sorted({f.suffix for f in POSE_FORMATS.values()})
        raise ValueError(
            f"{os.fspath(path)!r}: no pose format has the extension {suffix or '(none)'!r} "
            f"(known: {', '.join(known)})."
        )
    if len(sharing) == 1 or (for_writing and suffix == ".csv"):
        return POSE_FORMATS[sharing[0]]
    if for_writing:
        raise ValueError(
            f"{os.fspath(path)!r}: {suffix} files are written by several formats "
            f"({', '.join(sharing)}); say which with format= (--format)."
        )
    raise_if_unreadable(path, "pose file")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"Pose file not found: {os.fspath(path)!r}.")
    name = _csv_format(path) if suffix == ".csv" else _by_content(path, suffix)
    return POSE_FORMATS[name]


@validate_params(
    {
        "path": [str, os.PathLike],
        "format": [StrOptions(set(FORMAT_NAMES)), None],
        "frame_rate": [Interval(Real, 0, None, closed="neither"), None],
    },
    prefer_skip_nested_validation=True,
)
def read_pose(path, format=None, *, frame_rate=None, **options):
    """Read head motion from a pose file of any format the package knows.

    Parameters
    ----------
    path : str or path-like
        The file: the package's CSV, OpenFace CSV, BVH, a generator's file
        (LivePortrait ``.pkl``, AniTalker or AniPortrait ``.npy``, StyleTalk, DreamTalk
        or SadTalker ``.mat``) or a video (tracked; the ``video`` extra).
    format : str, default=None
        A name of :data:`POSE_FORMATS`; None tells it from the extension and content.
    frame_rate : float, default=None
        The file's frame rate, overriding what it stores (timestamps, a header) or, for
        the generators' files that store none, their documented rate.
    **options
        Passed to the format's reader: ``joint``, ``relative_to``, ``up_axis`` for BVH;
        ``min_confidence``, ``max_gap`` for OpenFace.

    Returns
    -------
    Bunch
        ``angles`` (n_frames, 3): pitch, yaw, roll in degrees (pitch > 0 nose down,
        yaw > 0 nose to the subject's left, roll > 0 top of the head to the subject's
        right); ``frame_rate``; ``format`` (its name); ``gaps`` (``(start_s, end_s)``
        of the stretches an OpenFace file had lost, interpolated; empty for the others).

    Raises
    ------
    PoseFileError
        A file that is not of its format, damaged, or a pickle that names anything but
        plain data (nothing in it runs); the message names the file.
    ValueError
        An unknown format, or an extension that is not the format's.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from sklearn_headmotion.datasets import read_pose, write_pose
    >>> folder = tempfile.TemporaryDirectory()
    >>> head = np.column_stack([np.linspace(0, 10, 50), np.zeros(50), np.zeros(50)])
    >>> path = write_pose(Path(folder.name) / "take.npy", head, 25.0, format="anitalker")
    >>> pose = read_pose(path)  # (frames, 3) columns: AniTalker's
    >>> pose.format, pose.frame_rate, round(float(pose.angles[-1, 0]), 4)
    ('anitalker', 25.0, 10.0)
    >>> folder.cleanup()
    """
    chosen = pose_format_of(path, format)
    if chosen.read is None:
        raise ValueError(f"the {chosen.name} format is written only, not read.")
    if chosen.frame_rate is not None or chosen.name in ("openface", "video"):
        options["frame_rate"] = frame_rate
    angles, rate, *gaps = chosen.read(path, **options)
    if frame_rate is not None and chosen.frame_rate is None and chosen.name != "openface":
        rate = frame_rate  # a stored rate overridden: frame i is at i / frame_rate
    return Bunch(
        angles=np.asarray(angles, dtype=float),
        frame_rate=float(rate),
        format=chosen.name,
        gaps=gaps[0] if gaps else [],
    )


@validate_params(
    {
        "path": [str, os.PathLike],
        "angles": ["array-like"],
        "frame_rate": [Interval(Real, 0, 10000, closed="neither")],
        "format": [StrOptions(set(FORMAT_NAMES)), None],
        "template": [str, os.PathLike, None],
        "overwrite": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def write_pose(path, angles, frame_rate, format=None, *, template=None, overwrite=False):
    """Write head motion in any format the package writes.

    A generator's file is written at the rate that generator reads (LivePortrait: its
    template's ``output_fps``, else 25; AniTalker, StyleTalk, DreamTalk, SadTalker: 25;
    AniPortrait: 30), resampled from ``frame_rate``, as long as the motion; the
    package's own formats at ``frame_rate``. The file is written whole or not at all.

    Parameters
    ----------
    path : str or path-like
        The file to write.
    angles : array-like of shape (n_frames, 3)
        Pitch, yaw, roll in degrees, in the package's convention.
    frame_rate : float
        Frames per second of ``angles``.
    format : str, default=None
        A name of :data:`POSE_FORMATS`; None tells it from the extension (``.npy`` and
        ``.mat`` need it: several formats share them).
    template : str or path-like, default=None
        For ``liveportrait``, ``styletalk``/``dreamtalk`` and ``sadtalker``: a file of
        that format whose every other field is kept (expression, lips, eyes,
        translation), frame by frame; a template of another length is used from its
        start or played forwards and backwards, with a warning.
    overwrite : bool, default=False
        Replace a file that exists; without it, an existing file is an error.

    Returns
    -------
    str
        The pose file written.

    Raises
    ------
    ValueError
        Angles that are not (n_frames, 3) finite numbers, an unknown or ambiguous
        format, a template for a format that takes none.
    PoseFileError
        A template that is not of its format or misses a field (named).

    Warns
    -----
    UserWarning
        A template of another length; AniTalker's angles beyond +-90 degrees (clipped).

    Examples
    --------
    >>> import os
    >>> import shutil
    >>> import tempfile
    >>> import numpy as np
    >>> from sklearn_headmotion.datasets import read_pose, write_pose
    >>> nod = np.column_stack([5 * np.sin(np.linspace(0, 6, 100)), np.zeros((100, 2))])
    >>> folder = tempfile.mkdtemp()
    >>> path = write_pose(os.path.join(folder, "take.pkl"), nod, 25.0)  # LivePortrait
    >>> np.allclose(read_pose(path).angles, nod, atol=1e-4)
    True
    >>> shutil.rmtree(folder)
    """
    chosen = pose_format_of(path, format, for_writing=True)
    if chosen.write is None:
        raise ValueError(f"the {chosen.name} format is read only, not written.")
    if template is not None and not chosen.template:
        raise ValueError(f"the {chosen.name} format takes no template.")
    kwargs = {"template": template} if chosen.template else {}
    return chosen.write(path, angles, float(frame_rate), overwrite=overwrite, **kwargs)
