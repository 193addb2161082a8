"""A system's outputs in a folder: the one reader of every command that scores them.

A folder holds one output per speech, named by the speech's id (its path below the
folder, without the extension, as a corpus's ids are below the corpus's folder): a
pose file (``<id>.csv`` as ``headmotion predict`` writes it, an OpenFace CSV, or
``<id>.bvh``) or a video (``<id>.mp4``, ``.mov``, ``.webm``, ``.mkv``, ``.avi``,
``.m4v``, ``.gif``) whose head is tracked as ``headmotion extract`` tracks it, every gap
filled. Several takes of one speech are ``<id>~1.mp4``, ``<id>~2.mp4``, ...: the first
is the output scored, and how much they differ is the system's take diversity. The
same rules hold for every command:

- **ids**: two files for one id (one name, two extensions) are an error; hidden files
  and folders are not read;
- **frame rates**: any; a pose file's own (its timestamps or header, or ``pose_rate``),
  a video's; the motion is resampled (linearly) to the rate asked for;
- **centring**: ``center="utterance"`` subtracts each output's mean pose;
- **videos**: one with a face in fewer than :data:`MIN_TRACKED_SHARE` of its frames is
  left out with the reason (an error where a truth needs every utterance); the tracked
  poses are kept in the package's cache (``tracked/`` below the cache folder), keyed by
  the video file and the tracking settings, so a video is tracked once;
- **speech**, where the figures need it: a video's own sound track, else a speech file
  beside the output with its id (``<id>.wav``, ``.flac``, ...; a take's own first); an
  output without either is an error;
- **errors**: NaN or infinite motion, a missing folder, a folder without outputs: each
  named with its file.

:func:`read_system_outputs` reads a folder by these rules; :func:`read_predictions`
matches them to a truth's utterances (``score --truth``, ``compare --predictions``) and
:func:`read_system_clips` takes them with their speech (``score`` without a truth).
"""

import os
import shutil
import warnings
import weakref
from numbers import Real
from pathlib import Path

import numpy as np
from sklearn.utils import Bunch

from .._compat import Interval, StrOptions, validate_params
from .._disk_cache import DiskCache, entry_key, identity
from .._files import raise_if_unreadable
from .._packed import PackWriter
from ..datasets._layouts import SPEAKERS_FILE
from ..datasets._pose_formats import read_pose
from ..features import Resampler, read_audio
from ..features._energy import speech_energy
from ._saved import a_full_disk_named, new_predictions_folder

__all__ = [
    "OUTPUT_SUFFIXES",
    "VIDEO_CLIP_SUFFIXES",
    "clip_speech",
    "read_predictions",
    "read_system_clips",
    "read_system_outputs",
    "tracked_video",
]

#: The videos a system's folder may hold (GIFs have no sound: a speech file goes beside).
VIDEO_CLIP_SUFFIXES = (".mp4", ".mov", ".webm", ".mkv", ".avi", ".m4v", ".gif")
#: The pose files a system's folder may hold (the package's, and the generators': see
#: :data:`~sklearn_headmotion.datasets.POSE_FORMATS`).
POSE_CLIP_SUFFIXES = (".csv", ".bvh", ".pkl", ".npy", ".mat")
#: Every output a system's folder may hold.
OUTPUT_SUFFIXES = POSE_CLIP_SUFFIXES + VIDEO_CLIP_SUFFIXES
#: The speech files looked for beside an output without a sound track.
SPEECH_SUFFIXES = (".wav", ".flac", ".ogg", ".mp3", ".m4a", ".aac", ".opus")
#: Least share of a video's frames with a tracked face for it to be scored.
MIN_TRACKED_SHARE = 0.5
#: What separates a speech's id from the number of one of its takes (``<id>~2.mp4``).
TAKE_SEPARATOR = "~"
#: What the tracking of a cached entry depended on beyond its inputs (bump on a change).
_TRACKING_VERSION = 1
#: Rates closer than this (relative) are the same: no resampling.
_SAME_RATE = 1e-6


class _Omitted(Exception):
    """An output left out of the scores, with the reason (when others can be scored)."""


def _take_order(path):
    """The speech's own file first, then its takes by number (``~2`` before ``~10``)."""
    _, _, take = path.stem.partition(TAKE_SEPARATOR)
    return (take != "", int(take) if take.isdigit() else 0, take)


def output_files(folder, name):
    """``id -> paths`` (its takes, in order) of the outputs below ``folder``.

    Raises
    ------
    ValueError
        Two files for one id, or no output at all (the folder named).
    """
    found, seen, twice = {}, {}, []
    for path in sorted(folder.rglob("*")):
        relative = path.relative_to(folder)
        hidden = any(part.startswith(".") for part in relative.parts)
        if hidden or path.suffix.lower() not in OUTPUT_SUFFIXES or not path.is_file():
            continue
        if path.name == SPEAKERS_FILE:
            continue  # the index a corpus folder keeps (headmotion extract writes one)
        stem = relative.with_suffix("").as_posix()
        if stem in seen:
            twice.append(f"{stem} ({seen[stem].name}, {path.name})")
            continue
        seen[stem] = path
        found.setdefault(stem.split(TAKE_SEPARATOR)[0], []).append(path)
    if twice:
        raise ValueError(
            f"{name!r}: {os.fspath(folder)!r} has two outputs for {len(twice)} id(s): "
            f"{', '.join(twice[:5])}; keep one."
        )
    if not found:
        raise ValueError(
            f"{name!r}: {os.fspath(folder)!r} holds no output (videos "
            f"{', '.join(VIDEO_CLIP_SUFFIXES)} or pose files {', '.join(POSE_CLIP_SUFFIXES)}, "
            "named by the id of their speech)."
        )
    return {uid: sorted(paths, key=_take_order) for uid, paths in found.items()}


def tracked_video(path, crop, largest_face, cache):
    """The head angles of a video (gaps filled), its frame rate and first frame's time.

    Read from the cache folder ``cache`` (``tracked/`` below it) when this video was
    tracked with these settings before; else tracked, and its entry written there.

    Returns
    -------
    Bunch
        ``head``, ``tracked_share`` (frames with a face), ``frame_rate``,
        ``start_time`` and ``from_cache``.
    """
    from ..datasets._video import track_head

    store = None if cache is None else DiskCache(Path(cache) / "tracked", "a video's poses")
    names = ("head", "timing")
    if store is not None:
        key = entry_key(repr((crop, largest_face, _TRACKING_VERSION)), identity(path))
        if not store.missing(key, names, warn=False):
            stored = store.read(key, names)
            share, rate, start = (float(v) for v in stored["timing"])
            return Bunch(
                head=stored["head"],
                tracked_share=share,
                frame_rate=rate,
                start_time=start,
                from_cache=True,
            )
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
        head=np.asarray(tracked.head, dtype=np.float64),
        tracked_share=float(np.mean(~np.isnan(tracked.angles).any(axis=1))),
        frame_rate=float(tracked.frame_rate),
        start_time=float(tracked.start_time),
        from_cache=False,
    )
    if store is not None:
        timing = [result.tracked_share, result.frame_rate, result.start_time]
        store.write(key, {"head": result.head, "timing": np.asarray(timing)})
    return result


def _motion_of(path, frame_rate, *, pose_rate, video, min_share):
    """One output's motion at ``frame_rate``, its own duration (s) and its tracking.

    ``video`` holds the tracking settings (``crop``, ``largest_face``, ``cache``).
    """
    tracked = None
    if path.suffix.lower() in VIDEO_CLIP_SUFFIXES:
        tracked = tracked_video(path, video["crop"], video["largest_face"], video["cache"])
        if tracked.tracked_share < min_share:
            raise _Omitted(
                f"a face in only {tracked.tracked_share:.0%} of its frames (at least "
                f"{min_share:.0%} are needed)"
            )
        head, rate = tracked.head, tracked.frame_rate
    else:
        pose = read_pose(path, frame_rate=pose_rate)
        head, rate = pose.angles, pose.frame_rate
    head = np.asarray(head, dtype=np.float64)
    seconds = (len(head) - 1) / rate
    if abs(rate - frame_rate) > _SAME_RATE * frame_rate:
        head = Resampler(source_rate=rate, target_rate=frame_rate).fit_transform([head])[0]
    if not np.all(np.isfinite(head)):
        raise ValueError(f"{os.fspath(path)!r}: the motion has NaN or infinite values.")
    return np.asarray(head, dtype=np.float64), seconds, tracked


def _speech_beside(path):
    """The speech file of an output (``<id>.wav``; a take's own, ``<id>~1.wav``, first)."""
    stems = dict.fromkeys([path.stem, path.stem.split(TAKE_SEPARATOR)[0]])
    for stem in stems:
        for suffix in SPEECH_SUFFIXES:
            beside = path.with_name(stem + suffix)
            if beside.is_file():
                return beside
    return None


def _has_sound_track(path):
    from ..datasets._video import _open_container

    with _open_container(path) as container:
        return bool(container.streams.audio)


def _speech_source(path, tracked, sr):
    """Where an output's speech is: ``(path, start_time, n_samples)`` (see clip_speech).

    A video's sound track is taken from its first frame for as long as its frames last
    (at the video's own rate).
    """
    if tracked is not None and _has_sound_track(path):
        n_samples = int(round(len(tracked.head) / tracked.frame_rate * sr))
        return (os.fspath(path), tracked.start_time, n_samples)
    beside = _speech_beside(path)
    if beside is None:
        what = " has no sound track and no" if tracked is not None else ": no"
        raise ValueError(
            f"{os.fspath(path)!r}{what} speech file beside it ({path.stem}.wav or "
            f"{', '.join(SPEECH_SUFFIXES[1:])}): its speech is needed to score it."
        )
    return (os.fspath(beside), None, None)


def clip_speech(source, sr=16000):
    """The speech of an output, read again from its source (see :func:`read_system_clips`).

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


def _diversity(takes, path):
    """How much a speech's takes differ; NaN for one take."""
    from ..metrics import motion_diversity

    if len(takes) < 2:
        return float("nan")
    n = min(len(t) for t in takes)
    return motion_diversity([np.stack([t[:n] for t in takes])]).spread


def _empty_outputs(motion=None):
    """Empty outputs; ``motion`` collects the motion (a list, or a
    :class:`~sklearn_headmotion._packed.PackWriter` that writes each as it comes)."""
    fields = ("ids", "seconds", "diversity", "energy", "speech", "files", "videos", "omitted")
    outputs = Bunch(**{field: [] for field in fields}, n_tracked=0, n_from_cache=0)
    outputs.motion = [] if motion is None else motion
    return outputs


def _read_one(outputs, uid, paths, *, frame_rate, speech, center, pose_rate, sr, video):
    """Append the output ``uid`` (its takes ``paths``) to ``outputs``."""
    path = paths[0]
    try:
        head, seconds, tracked = _motion_of(
            path, frame_rate, pose_rate=pose_rate, video=video, min_share=MIN_TRACKED_SHARE
        )
    except _Omitted as reason:
        outputs.omitted.append((os.fspath(path), str(reason)))
        return
    if tracked is not None:
        outputs.n_from_cache += tracked.from_cache
        outputs.n_tracked += not tracked.from_cache
    if speech:
        source = _speech_source(path, tracked, sr)
        # The speech's energy per frame is all the scores need of it: no waveform kept.
        outputs.energy.append(speech_energy(clip_speech(source, sr), sr, frame_rate, len(head)))
        outputs.speech.append(source)
    others = [
        _motion_of(p, frame_rate, pose_rate=pose_rate, video=video, min_share=0.0)[0]
        for p in paths[1:]
    ]
    outputs.diversity.append(_diversity([head, *others], path))
    outputs.ids.append(uid)
    outputs.motion.append(head - head.mean(axis=0) if center == "utterance" else head)
    outputs.seconds.append(seconds)
    outputs.files.append(os.fspath(path))
    outputs.videos.append(tracked is not None)


#: The options of every reader of a system's outputs, checked.
_READER_CONSTRAINTS = {
    "folder": [str, os.PathLike],
    "center": [StrOptions({"utterance"}), None],
    "pose_rate": [Interval(Real, 0, None, closed="neither"), None],
    "cache": [str, os.PathLike, None],
    "crop": [tuple, None],
    "largest_face": ["boolean"],
}


@validate_params(
    {
        **_READER_CONSTRAINTS,
        "name": [str],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "ids": ["array-like", None],
        "speech": ["boolean"],
        "sr": [Interval(Real, 0, None, closed="neither")],
    },
    prefer_skip_nested_validation=True,
)
def read_system_outputs(
    folder,
    *,
    name,
    frame_rate,
    ids=None,
    speech=True,
    center=None,
    pose_rate=None,
    sr=16000,
    crop=None,
    largest_face=False,
    cache=None,
):
    """A system's outputs in ``folder``, read by the module's rules.

    Parameters
    ----------
    folder : str or path-like
        The system's folder.
    name : str
        The system's name, for messages.
    frame_rate : float
        Frames per second the motion is resampled to.
    ids : list of str, default=None
        Read only these ids' outputs, in this order (the others are ``unmatched``);
        None reads every output, in sorted order.
    speech : bool, default=True
        Find each output's speech and keep its energy per frame.
    center : {None, "utterance"}, default=None
        Subtract each output's mean pose.
    pose_rate : float, default=None
        The pose files' frame rate, overriding their timestamps or header.
    sr : int, default=16000
        Sample rate of the speech.
    crop : tuple of int, default=None
        ``(x, y, width, height)``: track only that panel of each video.
    largest_face : bool, default=False
        Track the largest face where a video shows several.
    cache : str or path-like, default=None
        The cache folder of tracked videos' poses; None tracks every time.

    Returns
    -------
    Bunch
        ``ids``, ``motion`` (degrees at ``frame_rate``, a speech's first take),
        ``seconds`` (each output's own duration), ``diversity`` (how much its takes
        differ, NaN for one take), ``files``, ``videos`` (True for an output tracked
        from a video, False for a pose file), ``energy`` and ``speech`` (with ``speech``:
        the log energy per frame and where the speech is, for :func:`clip_speech`),
        ``omitted`` (``(file, reason)`` of outputs left out), ``missing`` (ids asked
        for without an output), ``unmatched`` (files of other ids), ``n_tracked`` and
        ``n_from_cache`` (videos tracked now, and read from the cache).

    Raises
    ------
    ValueError
        Two outputs for one id, no output at all, an output without its speech (with
        ``speech``), NaN or infinite motion (each named).
    FileNotFoundError
        ``folder`` does not exist.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import soundfile
    >>> from sklearn_headmotion import make_talking_head_corpus
    >>> from sklearn_headmotion.comparison import read_system_outputs
    >>> from sklearn_headmotion.datasets import write_head_csv
    >>> corpus = make_talking_head_corpus(n_utterances=2, duration=(2, 3), random_state=0)
    >>> folder = tempfile.TemporaryDirectory()
    >>> for uid, audio, head in zip(corpus.utterance_ids, corpus.audio, corpus.head):
    ...     write_head_csv(Path(folder.name) / f"{uid}.csv", head, corpus.frame_rate)
    ...     soundfile.write(Path(folder.name) / f"{uid}.wav", audio, corpus.sr)
    >>> outputs = read_system_outputs(folder.name, name="mine", frame_rate=25.0)
    >>> outputs.ids, len(outputs.energy[0]) == len(outputs.motion[0])
    (['utt000', 'utt001'], True)
    >>> folder.cleanup()
    """
    return _read_outputs(
        folder,
        name=name,
        frame_rate=frame_rate,
        ids=ids,
        speech=speech,
        center=center,
        pose_rate=pose_rate,
        sr=sr,
        video={"crop": crop, "largest_face": largest_face, "cache": cache},
    )


def _read_outputs(folder, *, name, frame_rate, ids, speech, center, pose_rate, sr, video,
                  motion=None):  # fmt: skip
    """:func:`read_system_outputs`, the motion collected by ``motion`` (a list if None)."""
    root = Path(folder)
    raise_if_unreadable(root, f"the folder of {name!r}", folder=True)
    if not root.is_dir():
        if root.exists():
            raise NotADirectoryError(f"{name!r}: {os.fspath(folder)!r} is not a folder.")
        raise FileNotFoundError(f"{name!r}: folder not found: {os.fspath(folder)!r}.")
    found = output_files(root, name)
    wanted = list(found) if ids is None else [str(uid) for uid in ids]
    outputs = _empty_outputs(motion)
    outputs.missing = [uid for uid in wanted if uid not in found]
    outputs.unmatched = sorted(
        os.fspath(p.relative_to(root))
        for uid, paths in found.items()
        if uid not in set(wanted)
        for p in paths
    )
    for uid in wanted:
        if uid in found:
            _read_one(
                outputs,
                uid,
                found[uid],
                frame_rate=frame_rate,
                speech=speech,
                center=center,
                pose_rate=pose_rate,
                sr=sr,
                video=video,
            )
    return outputs


def read_system_clips(
    folder, *, name, frame_rate, sr=16000, crop=None, largest_face=False, cache=None
):
    """One system's outputs with their speech, to score without a truth.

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
        The cache folder of tracked poses; None tracks every time.

    Returns
    -------
    Bunch
        As :func:`read_system_outputs` returns it, every output of the folder.

    Raises
    ------
    ValueError
        No output, two outputs for one id, an output without speech, a crop outside the
        frames, or fewer than two outputs that could be scored (each named).

    Warns
    -----
    UserWarning
        Outputs left out (a video with too few frames with a face), named with the reason.
    """
    clips = read_system_outputs(
        folder,
        name=name,
        frame_rate=frame_rate,
        sr=sr,
        crop=crop,
        largest_face=largest_face,
        cache=cache,
    )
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


def _check_not_the_truth(folder, corpus):
    """Refuse a predictions folder that holds the corpus's own pose files."""
    for _, pose in corpus.get("files") or ():
        if Path(pose).resolve().parent == Path(folder).resolve():
            raise ValueError(
                f"{os.fspath(folder)!r} is the corpus's own folder (it holds the true pose "
                f"file {Path(pose).name}): give the folder of the predictions."
            )


def _check_against_truth(outputs, corpus, folder, what, tolerance):
    """Every utterance has an output, of the truth's duration; other files are named."""
    ids = [str(uid) for uid in corpus.utterance_ids]
    unusable = outputs.missing + [f"{Path(f).name} ({why})" for f, why in outputs.omitted]
    if unusable:
        raise ValueError(
            f"{what} in {os.fspath(folder)!r} have no file for {len(unusable)} of the "
            f"{len(ids)} utterances: {', '.join(unusable[:10])}"
            f"{' ...' if len(unusable) > 10 else ''} (expected <id>.csv, <id>.bvh or a video)."
        )
    if outputs.unmatched:
        warnings.warn(
            f"{what}: {len(outputs.unmatched)} file(s) in {os.fspath(folder)!r} match no "
            f"utterance of the corpus and are not scored: {', '.join(outputs.unmatched[:10])}.",
            UserWarning,
            stacklevel=3,
        )
    for uid, path, seconds, truth in zip(ids, outputs.files, outputs.seconds, corpus.head):
        true_seconds = (len(truth) - 1) / corpus.frame_rate
        if abs(seconds - true_seconds) > tolerance:
            raise ValueError(
                f"{what}: {path!r} lasts {seconds:.3f} s but the truth of {uid} "
                f"{true_seconds:.3f} s; more than {tolerance} s apart."
            )


@validate_params(
    {
        **_READER_CONSTRAINTS,
        "corpus": [Bunch],
        "tolerance": [Interval(Real, 0, None, closed="left")],
        "name": [str, None],
    },
    prefer_skip_nested_validation=True,
)
def read_predictions(
    folder,
    corpus,
    *,
    center=None,
    pose_rate=None,
    tolerance=0.1,
    name=None,
    cache=None,
    crop=None,
    largest_face=False,
):
    """Another system's predictions of a corpus, one file per utterance, as trajectories.

    Files are named by utterance id (``<id>.csv`` or ``<id>.bvh``, below ``folder``
    as the ids are below the corpus's folder): the package's CSV as ``headmotion
    predict`` writes it (``time_s, pitch_deg, yaw_deg, roll_deg``, degrees), an
    OpenFace 2.x CSV, or BVH (its ``Head`` joint), read as
    :func:`~sklearn_headmotion.datasets.load_corpus` reads pose files; or a video
    (``<id>.mp4``, ``.mov``, ``.webm``, ``.mkv``, ``.avi``, ``.m4v``, ``.gif``; the
    ``video`` extra), whose head is tracked as
    :func:`~sklearn_headmotion.datasets.read_video` tracks it (every gap filled). Any
    frame rate: each is resampled (linearly) to the corpus's. Takes (``<id>~1.csv``,
    ...): the first is the prediction. The rules are those of every reader of a
    system's outputs (see ``headmotion score --help``).

    Parameters
    ----------
    folder : str or path-like
        The predictions' folder.
    corpus : Bunch
        The truth, as from :func:`~sklearn_headmotion.datasets.load_corpus`
        (``utterance_ids``, ``head``, ``frame_rate``; ``files`` to refuse its own folder).
    center : {None, "utterance"}, default=None
        Subtract each prediction's mean pose, as ``load_corpus(center="utterance")``
        does for the truth: give the same as for the truth.
    pose_rate : float, default=None
        The files' frame rate, overriding their timestamps or header.
    tolerance : float, default=0.1
        Largest difference (seconds) between a prediction's duration and its truth's.
    name : str, default=None
        The system's name, for messages.
    cache : str or path-like, default=None
        The cache folder of tracked videos' poses (``tracked/`` below it), so that a
        video is tracked once; None tracks every time.
    crop : tuple of int, default=None
        ``(x, y, width, height)``: track only that panel of each video.
    largest_face : bool, default=False
        Track the largest face where a video shows several.

    Returns
    -------
    LazyRecordings of ndarray of shape (n_frames_i, 3)
        One per corpus utterance, in the corpus's order, at its ``frame_rate``: read
        one file at a time into a packed file (in ``cache``, else the temporary
        folder; removed when the result is), each a read-only view of it.

    Raises
    ------
    ValueError
        A missing prediction (the message lists the utterances), a video with too few
        frames with a face, two files for one utterance, a duration more than
        ``tolerance`` from the truth's (both named), NaN or non-numeric rows (file and
        row named), or the corpus's own folder.
    FileNotFoundError
        ``folder`` does not exist.

    Warns
    -----
    UserWarning
        Files in ``folder`` that belong to no utterance (named; they are not scored).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from sklearn_headmotion import make_talking_head_corpus
    >>> from sklearn_headmotion.comparison import read_predictions
    >>> from sklearn_headmotion.datasets import write_head_csv
    >>> corpus = make_talking_head_corpus(n_utterances=3, duration=(2, 3), random_state=0)
    >>> folder = tempfile.TemporaryDirectory()
    >>> for uid, head in zip(corpus.utterance_ids, corpus.head):  # another system's files
    ...     write_head_csv(Path(folder.name) / f"{uid}.csv", head[::-1], corpus.frame_rate)
    >>> predictions = read_predictions(folder.name, corpus)
    >>> [len(p) for p in predictions] == [len(h) for h in corpus.head]
    True
    >>> folder.cleanup()
    """
    what = f"the predictions {name!r}" if name else "the predictions"
    if Path(folder).is_dir():
        _check_not_the_truth(folder, corpus)
    # Each prediction is written to a packed file as it is read: one in memory at a time.
    saved = new_predictions_folder(cache)
    writer = None
    try:
        with a_full_disk_named(saved, what):
            writer = PackWriter(os.path.join(saved, "motion.npy"))
            outputs = _read_outputs(
                folder,
                name=name or "the predictions",
                frame_rate=float(corpus.frame_rate),
                ids=list(corpus.utterance_ids),
                speech=False,
                center=center,
                pose_rate=pose_rate,
                sr=16000,
                video={"crop": crop, "largest_face": largest_face, "cache": cache},
                motion=writer,
            )
            _check_against_truth(outputs, corpus, folder, what, tolerance)
            motion = writer.close()
    except BaseException:
        if writer is not None:
            writer.discard()
        shutil.rmtree(saved, ignore_errors=True)
        raise
    # The file goes with the last reader of it (every slice and subset shares the loader).
    weakref.finalize(motion.loader, shutil.rmtree, saved, ignore_errors=True)
    return motion
