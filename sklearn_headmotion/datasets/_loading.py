"""Reading a corpus's utterances: each pose file by its format, aligned with its audio.

The one place that turns ``(id, audio, pose, speaker)`` into a corpus: every layout
(:mod:`._layouts`), :func:`~sklearn_headmotion.load_corpus` and
:func:`~sklearn_headmotion.datasets.load_iemocap` hand their utterances here.
"""

import functools

import numpy as np
from sklearn.utils import Bunch

from .._sequences import LazyRecordings
from ..exceptions import CorpusError
from ..features._audio_files import audio_length, read_audio
from ..features._resample import Resampler
from ._iemocap_head import read_iemocap_head
from ._layouts import speaker_array

__all__ = ["MixedFrameRatesError", "load_utterances", "read_pose_file"]


class MixedFrameRatesError(ValueError):
    """The pose files of a corpus have different frame rates (``rates``, per file)."""

    def __init__(self, message, rates):
        super().__init__(message)
        self.rates = rates


#: The talking-head generators' formats, read through the registry of pose formats.
GENERATOR_FORMATS = (
    "liveportrait",
    "anitalker",
    "aniportrait",
    "styletalk",
    "dreamtalk",
    "sadtalker",
)


def read_pose_file(
    path,
    pose_format="auto",
    joint="Head",
    min_confidence=0.8,
    max_gap=0.2,
    pose_rate=None,
    relative_to=None,
    up_axis=None,
):
    """Read one pose file through the registry of pose formats (IEMOCAP's aside);
    returns angles, frame rate and interpolated gaps.

    ``pose_rate`` overrides the file's own rate (OpenFace timestamps, CSV times, BVH
    ``Frame Time``, a generator's documented rate): frame ``i`` is then at
    ``i / pose_rate``.
    """
    if pose_format == "iemocap":
        angles, frame_rate, _ = read_iemocap_head(path)
        return angles, float(pose_rate or frame_rate), []
    from ._pose_formats import read_pose

    pose = read_pose(
        path,
        None if pose_format == "auto" else pose_format,
        frame_rate=pose_rate,
        joint=joint,
        relative_to=relative_to,
        up_axis=up_axis,
        min_confidence=min_confidence,
        max_gap=max_gap,
    )
    return pose.angles, pose.frame_rate, pose.gaps


def load_utterances(found, settings, *, lazy, where):
    """The corpus Bunch of ``found`` utterances ``(id, audio, pose, speaker)``.

    ``settings`` are :func:`_load_utterance`'s; ``where`` names the corpus in messages.
    """
    ids = [u[0] for u in found]
    files = [(u[1], u[2]) for u in found]
    speakers = speaker_array(found)
    if lazy:
        return _lazy_corpus(where, ids, files, speakers, settings)
    audio, head, gaps, rates, offsets = [], [], [], {}, []
    for uid, pair in zip(ids, files):
        wave, angles, file_gaps, rate, offset = _load_utterance((uid, *pair), **settings)
        rates[uid] = rate
        audio.append(wave)
        head.append(angles)
        gaps.append(file_gaps)
        offsets.append(offset)

    fps_values = _one_frame_rate(ids, files, rates)
    frame_rate = settings["frame_rate"]
    return Bunch(
        audio=audio,
        sr=settings["sr"],
        head=head,
        frame_rate=float(frame_rate)
        if frame_rate is not None
        else float(np.round(fps_values.mean(), 6)),
        speakers=speakers,
        utterance_ids=np.array(ids),
        offsets=np.array(offsets) if settings["center"] == "utterance" else None,
        gaps=gaps,
        files=files,
        DESCR=f"Corpus loaded from {where!r}: {len(ids)} utterances.",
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
    relative_to=None,
    up_axis=None,
    read_wave=True,
):
    """Read, resample, align and center one utterance: ``item`` is (id, audio, pose).

    With ``read_wave=False`` the audio's length comes from its header and the returned
    waveform is None: the head motion alone, without decoding the audio.
    """
    uid, audio_path, pose_path = item
    angles, file_fps, file_gaps = read_pose_file(
        pose_path, pose_format, joint, min_confidence, max_gap, pose_rate, relative_to, up_axis
    )
    if frame_rate is not None and abs(file_fps - frame_rate) > 1e-3 * frame_rate:
        angles = Resampler(source_rate=file_fps, target_rate=frame_rate).fit_transform([angles])[0]
    rate = file_fps if frame_rate is None else float(frame_rate)
    wave = read_audio(audio_path, sr) if read_wave else None
    n_samples = len(wave) if read_wave else audio_length(audio_path, sr)
    audio_seconds, pose_seconds = n_samples / sr, (len(angles) - 1) / rate
    if abs(audio_seconds - pose_seconds) > duration_tolerance:
        raise CorpusError(
            f"{uid}: the audio lasts {audio_seconds:.3f} s but the pose track "
            f"{pose_seconds:.3f} s ({pose_path.name}); more than "
            f"duration_tolerance={duration_tolerance} s apart.",
            path=pose_path,
            utterance=uid,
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


def _common_frame_rate(ids, files, settings):
    """The pose files' one frame rate, read file by file (one in memory at a time)."""
    options = {k: settings[k] for k in ("pose_format", "joint", "min_confidence", "max_gap")}
    options.update(
        {k: settings.get(k) for k in ("pose_rate", "relative_to", "up_axis")},
    )
    rates = {}
    for uid, (_, pose) in zip(ids, files):
        rates[uid] = read_pose_file(pose, **options)[1]
    return float(np.round(_one_frame_rate(ids, files, rates).mean(), 6))


def _one_frame_rate(ids, files, rates):
    """The files' rates (``rates``: id -> rate) as an array, or an error naming them."""
    values = np.array(list(rates.values()))
    if np.ptp(values) > 1e-3 * values.max():
        listing = ", ".join(f"{pose.name}: {rates[u]:g}" for u, (_, pose) in zip(ids, files))
        raise MixedFrameRatesError(
            f"The pose files have different frame rates ({listing}). Pass "
            "frame_rate=R to resample every file to R frames per second.",
            rates=list(values),
        )
    return values


def _lazy_corpus(where, ids, files, speakers, settings):
    """The corpus with audio and head motion read from the files when indexed.

    Without a ``frame_rate``, every pose file is read once now (one at a time) for its
    rate; the corpus's is theirs when they agree.
    """
    if settings["frame_rate"] is None:
        settings = {**settings, "frame_rate": _common_frame_rate(ids, files, settings)}
    items = [(uid, *pair) for uid, pair in zip(ids, files)]
    return Bunch(
        audio=LazyRecordings(functools.partial(_lazy_audio, **settings), items),
        sr=settings["sr"],
        head=LazyRecordings(functools.partial(_lazy_head, **settings), items),
        frame_rate=float(settings["frame_rate"]),
        speakers=speakers,
        utterance_ids=np.array(ids),
        offsets=None,
        gaps=None,
        files=files,
        DESCR=f"Corpus in {where!r}, read when needed: {len(ids)} utterances.",
    )
