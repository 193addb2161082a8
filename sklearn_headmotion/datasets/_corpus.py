"""Loading a folder of recordings: audio files paired with head-motion files."""

import csv
import functools
import os
import warnings
from numbers import Integral, Real
from pathlib import Path

import numpy as np
from sklearn.utils import Bunch

from .._compat import Interval, StrOptions, validate_params
from .._sequences import LazyRecordings
from ..features._audio import audio_length, read_audio
from ..features._resample import Resampler
from ._io import read_bvh, read_head_csv, read_openface_csv, read_text_lines

__all__ = ["load_corpus"]

_AUDIO_SUFFIXES = (".wav", ".flac", ".ogg")
_POSE_SUFFIXES = (".csv", ".bvh")


def _pose_reader(
    path, pose_format="auto", joint="Head", min_confidence=0.8, max_gap=0.2, pose_rate=None
):
    """Read one pose file; returns angles, frame rate and interpolated gaps.

    ``pose_rate`` overrides the file's own rate (OpenFace timestamps, CSV times, BVH
    ``Frame Time``): frame ``i`` is then at ``i / pose_rate``.
    """
    fmt = pose_format
    if fmt == "auto":
        if path.suffix.lower() == ".bvh":
            fmt = "bvh"
        else:
            first = (read_text_lines(path) or [""])[0]
            header = [name.strip() for name in first.split(",")]
            fmt = "openface" if "pose_Rx" in header else "csv"
    if fmt == "openface":
        return read_openface_csv(
            path, min_confidence=min_confidence, max_gap=max_gap, frame_rate=pose_rate
        )
    angles, frame_rate = read_bvh(path, joint=joint) if fmt == "bvh" else read_head_csv(path)
    return angles, float(pose_rate or frame_rate), []


def _read_speakers(folder, ids):
    path = folder / "speakers.csv"
    if not path.exists():
        return np.array(["speaker0"] * len(ids))
    rows = list(csv.DictReader(read_text_lines(path, "Speakers file")))
    if rows and not {"utterance_id", "speaker"} <= set(rows[0]):
        raise ValueError(f"{os.fspath(path)!r} needs the columns utterance_id and speaker.")
    mapping = {row["utterance_id"].strip(): row["speaker"].strip() for row in rows}
    missing = [i for i in ids if i not in mapping]
    if missing:
        raise ValueError(
            f"{os.fspath(path)!r} has no speaker for {len(missing)} utterance(s): {missing[:10]}."
        )
    return np.array([mapping[i] for i in ids])


@validate_params(
    {
        "path": [str, os.PathLike],
        "sr": [Interval(Integral, 1, None, closed="left")],
        "frame_rate": [Interval(Real, 0, None, closed="neither"), None],
        "pose_format": [StrOptions({"auto", "csv", "openface", "bvh"})],
        "joint": [str],
        "center": [StrOptions({"utterance"}), None],
        "min_confidence": [Interval(Real, 0, 1, closed="both")],
        "max_gap": [Interval(Real, 0, None, closed="left"), None],
        "duration_tolerance": [Interval(Real, 0, None, closed="left")],
        "on_unpaired": [StrOptions({"raise", "warn"})],
        "lazy": ["boolean"],
        "pose_rate": [Interval(Real, 0, None, closed="neither"), None],
    },
    prefer_skip_nested_validation=True,
)
def load_corpus(
    path,
    *,
    sr=16000,
    frame_rate=None,
    pose_format="auto",
    joint="Head",
    center=None,
    min_confidence=0.8,
    max_gap=0.2,
    duration_tolerance=0.2,
    on_unpaired="raise",
    lazy=False,
    pose_rate=None,
):
    """Load a folder of speech recordings with the speaker's head motion.

    The folder holds pairs ``<id>.wav`` (or ``.flac``, ``.ogg``) and ``<id>.csv`` (or
    ``<id>.bvh``), and optionally ``speakers.csv`` with columns ``utterance_id,
    speaker``. Pose files are our CSV (``time_s, pitch_deg, yaw_deg, roll_deg``),
    OpenFace 2.x CSV (recognized by its ``pose_Rx`` column) or BVH; see
    :func:`read_head_csv`, :func:`read_openface_csv` and :func:`read_bvh` for their
    conversions into the package's convention (degrees, [pitch, yaw, roll], pitch > 0
    nose down, yaw > 0 nose to the subject's left, roll > 0 top of the head to the
    subject's right).

    Alignment: frame ``i`` of a pose file lies at ``i / frame_rate`` from the start of its
    audio. When the audio lasts longer or shorter than the pose track
    (``(n_frames - 1) / frame_rate``) by at most ``duration_tolerance`` seconds, the longer of
    the two is cut to the shorter (the audio to ``(n_frames - 1) * sr / frame_rate`` samples,
    or the pose to the frames inside the audio), so features at 100 frames/s and head
    motion resampled to 100 frames/s have equal lengths. A larger difference is an error.

    Parameters
    ----------
    path : str or path-like
        The folder.
    sr : int, default=16000
        Sampling rate the audio is resampled to.
    frame_rate : float, default=None
        Frame rate of the returned head motion. None takes it from the files (CSV
        timestamps, BVH ``Frame Time``, snapped to a nominal rate within 0.1%), which
        must then agree with each other within 0.1% (the error lists every file and its
        rate). Given, every pose file whose own rate differs from it by more than 0.1% is
        resampled to it (:class:`~sklearn_headmotion.Resampler`, linear), so folders of
        clips from different cameras (25 and 30 frames/s) load together.
    pose_format : {"auto", "csv", "openface", "bvh"}, default="auto"
        Format of the pose files; ``"auto"`` decides per file.
    joint : str, default="Head"
        BVH joint carrying the head rotation.
    center : {None, "utterance"}, default=None
        ``"utterance"`` subtracts each utterance's mean pose (a camera or posture offset
        that speech cannot predict); the offsets are returned in ``offsets``.
    min_confidence : float, default=0.8
        OpenFace frames below this confidence are gaps.
    max_gap : float or None, default=0.2
        Longest OpenFace gap (seconds) that is interpolated.
    duration_tolerance : float, default=0.2
        Largest difference (seconds) between the audio's and the pose track's durations.
    on_unpaired : {"raise", "warn"}, default="raise"
        An audio file without a pose file or the reverse: an error listing them all, or
        a warning listing them and skipping them.
    lazy : bool, default=False
        Read nothing but the file names now: ``audio`` and ``head`` are
        :class:`~sklearn_headmotion.datasets.LazyRecordings` that read, resample, align
        (and center) an utterance each time it is indexed, so a corpus larger than memory
        can be featurised file by file (:func:`~sklearn_headmotion.features.cached_features`)
        and trained on in chunks. Needs ``frame_rate``; ``offsets`` and ``gaps`` are then
        None, and a file's errors are raised when it is read.
    pose_rate : float, default=None
        The pose files' frame rate, overriding what they say (OpenFace timestamps, CSV
        times, BVH ``Frame Time``): for files whose timestamps are wrong, such as an
        OpenFace CSV stepping by 0.001 s. ``frame_rate`` still sets the rate returned.

    Returns
    -------
    corpus : sklearn.utils.Bunch
        ``audio`` (list of float32 waveforms at ``sr``), ``sr``, ``head`` (list of
        (n_frames_i, 3) arrays), ``frame_rate``, ``speakers``, ``utterance_ids``, ``offsets``
        ((n_utterances, 3) array of subtracted mean poses, or None), ``gaps`` (per
        utterance, the interpolated tracking gaps as (start_s, end_s)), ``files`` (the
        (audio, pose) paths) and ``DESCR``.
    """
    folder = Path(path)
    if not folder.is_dir():
        raise FileNotFoundError(f"Corpus folder not found: {os.fspath(path)!r}.")
    if pose_format not in ("auto", "csv", "openface", "bvh"):
        raise ValueError(f"pose_format must be auto, csv, openface or bvh, got {pose_format!r}.")
    if center not in (None, "utterance"):
        raise ValueError(f"center must be None or 'utterance', got {center!r}.")
    if on_unpaired not in ("raise", "warn"):
        raise ValueError(f"on_unpaired must be 'raise' or 'warn', got {on_unpaired!r}.")

    pose_files, audio_by_stem = {}, {}
    for p in sorted(folder.iterdir()):
        if p.is_dir():
            continue  # a folder named like a data file (sub.wav) is not one
        if p.suffix.lower() in _POSE_SUFFIXES + _AUDIO_SUFFIXES and not p.is_file():
            raise ValueError(
                f"{os.fspath(p)!r} is not a regular file (a pipe or a device?); the "
                "corpus's pose and audio files must be."
            )
        if p.suffix.lower() in _POSE_SUFFIXES and p.name != "speakers.csv":
            if p.stem in pose_files:
                raise ValueError(
                    f"{os.fspath(folder)!r} has two pose files for {p.stem!r}: "
                    f"{pose_files[p.stem].name} and {p.name}; keep one."
                )
            pose_files[p.stem] = p
        elif p.suffix.lower() in _AUDIO_SUFFIXES:
            if p.stem in audio_by_stem:
                raise ValueError(
                    f"{os.fspath(folder)!r} has two audio files for {p.stem!r}: "
                    f"{audio_by_stem[p.stem].name} and {p.name}; keep one."
                )
            audio_by_stem[p.stem] = p
    audio_files = audio_by_stem
    no_pose = sorted(set(audio_files) - set(pose_files))
    no_audio = sorted(set(pose_files) - set(audio_files))
    if no_pose or no_audio:
        message = (
            f"Unpaired files in {os.fspath(folder)!r}: audio without pose "
            f"{[audio_files[s].name for s in no_pose]}, pose without audio "
            f"{[pose_files[s].name for s in no_audio]}."
        )
        if on_unpaired == "raise":
            raise ValueError(message + " Pass on_unpaired='warn' to skip them.")
        warnings.warn(message + " They are skipped.", UserWarning, stacklevel=2)
    ids = sorted(set(audio_files) & set(pose_files))
    if not ids:
        raise ValueError(f"{os.fspath(folder)!r} holds no paired audio and pose files.")

    settings = dict(
        sr=sr,
        frame_rate=frame_rate,
        pose_format=pose_format,
        joint=joint,
        min_confidence=min_confidence,
        max_gap=max_gap,
        duration_tolerance=duration_tolerance,
        center=center,
        pose_rate=pose_rate,
    )
    files = [(audio_files[u], pose_files[u]) for u in ids]
    if lazy:
        return _lazy_corpus(folder, ids, files, settings)
    audio, head, gaps, rates, offsets = [], [], [], {}, []
    for uid, pair in zip(ids, files):
        wave, angles, file_gaps, rate, offset = _load_utterance((uid, *pair), **settings)
        rates[uid] = rate
        audio.append(wave)
        head.append(angles)
        gaps.append(file_gaps)
        offsets.append(offset)

    fps_values = np.array(list(rates.values()))
    if np.ptp(fps_values) > 1e-3 * fps_values.max():
        listing = ", ".join(f"{pose_files[u].name}: {rates[u]:g}" for u in ids)
        raise ValueError(
            f"The pose files have different frame rates ({listing}). Pass "
            "frame_rate=R to resample every file to R frames per second."
        )
    offsets = np.array(offsets) if center == "utterance" else None
    return Bunch(
        audio=audio,
        sr=sr,
        head=head,
        frame_rate=float(frame_rate)
        if frame_rate is not None
        else float(np.round(fps_values.mean(), 6)),
        speakers=_read_speakers(folder, ids),
        utterance_ids=np.array(ids),
        offsets=offsets,
        gaps=gaps,
        files=files,
        DESCR=f"Corpus loaded from {os.fspath(folder)!r}: {len(ids)} utterances.",
    )


def _load_utterance(
    item,
    *,
    sr,
    frame_rate,
    pose_format,
    joint,
    min_confidence,
    max_gap,
    duration_tolerance,
    center,
    pose_rate=None,
    read_wave=True,
):
    """Read, resample, align and center one utterance: ``item`` is (id, audio, pose).

    With ``read_wave=False`` the audio's length comes from its header and the returned
    waveform is None: the head motion alone, without decoding the audio.
    """
    uid, audio_path, pose_path = item
    angles, file_fps, file_gaps = _pose_reader(
        pose_path, pose_format, joint, min_confidence, max_gap, pose_rate
    )
    if frame_rate is not None and abs(file_fps - frame_rate) > 1e-3 * frame_rate:
        angles = Resampler(source_rate=file_fps, target_rate=frame_rate).fit_transform([angles])[0]
    rate = file_fps if frame_rate is None else float(frame_rate)
    wave = read_audio(audio_path, sr) if read_wave else None
    n_samples = len(wave) if read_wave else audio_length(audio_path, sr)
    audio_seconds, pose_seconds = n_samples / sr, (len(angles) - 1) / rate
    if abs(audio_seconds - pose_seconds) > duration_tolerance:
        raise ValueError(
            f"{uid}: the audio lasts {audio_seconds:.3f} s but the pose track "
            f"{pose_seconds:.3f} s ({pose_path.name}); more than "
            f"duration_tolerance={duration_tolerance} s apart."
        )
    n_frames = min(len(angles), int(np.floor(audio_seconds * rate + 1e-9)) + 1)
    angles = angles[:n_frames]
    if wave is not None:
        wave = wave[: int(round((n_frames - 1) * sr / rate))]
    offset = None
    if center == "utterance":
        offset = angles.mean(axis=0)
        angles = angles - offset
    return wave, angles, file_gaps, rate, offset


def _lazy_audio(item, **settings):
    return _load_utterance(item, **settings)[0]


def _lazy_head(item, **settings):
    return _load_utterance(item, read_wave=False, **settings)[1]


def _lazy_corpus(folder, ids, files, settings):
    """The corpus with audio and head motion read from the files when indexed."""
    if settings["frame_rate"] is None:
        raise ValueError(
            "lazy=True reads pose files only when needed, so their frame rate is not known "
            "in advance: pass frame_rate=R (each file is resampled to R if it differs)."
        )
    items = [(uid, *pair) for uid, pair in zip(ids, files)]
    return Bunch(
        audio=LazyRecordings(functools.partial(_lazy_audio, **settings), items),
        sr=settings["sr"],
        head=LazyRecordings(functools.partial(_lazy_head, **settings), items),
        frame_rate=float(settings["frame_rate"]),
        speakers=_read_speakers(folder, ids),
        utterance_ids=np.array(ids),
        offsets=None,
        gaps=None,
        files=files,
        DESCR=f"Corpus in {os.fspath(folder)!r}, read when needed: {len(ids)} utterances.",
    )
