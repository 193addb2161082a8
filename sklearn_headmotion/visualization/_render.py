"""Animated heads from angle trajectories, side by side, with their speech."""

import os
from numbers import Integral, Real

import numpy as np

from .._compat import Interval, validate_params
from ..features import read_audio
from ._head import HeadRenderer
from ._writer import write_video

_TITLE_HEIGHT = 28
_TIMELINE_HEIGHT = 6
_MAX_LENGTH_DIFFERENCE = 2  # frames, as the estimators' align rule


def _named_tracks(tracks, titles):
    """``[(title, (n_frames, 3) array)]`` from an array, a list or a dict of tracks."""
    if isinstance(tracks, dict):
        if titles is not None:
            raise ValueError("Give titles either as the dict's keys or as titles, not both.")
        titles, tracks = list(tracks), list(tracks.values())
    elif isinstance(tracks, np.ndarray) and tracks.ndim == 2:
        tracks = [tracks]
    tracks = list(tracks)
    if not tracks:
        raise ValueError("No track to render.")
    titles = [f"track {k}" for k in range(len(tracks))] if titles is None else list(titles)
    if len(titles) != len(tracks):
        raise ValueError(f"{len(titles)} titles for {len(tracks)} tracks.")
    named = []
    for title, track in zip(titles, tracks):
        track = np.asarray(track, dtype=float)
        if track.ndim != 2 or track.shape[1] != 3 or len(track) == 0:
            raise ValueError(
                f"track {title!r}: expected (n_frames, 3) pitch, yaw, roll in degrees, got "
                f"shape {track.shape}."
            )
        if not np.isfinite(track).all():
            bad = int(np.flatnonzero(~np.isfinite(track).all(axis=1))[0])
            raise ValueError(f"track {title!r}: frame {bad} has NaN or infinite angles.")
        named.append((str(title), track))
    lengths = {title: len(track) for title, track in named}
    if max(lengths.values()) - min(lengths.values()) > _MAX_LENGTH_DIFFERENCE:
        raise ValueError(
            f"Tracks of different lengths (frames): {lengths}; resample or cut them to one "
            "duration first (sklearn_headmotion.Resampler)."
        )
    n_frames = min(lengths.values())
    return [(title, track[:n_frames]) for title, track in named]


def _pil():
    try:
        import PIL.Image
        import PIL.ImageDraw
        import PIL.ImageFont
    except ImportError as err:
        raise ImportError(
            "Drawing the titles of rendered heads needs Pillow: pip install "
            "'sklearn-headmotion[render]'."
        ) from err
    return PIL


def _font(size):
    ImageFont = _pil().ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1: one bitmap size
        return ImageFont.load_default()


def _title_band(titles, size):
    """The row of titles above the heads, drawn once."""
    pil = _pil()
    Image, ImageDraw = pil.Image, pil.ImageDraw

    band = Image.new("RGB", (size * len(titles), _TITLE_HEIGHT), (255, 255, 255))
    draw = ImageDraw.Draw(band)
    font = _font(16)
    for k, title in enumerate(titles):
        draw.text(
            (k * size + size / 2, _TITLE_HEIGHT / 2),
            title,
            fill=(20, 20, 20),
            font=font,
            anchor="mm",
        )
    return np.asarray(band)


@validate_params(
    {
        "tracks": ["array-like", dict],
        "titles": ["array-like", None],
        "size": [Interval(Integral, 32, 2048, closed="both")],
        "mouth": ["array-like", None],
    },
    prefer_skip_nested_validation=True,
)
def head_motion_frames(tracks, *, titles=None, size=320, mouth=None):
    """RGB frames of animated heads, one panel per track, side by side.

    Each panel shows a shaded head (skull, hair, nose, eyes, ears, mouth, and a still
    neck) turned by the track's pitch, yaw and roll in the package's convention, seen
    from the front: pitch > 0 turns the nose down, yaw > 0 turns it to the viewer's
    right (the subject's left), roll > 0 tilts the top of the head to the viewer's left
    (the subject's right). A title row names the panels (none when every title is
    empty), and a bar at the bottom shows the time.

    Parameters
    ----------
    tracks : array-like of shape (n_frames, 3), list of them, or dict
        Pitch, yaw, roll in degrees; a dict maps titles to tracks. Lengths may differ by
        at most 2 frames (the longer are cut).
    titles : list of str, default=None
        One per track; default ``"track 0"``, ``"track 1"``, ...
    size : int, default=320
        Width and height of each panel in pixels (made even, as video codecs need).
    mouth : array-like of shape (n_frames,), default=None
        How far the mouths are open in each frame, 0 to 1, the same in every panel (see
        :func:`mouth_opening`); None keeps them closed.

    Yields
    ------
    ndarray of shape (height, width, 3), uint8
        One frame per time step.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion.visualization import head_motion_frames
    >>> nod = np.column_stack([10 * np.sin(np.linspace(0, 6, 25)), np.zeros(25), np.zeros(25)])
    >>> frames = list(head_motion_frames([nod], titles=[""], size=64))  # untitled
    >>> len(frames), frames[0].shape
    (25, (70, 64, 3))
    """
    named = _named_tracks(tracks, titles)
    size += size % 2
    renderer = HeadRenderer(size)
    titles = [title for title, _ in named]
    # Untitled panels (the blind clips of a rating kit) get no title row.
    band = (
        _title_band(titles, size) if any(titles) else np.zeros((0, size * len(named), 3), np.uint8)
    )
    n_frames = len(named[0][1])
    opening = np.zeros(n_frames) if mouth is None else np.asarray(mouth, dtype=float)
    if opening.shape != (n_frames,):
        raise ValueError(f"mouth has shape {opening.shape}; one value per frame ({n_frames}).")
    width = size * len(named)
    timeline = np.full((_TIMELINE_HEIGHT, width, 3), 210, dtype=np.uint8)
    for i in range(n_frames):
        heads = np.concatenate(
            [renderer.render(track[i], mouth_open=opening[i]) for _, track in named], axis=1
        )
        bar = timeline.copy()
        bar[:, : round(width * (i + 1) / n_frames)] = (70, 110, 180)
        yield np.concatenate([band, heads, bar], axis=0)


@validate_params(
    {
        "samples": ["array-like"],
        "sr": [Interval(Integral, 1, None, closed="left")],
        "n_frames": [Interval(Integral, 1, None, closed="left")],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
    },
    prefer_skip_nested_validation=True,
)
def mouth_opening(samples, sr, n_frames, frame_rate):
    """How far the mouth opens in each video frame, from the speech's loudness.

    The RMS level of each frame's samples in dB, mapped linearly from 30 dB below the
    95th percentile frame (closed) to that frame (wide open): the same jaw for every
    system rendered with the same speech, so the mouth does not tell them apart.

    Parameters
    ----------
    samples : array-like of shape (n_samples,)
        The speech.
    sr : int
        Its sample rate.
    n_frames : int
        Video frames.
    frame_rate : float
        Video frames per second.

    Returns
    -------
    ndarray of shape (n_frames,)
        Values in [0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> speech = np.concatenate([np.zeros(800), 0.5 * np.ones(800)])  # silence, then voice
    >>> mouth_opening(speech, 16000, 2, 20).tolist()
    [0.0, 1.0]
    """
    samples = np.asarray(samples, dtype=np.float64)
    edges = np.round(np.arange(n_frames + 1) * sr / frame_rate).astype(int)
    level = np.array(
        [np.sqrt(np.mean(samples[a:b] ** 2)) if b > a else 0.0 for a, b in zip(edges, edges[1:])]
    )
    db = 20 * np.log10(level + 1e-10)
    loud = np.percentile(db, 95)
    return np.clip((db - (loud - 30.0)) / 30.0, 0.0, 1.0)


def _soundtrack(audio, sr, n_frames, frame_rate):
    """The audio as float32 samples cut or padded to the motion's duration."""
    if audio is None:
        return None, None
    if isinstance(audio, (str, os.PathLike)):
        import soundfile

        name = os.fspath(audio)
        if sr is None and os.path.isfile(name):
            try:
                sr = soundfile.info(name).samplerate
            except (RuntimeError, soundfile.LibsndfileError) as err:
                raise ValueError(f"Cannot read audio file {name!r}: {err}") from err
        samples = read_audio(name, sr)
    else:
        if sr is None:
            raise ValueError("An audio array needs its sample rate sr.")
        samples, name = np.asarray(audio, dtype=np.float32).ravel(), "the audio"
    duration, motion = len(samples) / sr, n_frames / frame_rate
    if abs(duration - motion) > 0.5:
        raise ValueError(
            f"{name} lasts {duration:.2f} s but the motion {motion:.2f} s "
            f"({n_frames} frames at {frame_rate} frames/s): not the same recording?"
        )
    n = round(motion * sr)
    samples = np.concatenate([samples[:n], np.zeros(max(0, n - len(samples)), np.float32)])
    return samples.astype(np.float32), int(sr)


@validate_params(
    {
        "tracks": ["array-like", dict],
        "path": [str, os.PathLike],
        "frame_rate": [Interval(Real, 0, 1000, closed="right")],
        "audio": ["array-like", str, os.PathLike, None],
        "sr": [Interval(Integral, 1000, None, closed="left"), None],
        "titles": ["array-like", None],
        "size": [Interval(Integral, 32, 2048, closed="both")],
        "overwrite": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def render_head_motion(
    tracks, path, frame_rate, *, audio=None, sr=None, titles=None, size=320, overwrite=False
):
    """Render head motion as a video of animated heads, with the speech as soundtrack.

    Needs the ``video`` extra (PyAV, which ships FFmpeg, and Pillow).

    Parameters
    ----------
    tracks : array-like of shape (n_frames, 3), list of them, or dict
        Pitch, yaw, roll in degrees at ``frame_rate``, one panel each (see
        :func:`head_motion_frames`); e.g. ``{"true": y, "MLP": mlp, "HMM": hmm}``.
    path : str or path-like
        ``.mp4`` (H.264 with AAC sound) or ``.gif`` (no sound); written whole or not at
        all.
    frame_rate : float
        Frames per second of the tracks and of the video (resample the tracks first,
        e.g. predictions at 100 frames/s to 25 with :class:`~sklearn_headmotion.Resampler`).
    audio : str, path-like or array-like of shape (n_samples,), default=None
        The speech: a sound file, or samples at ``sr``. Its duration must match the
        motion's within 0.5 s; it is then cut or padded to it.
    sr : int, default=None
        Sample rate of an audio array; for a file, the rate to decode it at (None: the
        file's own).
    titles : list of str, default=None
        Panel titles.
    size : int, default=320
        Width and height of each panel in pixels.
    overwrite : bool, default=False
        Replace an existing file; without it an existing ``path`` is an error.

    Returns
    -------
    n_frames : int
        The frames rendered and written.

    Examples
    --------
    >>> from sklearn_headmotion.visualization import render_head_motion
    >>> render_head_motion({"true": y_true, "MLP": y_pred}, "compare.mp4", 25,
    ...                    audio="speech.wav")  # doctest: +SKIP
    """
    named = _named_tracks(tracks, titles)
    n_frames = len(named[0][1])
    samples, sr = _soundtrack(audio, sr, n_frames, frame_rate)
    mouth = None if samples is None else mouth_opening(samples, sr, n_frames, frame_rate)
    frames = head_motion_frames(
        [track for _, track in named],
        titles=[title for title, _ in named],
        size=size,
        mouth=mouth,
    )
    return write_video(path, frames, frame_rate, audio=samples, sr=sr, overwrite=overwrite)
