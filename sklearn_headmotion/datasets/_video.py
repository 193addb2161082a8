"""Head pose and speech from a talking video: MediaPipe face mesh and a rigid fit.

The face tracker (MediaPipe's face mesh, 468 landmarks) and the decoder (PyAV, which ships
FFmpeg in its wheel) come with the optional ``video`` extra; the rest of the package never
imports them.
"""

import contextlib
import functools
import os
import sys
import warnings
from importlib import resources
from numbers import Integral, Real

import numpy as np
from scipy.spatial.transform import Rotation
from sklearn.utils import Bunch

from .._compat import Interval, validate_params
from .._files import raise_if_unreadable
from .._sequences import runs
from ..exceptions import VideoError
from ._io import _pitch_yaw_roll, snap_frame_rate

VIDEO_EXTRA_HINT = (
    "pip install 'sklearn-headmotion[video]' (mediapipe 0.10.14, whose wheel ships the "
    "face mesh model, and PyAV, whose wheel ships FFmpeg)"
)


def _import_video_backend(name):
    """Import ``av`` or ``mediapipe``, or say which extra provides it."""
    try:
        if name == "av":
            import av

            return av
        import mediapipe

        return mediapipe
    except ImportError as err:
        hint = VIDEO_EXTRA_HINT
        if name == "mediapipe" and sys.version_info >= (3, 13):
            hint = (
                "mediapipe 0.10.14, the face tracker, has wheels for Python 3.10-3.12 only, "
                f"and this is Python {sys.version_info.major}.{sys.version_info.minor}: "
                f"use Python 3.12 or older for the tracker, then {VIDEO_EXTRA_HINT}"
            )
        raise ImportError(f"Reading videos needs {name!r}: {hint}.") from err


@functools.cache
def canonical_face():
    """MediaPipe's canonical face and its Procrustes weights.

    Returns
    -------
    points : ndarray of shape (468, 3)
        Landmark positions in centimeters, in the package's head frame (x to the
        subject's left, y up, z the direction the face looks).
    weights : ndarray of shape (468,)
        MediaPipe's weights for the rigid fit (33 landmarks on the rigid parts of the
        face; the others are 0).
    """
    text = resources.files(__package__).joinpath("data/mediapipe_canonical_face.csv")
    table = np.loadtxt(text.open(), delimiter=",", comments="#", skiprows=6)
    return table[:, 1:4], table[:, 4]


def rigid_fit(landmarks, reference, weights):
    """Weighted similarity fit of a reference shape to landmarks, frame by frame.

    Finds the rotation ``R``, scale ``s`` and translation ``t`` minimizing
    ``sum_i w_i |x_i - (s R r_i + t)|^2`` (Umeyama 1991) for each frame.

    Parameters
    ----------
    landmarks : ndarray of shape (n_frames, n_points, 3)
        Tracked points, in the same axes as ``reference``.
    reference : ndarray of shape (n_points, 3)
        The rigid shape (the canonical face).
    weights : ndarray of shape (n_points,)
        Non-negative weight of each point in the fit.

    Returns
    -------
    rotation : scipy.spatial.transform.Rotation
        One rotation per frame, taking the reference's axes to the landmarks'.
    fit_quality : ndarray of shape (n_frames,)
        Share of the landmarks' spread (all points, unweighted) that the rigid shape
        explains, ``1 - residual / total``: near 1 for a face the rigid model explains,
        lower for a bad track.
    """
    w = weights / weights.sum()
    ref_centre = w @ reference
    ref = reference - ref_centre
    centre = np.einsum("p,fpd->fd", w, landmarks)
    centred = landmarks - centre[:, None, :]
    cross = np.einsum("p,fpi,pj->fij", w, centred, ref)
    u, singular, vt = np.linalg.svd(cross)
    sign = np.sign(np.linalg.det(u @ vt))
    correction = np.ones((len(landmarks), 3))
    correction[:, 2] = sign
    matrices = (u * correction[:, None, :]) @ vt
    scale = (singular * correction).sum(axis=1) / (w @ (ref**2).sum(axis=1))
    fitted = scale[:, None, None] * np.einsum("fij,pj->fpi", matrices, ref)
    all_centre = landmarks.mean(axis=1, keepdims=True)
    residual = ((centred - fitted) ** 2).sum(axis=(1, 2))
    total = ((landmarks - all_centre) ** 2).sum(axis=(1, 2))
    fit_quality = 1.0 - residual / np.maximum(total, np.finfo(float).tiny)
    return Rotation.from_matrix(matrices), fit_quality


def _open_container(path):
    av = _import_video_backend("av")
    raise_if_unreadable(path, "video file")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"Video file not found: {os.fspath(path)!r}.")
    try:
        return av.open(os.fspath(path))
    except (av.error.FFmpegError, UnicodeDecodeError, ValueError) as err:
        raise VideoError(f"{os.fspath(path)!r}: not a readable video ({err}).", path=path) from err


@contextlib.contextmanager
def _quiet_native_logs():
    """Silence what MediaPipe's C++ side prints to stderr while it tracks.

    Its TensorFlow Lite and absl lines go to file descriptor 2, from its own threads and
    before any logging can be configured, so the descriptor itself is redirected while
    the tracker lives; Python's ``sys.stderr`` keeps writing to the real one.
    """
    import sys

    sys.stderr.flush()
    saved = os.dup(2)
    python_stderr = sys.stderr
    try:
        with (
            open(os.devnull, "w") as devnull,
            open(os.dup(saved), "w", buffering=1) as real_stderr,
            warnings.catch_warnings(),
        ):
            # protobuf's deprecation notice about MediaPipe's own calls
            warnings.filterwarnings("ignore", message=".*GetPrototype", category=UserWarning)
            os.dup2(devnull.fileno(), 2)
            if _writes_to_descriptor_2(python_stderr):
                sys.stderr = real_stderr
            yield
    finally:
        sys.stderr = python_stderr
        os.dup2(saved, 2)
        os.close(saved)


def _writes_to_descriptor_2(stream):
    try:
        return stream.fileno() == 2
    except (AttributeError, OSError, ValueError):  # a capture or an in-memory stream
        return False


#: Faces looked for when the largest is asked for (one panel of a generator's grid, a
#: crowd behind a speaker).
_MAX_FACES = 4


def _largest(faces):
    """The face (a list of landmarks with ``x`` and ``y``) whose landmarks span most."""
    if not faces:
        return None

    def area(face):
        xs, ys = [p.x for p in face], [p.y for p in face]
        return (max(xs) - min(xs)) * (max(ys) - min(ys))

    return max(faces, key=area)


class _FaceMeshLandmarker:
    """MediaPipe's face mesh from the wheel (the legacy ``solutions`` API)."""

    def __init__(self, mediapipe, largest_face=False):
        self._mesh = mediapipe.solutions.face_mesh.FaceMesh(
            static_image_mode=False,
            max_num_faces=_MAX_FACES if largest_face else 1,
            refine_landmarks=True,  # better eye and lip landmarks: steadier angles
            min_detection_confidence=0.5,
            min_tracking_confidence=0.5,
        )

    def __call__(self, rgb, timestamp_ms):
        found = self._mesh.process(rgb).multi_face_landmarks
        face = _largest([f.landmark for f in found or ()])
        if face is None:
            return None
        return [(p.x, p.y, p.z) for p in face[:468]]

    def close(self):
        self._mesh.close()


class _TasksLandmarker:
    """MediaPipe's Tasks API with a user-supplied face landmarker model (``.task``)."""

    def __init__(self, mediapipe, model_path, largest_face=False):
        if not os.path.isfile(model_path):
            raise FileNotFoundError(
                f"Face landmarker model file not found: {os.fspath(model_path)!r}."
            )
        vision = mediapipe.tasks.vision
        options = vision.FaceLandmarkerOptions(
            base_options=mediapipe.tasks.BaseOptions(model_asset_path=os.fspath(model_path)),
            running_mode=vision.RunningMode.VIDEO,
            num_faces=_MAX_FACES if largest_face else 1,
        )
        try:
            self._landmarker = vision.FaceLandmarker.create_from_options(options)
        except (RuntimeError, ValueError) as err:
            raise VideoError(
                f"{os.fspath(model_path)!r}: not a MediaPipe face landmarker model ({err}).",
                path=model_path,
            ) from err
        self._image = functools.partial(mediapipe.Image, image_format=mediapipe.ImageFormat.SRGB)

    def __call__(self, rgb, timestamp_ms):
        result = self._landmarker.detect_for_video(
            self._image(data=np.ascontiguousarray(rgb)), timestamp_ms
        )
        face = _largest(result.face_landmarks)
        if face is None:
            return None
        return [(p.x, p.y, p.z) for p in face[:468]]

    def close(self):
        self._landmarker.close()


def _landmarker(landmarker_model, largest_face):
    mediapipe = _import_video_backend("mediapipe")
    if landmarker_model is None:
        return _FaceMeshLandmarker(mediapipe, largest_face)
    return _TasksLandmarker(mediapipe, landmarker_model, largest_face)


def _cropped(rgb, crop, path):
    """The ``crop = (x, y, width, height)`` panel of a frame, or the frame."""
    if crop is None:
        return rgb
    x, y, width, height = crop
    if x + width > rgb.shape[1] or y + height > rgb.shape[0]:
        raise VideoError(
            f"{os.fspath(path)!r}: the crop {x}:{y}:{width}:{height} (x:y:width:height) "
            f"reaches outside its {rgb.shape[1]}x{rgb.shape[0]} frames.",
            path=path,
        )
    return rgb[y : y + height, x : x + width]


def track_face(path, *, landmarker_model=None, progress=None, crop=None, largest_face=False):
    """Face landmarks of every frame of a video, in the package's head axes.

    Parameters
    ----------
    path : str or path-like
        Video file.
    landmarker_model : str or path-like, default=None
        A MediaPipe face landmarker model (``.task``) for the Tasks API; None uses the
        face mesh shipped in the mediapipe wheel.
    progress : callable, default=None
        Called as ``progress(n_done, n_total)`` while decoding (``n_total`` may be 0
        when the container does not say).
    crop : tuple of int, default=None
        ``(x, y, width, height)`` in pixels: track only that part of every frame (one
        panel of a video that sets several side by side).
    largest_face : bool, default=False
        With several faces in a frame, track the largest; False tracks the one
        MediaPipe finds first (one face is looked for, which is faster).

    Returns
    -------
    Bunch
        ``landmarks`` (n_frames, 468, 3) in pixels (of the crop), x to the viewer's right, y up, z
        towards the camera (NaN where no face was found), ``found`` (n_frames,) bool,
        ``frame_rate`` (from the median frame interval, snapped to a nominal rate),
        ``start_time`` (s, the first frame's time) and ``n_decoded``. Frames are on a
        constant-rate grid: a variable-frame-rate video is resampled to it with
        :func:`uniform_frames`.
    """
    container = _open_container(path)
    with container:
        if not container.streams.video:
            raise VideoError(f"{os.fspath(path)!r}: the file has no video stream.", path=path)
        stream = container.streams.video[0]
        if not stream.average_rate:
            raise VideoError(
                f"{os.fspath(path)!r}: the video stream has no frame rate.", path=path
            )
        frame_rate = snap_frame_rate(float(stream.average_rate))
        with _quiet_native_logs():
            points, times, size = _track_frames(
                container,
                stream,
                path,
                frame_rate,
                (landmarker_model, crop, largest_face),
                progress,
            )
    if not points:
        raise VideoError(
            f"{os.fspath(path)!r}: the video stream has no decodable frame.", path=path
        )
    landmarks = np.full((len(points), 468, 3), np.nan)
    found = np.array([p is not None for p in points])
    if found.any():
        normalised = np.array([p for p in points if p is not None], dtype=float)
        width, height = size
        # MediaPipe: x right and y down in [0, 1] of the image, z away from the camera
        # on the scale of x. The head frame wants x to the subject's left (the viewer's
        # right for a face seen from the front), y up and z out of the face.
        landmarks[found] = normalised * np.array([width, -height, -width])
    if len(times) > 2:
        # The nominal rate: the typical frame interval, which a variable-rate stream's
        # average (frames over duration) is not.
        frame_rate = snap_frame_rate(1.0 / float(np.median(np.diff(times))))
    index = uniform_frames(times, frame_rate)
    n_decoded = len(points)
    if index is not None:
        landmarks, found = landmarks[index], found[index]
    return Bunch(
        landmarks=landmarks,
        found=found,
        frame_rate=frame_rate,
        start_time=float(times[0]),
        n_decoded=n_decoded,
    )


def _track_frames(container, stream, path, frame_rate, tracking, progress):
    """Landmarks (normalized, or None without a face) of each decoded frame.

    ``tracking`` is ``(landmarker_model, crop, largest_face)`` as :func:`track_face`
    takes them.
    """
    landmarker_model, crop, largest_face = tracking
    n_total = stream.frames or 0
    tracker = _landmarker(landmarker_model, largest_face)
    points, times, size = [], [], None
    try:
        for frame in _decoded_frames(container, stream, path):
            rgb = _cropped(frame.to_ndarray(format="rgb24"), crop, path)
            size = rgb.shape[1], rgb.shape[0]
            time = frame.time if frame.time is not None else len(points) / frame_rate
            if times and time <= times[-1]:  # no timestamp, or a repeated one
                time = times[-1] + 1.0 / frame_rate
            times.append(time)
            points.append(tracker(rgb, int(round(1000 * (time - times[0])))))
            if progress is not None:
                progress(len(points), n_total)
    finally:
        tracker.close()
    return points, np.array(times), size


def uniform_frames(times, frame_rate):
    """For each frame of a constant-rate grid, the decoded frame nearest in time.

    Phone cameras write variable-frame-rate video: frames whose timestamps are not
    ``i / frame_rate`` apart. The grid starts at the first frame's time and ends at the
    last's; each grid frame takes the decoded frame nearest to it (frames are repeated
    across a gap, dropped where they come too densely).

    Parameters
    ----------
    times : ndarray of shape (n_decoded,)
        Increasing timestamps (s) of the decoded frames.
    frame_rate : float
        Rate of the grid.

    Returns
    -------
    ndarray of shape (n_frames,) of int, or None
        Indices into the decoded frames; None when they already are on the grid (within
        a quarter of a frame).
    """
    relative = (times - times[0]) * frame_rate
    if np.all(np.abs(relative - np.arange(len(times))) <= 0.25):
        return None
    grid = np.arange(int(np.floor(relative[-1] + 0.5)) + 1)
    right = np.clip(np.searchsorted(relative, grid), 1, len(times) - 1)
    nearer_left = grid - relative[right - 1] <= relative[right] - grid
    return np.where(nearer_left, right - 1, right)


def _decoded_frames(container, stream, path):
    av = _import_video_backend("av")
    try:
        yield from container.decode(stream)
    except av.error.FFmpegError as err:
        raise VideoError(f"{os.fspath(path)!r}: the video is corrupt ({err}).", path=path) from err


def check_audio_track(path):
    """Raise a ValueError naming the file if it has no audio track (before tracking it)."""
    with _open_container(path) as container:
        if not container.streams.audio:
            raise VideoError(
                f"{os.fspath(path)!r}: the file has no audio track; speech is needed to "
                "train on it.",
                path=path,
            )


def read_video_audio(path, *, sr=16000, start_time=0.0, n_samples=None):
    """The speech track of a video as a mono waveform.

    Parameters
    ----------
    path : str or path-like
        Video file.
    sr : int, default=16000
        Sample rate of the waveform.
    start_time : float, default=0.0
        Time (s, in the container's clock) of the waveform's first sample: the audio is
        cut or padded with silence so that sample 0 is at this time (the video's first
        frame, to keep speech and motion in step).
    n_samples : int, default=None
        Length to cut or pad the waveform to; None keeps what the stream has.

    Returns
    -------
    ndarray of shape (n_samples,)
        float32 samples in [-1, 1].
    """
    av = _import_video_backend("av")
    container = _open_container(path)
    with container:
        if not container.streams.audio:
            raise VideoError(f"{os.fspath(path)!r}: the file has no audio track.", path=path)
        stream = container.streams.audio[0]
        resampler = av.AudioResampler(format="flt", layout="mono", rate=sr)
        chunks, first_time = [], None
        try:
            for frame in container.decode(stream):
                if first_time is None and frame.time is not None:
                    first_time = frame.time
                chunks.extend(r.to_ndarray().ravel() for r in resampler.resample(frame))
            chunks.extend(r.to_ndarray().ravel() for r in resampler.resample(None))
        except av.error.FFmpegError as err:
            raise VideoError(
                f"{os.fspath(path)!r}: the audio is corrupt ({err}).", path=path
            ) from err
    audio = np.concatenate(chunks) if chunks else np.zeros(0, dtype=np.float32)
    if audio.size == 0:
        raise VideoError(
            f"{os.fspath(path)!r}: the audio track has no decodable sample.", path=path
        )
    offset = int(round(((first_time or 0.0) - start_time) * sr))
    audio = np.concatenate([np.zeros(offset, np.float32), audio]) if offset > 0 else audio
    audio = audio[-offset:] if offset < 0 else audio
    if n_samples is not None:
        audio = np.concatenate([audio, np.zeros(max(0, n_samples - len(audio)), np.float32)])
        audio = audio[:n_samples]
    return audio.astype(np.float32, copy=False)


def head_angles_from_landmarks(track, *, min_fit_quality=0.9):
    """Head angles per frame from a face track, by a rigid fit of the canonical face.

    Parameters
    ----------
    track : Bunch
        What :func:`track_face` returns.
    min_fit_quality : float, default=0.9
        Frames whose rigid fit explains less of the landmarks than this count as lost.

    Returns
    -------
    angles : ndarray of shape (n_frames, 3)
        Pitch, yaw, roll in degrees (NaN in lost frames).
    confidence : ndarray of shape (n_frames,)
        The rigid fit's quality in [0, 1]; 0 where no face was found.
    """
    reference, weights = canonical_face()
    angles = np.full((len(track.found), 3), np.nan)
    confidence = np.zeros(len(track.found))
    if track.found.any():
        rotation, quality = rigid_fit(track.landmarks[track.found], reference, weights)
        angles[track.found] = _pitch_yaw_roll(rotation)
        confidence[track.found] = np.clip(quality, 0.0, 1.0)
    angles[confidence < min_fit_quality] = np.nan
    return angles, confidence


def fill_short_gaps(angles, frame_rate, max_gap):
    """Interpolate lost frames (NaN rows) across gaps of at most ``max_gap`` seconds.

    Parameters
    ----------
    angles : ndarray of shape (n_frames, 3)
        Angles with NaN rows where the face was lost.
    frame_rate : float
        Frames per second.
    max_gap : float or None
        Longest gap (s) to interpolate; None interpolates every gap between tracked
        frames. Lost frames at either end hold the nearest tracked frame's angles.

    Returns
    -------
    filled : ndarray of shape (n_frames, 3)
        The angles, NaN only in gaps longer than ``max_gap``.
    gaps : list of (int, int)
        ``(first, stop)`` frame indices of every gap, filled or not.
    """
    lost = np.isnan(angles).any(axis=1)
    filled = angles.copy()
    gaps = [(a, b) for a, b, bad in runs(lost) if bad]
    tracked = np.flatnonzero(~lost)
    for a, b in gaps:
        if len(tracked) and (max_gap is None or (b - a) / frame_rate <= max_gap):
            for d in range(3):
                filled[a:b, d] = np.interp(np.arange(a, b), tracked, angles[tracked, d])
    return filled, gaps


@validate_params(
    {
        "path": [str, os.PathLike],
        "sr": [Interval(Integral, 1000, None, closed="left")],
        "max_gap": [Interval(Real, 0, None, closed="left"), None],
        "min_confidence": [Interval(Real, 0, 1, closed="both")],
        "with_audio": ["boolean"],
        "landmarker_model": [str, os.PathLike, None],
    },
    prefer_skip_nested_validation=True,
)
def read_video(
    path, *, sr=16000, max_gap=0.2, min_confidence=0.9, with_audio=True, landmarker_model=None
):
    """Read the head angles of the speaker of a video, and its speech.

    Each frame's 468 face-mesh landmarks (MediaPipe) are fitted by a weighted rigid
    (Procrustes) fit of MediaPipe's canonical face, as MediaPipe's own face geometry
    does, on MediaPipe's 33 rigid landmarks; the fit's rotation is decomposed as every
    reader of the package does. Frames without a face, or whose fit explains less than
    ``min_confidence`` of the landmarks, are lost; gaps of lost frames up to ``max_gap``
    are interpolated, as :func:`read_openface_csv` does. A variable-frame-rate video (as
    phones record) is put on a constant-rate grid at its nominal rate, each grid frame
    taking the decoded frame nearest in time. The landmarks' depth is
    MediaPipe's relative estimate under a weak-perspective camera; absolute offsets
    depend on the tracker, so compare recordings after removing each one's mean pose.

    Needs the ``video`` extra (mediapipe 0.10.14 and PyAV).

    Parameters
    ----------
    path : str or path-like
        Video file (anything FFmpeg reads: MP4, MKV, AVI, WebM, ...).
    sr : int, default=16000
        Sample rate of the returned speech.
    max_gap : float or None, default=0.2
        Longest run of lost frames (s) to interpolate; a longer one raises a ValueError
        naming it (cut long recordings with :func:`extract_corpus`,
        ``split_at_pauses=True``, which skips such stretches). None interpolates all.
    min_confidence : float, default=0.9
        Least fit quality (share of the landmarks' spread the rigid face explains) of
        a frame to keep.
    with_audio : bool, default=True
        Read the speech track too; a video without one raises a ValueError. False
        reads the head motion alone.
    landmarker_model : str or path-like, default=None
        A MediaPipe face landmarker model file (``face_landmarker.task``) to track with
        MediaPipe's Tasks API instead of the face mesh in the wheel, e.g. with mediapipe
        releases that no longer ship the model.

    Returns
    -------
    Bunch
        ``head`` (n_frames, 3) pitch, yaw, roll in degrees (pitch > 0 nose down, yaw > 0
        nose to the subject's left, roll > 0 top of the head to the subject's right);
        ``frame_rate``; ``confidence`` (n_frames,) fit quality, 0 without a face;
        ``tracked`` (n_frames,) bool, False for interpolated frames; ``gaps`` list of
        ``(start_s, end_s)`` of the interpolated stretches; ``audio`` (n_samples,) and
        ``sr`` (``audio`` is None when ``with_audio=False``), sample 0 at the first
        video frame and as long as the video.

    Examples
    --------
    >>> from sklearn_headmotion.datasets import read_video
    >>> clip = read_video("talk.mp4")  # doctest: +SKIP
    >>> clip.head.shape, clip.frame_rate  # doctest: +SKIP
    ((100, 3), 25.0)
    """
    tracked = track_head(
        path,
        max_gap=max_gap,
        min_confidence=min_confidence,
        with_audio=with_audio,
        landmarker_model=landmarker_model,
    )
    if not tracked.usable.all():
        raise long_gap_error(
            path,
            tracked,
            max_gap,
            "Raise max_gap, or cut the recording with extract_corpus(split_at_pauses=True) "
            "/ 'headmotion extract --split-at-pauses', which skips them.",
        )
    times = np.arange(len(tracked.head)) / tracked.frame_rate
    audio = None
    if with_audio:
        n_samples = int(round(len(tracked.head) / tracked.frame_rate * sr))
        audio = read_video_audio(path, sr=sr, start_time=tracked.start_time, n_samples=n_samples)
    return Bunch(
        head=tracked.head,
        frame_rate=tracked.frame_rate,
        confidence=tracked.confidence,
        tracked=~np.isnan(tracked.angles).any(axis=1),
        gaps=[(float(times[a]), float(times[b - 1])) for a, b in tracked.gaps],
        audio=audio,
        sr=sr,
    )


def track_head(
    path,
    *,
    max_gap,
    min_confidence,
    with_audio,
    landmarker_model,
    progress=None,
    crop=None,
    largest_face=False,
    require_face=True,
):
    """Head angles of a video with its short gaps filled: what every video reader shares.

    Checks for the audio track first (when it is needed), so that a video without one
    fails before it is tracked. A video without a face in any frame is an error, unless
    ``require_face`` is False (its angles are then all NaN).

    Returns
    -------
    Bunch
        ``angles`` (NaN in lost frames), ``head`` (gaps up to ``max_gap`` filled, NaN in
        longer ones), ``usable`` (frames of ``head`` without NaN), ``confidence``,
        ``gaps`` (frame index pairs of every gap), ``frame_rate`` and ``start_time``.
    """
    if with_audio:
        check_audio_track(path)
    track = track_face(
        path,
        landmarker_model=landmarker_model,
        progress=progress,
        crop=crop,
        largest_face=largest_face,
    )
    angles, confidence = head_angles_from_landmarks(track, min_fit_quality=min_confidence)
    if np.isnan(angles).all() and require_face:
        raise VideoError(
            f"{os.fspath(path)!r}: no face found in any of its {len(angles)} frames.", path=path
        )
    head, gaps = fill_short_gaps(angles, track.frame_rate, max_gap)
    return Bunch(
        angles=angles,
        head=head,
        usable=~np.isnan(head).any(axis=1),
        confidence=confidence,
        gaps=gaps,
        frame_rate=track.frame_rate,
        start_time=track.start_time,
    )


def long_gap_error(path, tracked, max_gap, advice):
    """The error for stretches without a usable face longer than ``max_gap``."""
    lost = [(a, b) for a, b, ok in runs(tracked.usable) if not ok]
    rate = tracked.frame_rate
    shown = ", ".join(f"{a / rate:.2f}-{(b - 1) / rate:.2f} s" for a, b in lost[:5])
    return VideoError(
        f"{os.fspath(path)!r}: {len(lost)} stretch(es) without a usable face longer than "
        f"max_gap={max_gap} s ({shown}). {advice}",
        path=path,
    )
