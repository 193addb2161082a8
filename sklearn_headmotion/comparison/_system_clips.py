"""A system's output as clips to score without a truth: videos or pose files, and speech.

A folder holds one clip per speech, named by its id: a video (``<id>.mp4``, ``.mov``,
``.webm``, ``.mkv``, ``.avi``; a ``.gif``, which has no sound) whose head is tracked as
``headmotion extract`` tracks it, or a pose file (``<id>.csv``, OpenFace CSV, ``.bvh``).
The speech is the video's own sound track, else a speech file beside it with the same
id (``<id>.wav``, ``.flac``, ...). Several takes of one speech are ``<id>~1.mp4``,
``<id>~2.mp4``, ...: the first is scored as the clip, and how much they differ is the
system's take diversity. Tracked poses are kept in a cache folder, keyed by the
video file and the tracking settings, so that scoring the same videos again does not
track them again.
"""

import hashlib
import os
import warnings
from pathlib import Path

import numpy as np
from sklearn.utils import Bunch

from .._files import atomic_output, raise_if_unreadable
from .._version import __version__
from ..datasets._loading import read_pose_file
from ..features import Resampler, read_audio
from ..features._energy import speech_energy

__all__ = ["VIDEO_CLIP_SUFFIXES", "clip_speech", "read_system_clips", "tracked_video"]

#: The videos a system's folder may hold (GIFs have no sound: a speech file goes beside).
VIDEO_CLIP_SUFFIXES = (".mp4", ".mov", ".webm", ".mkv", ".avi", ".m4v", ".gif")
#: The pose files a system's folder may hold.
POSE_CLIP_SUFFIXES = (".csv", ".bvh")
#: The speech files looked for beside a clip without a sound track.
SPEECH_SUFFIXES = (".wav", ".flac", ".ogg", ".mp3", ".m4a", ".aac", ".opus")
#: Least share of a video's frames with a tracked face for it to be scored.
MIN_TRACKED_SHARE = 0.5
#: What the tracking of a cached entry depended on beyond its inputs (bump on a change).
_TRACKING_VERSION = 1


#: What separates a speech's id from the number of one of its takes (``<id>~2.mp4``).
TAKE_SEPARATOR = "~"


def _clip_files(folder, name):
    """``id -> paths`` (its takes, in order) of the clips in ``folder``.

    Two files for one clip (the same name with two extensions) are an error.
    """
    found, seen, twice = {}, {}, []
    for path in sorted(folder.iterdir()):
        suffix = path.suffix.lower()
        if path.is_file() and suffix in VIDEO_CLIP_SUFFIXES + POSE_CLIP_SUFFIXES:
            if path.stem in seen:
                twice.append(f"{path.stem} ({seen[path.stem].name}, {path.name})")
                continue
            seen[path.stem] = path
            found.setdefault(path.stem.split(TAKE_SEPARATOR)[0], []).append(path)
    if twice:
        raise ValueError(
            f"{name!r}: {os.fspath(folder)!r} has two clips for {len(twice)} id(s): "
            f"{', '.join(twice[:5])}; keep one."
        )
    if not found:
        raise ValueError(
            f"{name!r}: {os.fspath(folder)!r} holds no clip (videos "
            f"{', '.join(VIDEO_CLIP_SUFFIXES)} or pose files {', '.join(POSE_CLIP_SUFFIXES)}, "
            "named by the id of their speech)."
        )
    return found


def _speech_beside(path):
    """The speech file of a clip (``<id>.wav``; a take's own, ``<id>~1.wav``, first)."""
    stems = dict.fromkeys([path.stem, path.stem.split(TAKE_SEPARATOR)[0]])
    for stem in stems:
        for suffix in SPEECH_SUFFIXES:
            beside = path.with_name(stem + suffix)
            if beside.is_file():
                return beside
    return None


def _cache_path(cache, path, crop, largest_face):
    stat = path.stat()
    key = repr(
        (
            os.path.abspath(path),
            stat.st_size,
            stat.st_mtime_ns,
            crop,
            largest_face,
            __version__,
            _TRACKING_VERSION,
        )
    )
    digest = hashlib.sha1(key.encode()).hexdigest()
    return Path(cache) / "tracked" / digest[:2] / f"{digest}.npz"


def tracked_video(path, crop, largest_face, cache):
    """The head angles of a video (gaps filled), its frame rate and first frame's time.

    Read from ``cache`` when this video was tracked with these settings before; else
    tracked, and written there whole or not at all.
    """
    from ..datasets._video import track_head

    entry = None if cache is None else _cache_path(cache, path, crop, largest_face)
    if entry is not None and entry.is_file():
        try:
            with np.load(entry) as stored:
                return Bunch(
                    head=stored["head"],
                    tracked_share=float(stored["tracked_share"]),
                    frame_rate=float(stored["frame_rate"]),
                    start_time=float(stored["start_time"]),
                    from_cache=True,
                )
        except (OSError, ValueError, KeyError):
            pass  # a damaged entry is tracked again
    tracked = track_head(
        path,
        max_gap=None,
        min_confidence=0.9,
        with_audio=False,
        landmarker_model=None,
        crop=crop,
        largest_face=largest_face,
        require_face=False,  # a faceless clip is left out, with the reason
    )
    result = Bunch(
        head=tracked.head,
        tracked_share=float(np.mean(~np.isnan(tracked.angles).any(axis=1))),
        frame_rate=float(tracked.frame_rate),
        start_time=float(tracked.start_time),
        from_cache=False,
    )
    if entry is not None:
        with atomic_output(entry, overwrite=True) as temporary, open(temporary, "wb") as out:
            np.savez(
                out,
                head=result.head,
                tracked_share=result.tracked_share,
                frame_rate=result.frame_rate,
                start_time=result.start_time,
            )
    return result


def _has_sound_track(path):
    from ..datasets._video import _open_container

    with _open_container(path) as container:
        return bool(container.streams.audio)


def clip_speech(source, sr=16000):
    """The speech of a clip, read again from its source (see :func:`read_system_clips`).

    Parameters
    ----------
    source : tuple
        ``(path, start_time, n_samples)``: a video's sound track from its first frame,
        ``n_samples`` long; ``(path, None, None)``: a speech file.
    sr : int, default=16000
        Sample rate.

    Returns
    -------
    ndarray of shape (n_samples,)
    """
    from ..datasets._video import read_video_audio

    path, start_time, n_samples = source
    if start_time is None:
        return read_audio(path, sr)
    return read_video_audio(path, sr=sr, start_time=start_time, n_samples=n_samples)


def _video_clip(path, sr, crop, largest_face, cache):
    tracked = tracked_video(path, crop, largest_face, cache)
    if tracked.tracked_share < MIN_TRACKED_SHARE:
        raise _Omitted(
            f"a face in only {tracked.tracked_share:.0%} of its frames (at least "
            f"{MIN_TRACKED_SHARE:.0%} are needed)"
        )
    n_samples = int(round(len(tracked.head) / tracked.frame_rate * sr))
    beside = _speech_beside(path)
    if _has_sound_track(path):
        source = (os.fspath(path), tracked.start_time, n_samples)
    elif beside is not None:
        source = (os.fspath(beside), None, None)
    else:
        raise ValueError(
            f"{os.fspath(path)!r} has no sound track and no speech file beside it "
            f"({path.stem}.wav or {', '.join(SPEECH_SUFFIXES[1:])}): its speech is "
            "needed to score it."
        )
    return tracked.head, tracked.frame_rate, source, tracked.from_cache


def _take_motion(path, frame_rate, crop, largest_face, cache):
    """Another take's motion at ``frame_rate`` (its speech is the first take's)."""
    if path.suffix.lower() in VIDEO_CLIP_SUFFIXES:
        tracked = tracked_video(path, crop, largest_face, cache)
        head, rate = tracked.head, tracked.frame_rate
    else:
        head, rate, _ = read_pose_file(path)
    head = np.asarray(head, dtype=np.float64)
    if abs(rate - frame_rate) > 1e-6 * frame_rate:
        head = Resampler(source_rate=rate, target_rate=frame_rate).fit_transform([head])[0]
    return head


def _diversity(takes, path):
    """How much a speech's takes differ; NaN for one take."""
    from ..metrics import motion_diversity

    if len(takes) < 2:
        return float("nan")
    if any(np.isnan(t).any() for t in takes):
        raise ValueError(f"{os.fspath(path)!r}: a take of this speech has frames without a face.")
    n = min(len(t) for t in takes)
    return motion_diversity([np.stack([t[:n] for t in takes])]).spread


def _pose_clip(path):
    angles, rate, _ = read_pose_file(path)
    beside = _speech_beside(path)
    if beside is None:
        raise ValueError(
            f"{os.fspath(path)!r}: no speech file beside it ({path.stem}.wav or "
            f"{', '.join(SPEECH_SUFFIXES[1:])}); the motion is scored on its own speech."
        )
    return np.asarray(angles, dtype=np.float64), rate, (os.fspath(beside), None, None), False


class _Omitted(Exception):
    """A clip left out of the scores, with the reason (when others can be scored)."""


def read_system_clips(
    folder, *, name, frame_rate, sr=16000, crop=None, largest_face=False, cache=None
):
    """One system's clips: head motion at ``frame_rate`` and the speech of each.

    Parameters
    ----------
    folder : str or path-like
        The system's folder: videos or pose files named by the id of their speech.
    name : str
        The system's name, for messages.
    frame_rate : float
        Frames per second the motion is resampled to.
    sr : int, default=16000
        Sample rate of the speech.
    crop : tuple of int, default=None
        ``(x, y, width, height)``: track only that panel of each video.
    largest_face : bool, default=False
        Track the largest face of each frame where there are several.
    cache : str or path-like, default=None
        Folder of tracked poses (``tracked/`` below it); None tracks every time.

    Returns
    -------
    Bunch
        ``ids``, ``motion`` (degrees, at ``frame_rate``; a speech's first take),
        ``diversity`` (how much its takes differ, NaN for one take), ``energy`` (the log energy of
        each clip's speech per frame, :func:`speech_energy`), ``speech`` (where each
        clip's speech is, for :func:`clip_speech`: the waveforms are not kept),
        ``files``, ``omitted`` (``(file, reason)`` of clips left out), ``n_tracked`` and
        ``n_from_cache`` (videos tracked now, and read from the cache).

    Raises
    ------
    ValueError
        No clip, two clips for one id, a clip without speech, a crop outside the
        frames, or no clip that could be scored (each named).

    Warns
    -----
    UserWarning
        Clips left out (a video with too few frames with a face), named with the reason.
    """
    root = Path(folder)
    raise_if_unreadable(root, f"the folder of {name!r}", folder=True)
    if not root.is_dir():
        raise FileNotFoundError(f"{name!r}: folder not found: {os.fspath(folder)!r}.")
    clips = Bunch(
        ids=[],
        motion=[],
        diversity=[],
        energy=[],
        speech=[],
        files=[],
        omitted=[],
        n_tracked=0,
        n_from_cache=0,
    )
    for uid, paths in _clip_files(root, name).items():
        path = paths[0]
        try:
            if path.suffix.lower() in VIDEO_CLIP_SUFFIXES:
                head, rate, source, cached = _video_clip(path, sr, crop, largest_face, cache)
                clips.n_from_cache += cached
                clips.n_tracked += not cached
            else:
                head, rate, source, _ = _pose_clip(path)
        except _Omitted as reason:
            clips.omitted.append((os.fspath(path), str(reason)))
            continue
        if abs(rate - frame_rate) > 1e-6 * frame_rate:
            head = Resampler(source_rate=rate, target_rate=frame_rate).fit_transform([head])[0]
        if not np.all(np.isfinite(head)):
            raise ValueError(f"{os.fspath(path)!r}: the motion has NaN or infinite values.")
        head = np.asarray(head, dtype=np.float64)
        others = [_take_motion(p, frame_rate, crop, largest_face, cache) for p in paths[1:]]
        clips.diversity.append(_diversity([head, *others], path))
        clips.ids.append(uid)
        clips.motion.append(head)
        # The speech's energy per frame is all the scores need of it: no waveform kept.
        clips.energy.append(speech_energy(clip_speech(source, sr), sr, frame_rate, len(head)))
        clips.speech.append(source)
        clips.files.append(os.fspath(path))
    if clips.omitted:
        shown = "; ".join(f"{Path(f).name}: {why}" for f, why in clips.omitted[:5])
        warnings.warn(
            f"{name!r}: {len(clips.omitted)} clip(s) left out of the scores ({shown}).",
            UserWarning,
            stacklevel=2,
        )
    if len(clips.ids) < 2:
        raise ValueError(
            f"{name!r}: {len(clips.ids)} clip(s) in {os.fspath(folder)!r} can be scored; "
            "the coupling's chance level needs at least two."
        )
    return clips
