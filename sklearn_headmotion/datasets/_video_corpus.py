"""Talking videos to a corpus folder: ``<id>.wav`` + ``<id>.csv`` per utterance."""

import csv
import os
from numbers import Integral, Real
from pathlib import Path

import numpy as np
from sklearn.utils import Bunch

from .._compat import Interval, validate_params
from .._files import OutputFolder, atomic_output, raise_if_unreadable
from .._sequences import runs
from ..features._energy import frame_energy_db
from ._io import _atomic_open, write_head_csv
from ._video import long_gap_error, read_video_audio, track_head

# A frame is silent when its energy is this far below the recording's loud frames (the
# 95th percentile), which keeps the threshold independent of the recording level.
_SILENCE_DB = -30.0
# A stretch with less speech than this share of its frames is not an utterance.
_MIN_SPEECH_SHARE = 0.2


def pause_cuts(usable, silent, frame_rate, *, min_duration, max_duration, min_pause):
    """Cut a recording into utterances at pauses, inside stretches with a face.

    Parameters
    ----------
    usable : ndarray of shape (n_frames,) of bool
        Frames with head angles (a face, or a short interpolated gap).
    silent : ndarray of shape (n_frames,) of bool
        Frames without speech.
    frame_rate : float
        Frames per second.
    min_duration, max_duration : float
        Shortest and longest utterance (s).
    min_pause : float
        Shortest silence (s) to cut at; the cut is in its middle.

    Returns
    -------
    list of (int, int)
        ``(start, stop)`` frames of each utterance.
    """
    shortest, longest = round(min_duration * frame_rate), round(max_duration * frame_rate)
    pause = round(min_pause * frame_rate)
    segments = []
    for start, stop, ok in runs(usable):
        if not ok:
            continue
        cuts = [
            (a + b) // 2
            for a, b, quiet in runs(silent[start:stop])
            if quiet and b - a >= pause and a > 0 and b < stop - start
        ]
        begin = start
        for cut in [start + c for c in cuts] + [stop]:
            while cut - begin > longest:  # no pause in time: cut at the quietest frame
                window = slice(begin + shortest, begin + longest)
                forced = window.start + int(np.argmax(silent[window]))
                segments.append((begin, forced))
                begin = forced
            if cut - begin >= shortest:
                segments.append((begin, cut))
                begin = cut
    return [(a, b) for a, b in segments if np.mean(~silent[a:b]) >= _MIN_SPEECH_SHARE]


def _write_wav(path, audio, sr):
    import soundfile

    with atomic_output(path, overwrite=True) as temporary:
        soundfile.write(temporary, audio, sr, format="WAV", subtype="PCM_16")


def _write_speakers(folder, speakers):
    """Add ``utterance_id, speaker`` rows to the folder's ``speakers.csv``."""
    path = Path(folder.claim("speakers.csv", overwrite=True))  # the package's own index
    rows = {}
    if path.exists():
        with open(path, newline="") as handle:
            rows = {r["utterance_id"]: r["speaker"] for r in csv.DictReader(handle)}
    rows.update(speakers)
    # The folder's own index, merged with what was there: always rewritten.
    with _atomic_open(path, overwrite=True, newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["utterance_id", "speaker"])
        writer.writerows(sorted(rows.items()))


def _video_utterances(
    path, *, sr, max_gap, min_confidence, split, durations, model, progress, with_audio=True
):
    """Track one video and cut it into utterances (nothing written yet)."""
    tracked = track_head(
        path,
        max_gap=max_gap,
        min_confidence=min_confidence,
        with_audio=with_audio,
        landmarker_model=model,
        progress=progress,
    )
    head, usable, rate, n_frames = (
        tracked.head,
        tracked.usable,
        tracked.frame_rate,
        len(tracked.head),
    )
    if not split and not usable.all():
        raise long_gap_error(path, tracked, max_gap, "Use split_at_pauses=True to skip them.")
    audio = None
    if with_audio:
        audio = read_video_audio(
            path, sr=sr, start_time=tracked.start_time, n_samples=round(n_frames / rate * sr)
        )
    if split:
        energy = frame_energy_db(audio, sr, rate, n_frames)
        silent = energy < np.percentile(energy, 95) + _SILENCE_DB
        segments = pause_cuts(usable, silent, rate, **durations)
    else:
        segments = [(0, n_frames)]
    samples = [(round(a / rate * sr), round(b / rate * sr)) for a, b in segments]
    return Bunch(
        head=head,
        audio=audio,
        frame_rate=rate,
        segments=segments,
        samples=samples,
        n_frames=n_frames,
        n_lost=int(np.isnan(tracked.angles).any(axis=1).sum()),
        n_unusable=int((~usable).sum()),
        n_used=int(sum(b - a for a, b in segments)),
    )


@validate_params(
    {
        "videos": ["array-like"],
        "directory": [str, os.PathLike],
        "split_at_pauses": ["boolean"],
        "sr": [Interval(Integral, 1000, None, closed="left")],
        "max_gap": [Interval(Real, 0, None, closed="left"), None],
        "min_confidence": [Interval(Real, 0, 1, closed="both")],
        "min_duration": [Interval(Real, 0, None, closed="neither")],
        "max_duration": [Interval(Real, 0, None, closed="neither")],
        "min_pause": [Interval(Real, 0, None, closed="neither")],
        "landmarker_model": [str, os.PathLike, None],
        "progress": [callable, None],
        "with_audio": ["boolean"],
        "overwrite": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def extract_corpus(
    videos,
    directory,
    *,
    split_at_pauses=False,
    sr=16000,
    max_gap=0.2,
    min_confidence=0.9,
    min_duration=2.0,
    max_duration=10.0,
    min_pause=0.3,
    landmarker_model=None,
    progress=None,
    with_audio=True,
    overwrite=False,
):
    """Turn talking videos into a corpus folder for :func:`load_corpus`.

    For each video, the head angles (:func:`read_video`) and the speech are written as
    ``<id>.csv`` and ``<id>.wav`` (16-bit PCM), and ``speakers.csv`` maps each utterance
    to its video's name (edit it when several videos show one person, so that
    cross-validation by speaker keeps them together). A video's files are written only
    once all of it is read: a video that fails leaves nothing behind.

    Needs the ``video`` extra (mediapipe 0.10.14 and PyAV).

    Parameters
    ----------
    videos : list of str or path-like
        Video files with a speech track; their names (without suffix) must differ.
    directory : str or path-like
        Output folder, created if missing.
    split_at_pauses : bool, default=False
        Cut each recording into utterances of ``min_duration`` to ``max_duration``
        seconds in the middle of silent stretches of at least ``min_pause`` seconds
        (the paper used sentences), leaving out stretches without a usable face and
        stretches with hardly any speech; the ids are ``<video>_000``, ``<video>_001``, ...
        False keeps each video whole (id ``<video>``), and a stretch without a face
        longer than ``max_gap`` is an error.
    sr : int, default=16000
        Sample rate of the WAV files.
    max_gap : float or None, default=0.2
        Longest run of lost frames (s) to interpolate.
    min_confidence : float, default=0.9
        Least fit quality of a frame to keep (see :func:`read_video`).
    min_duration, max_duration : float, default=2.0, 10.0
        Shortest and longest utterance (s) when splitting.
    min_pause : float, default=0.3
        Shortest silence (s) to cut at when splitting.
    landmarker_model : str or path-like, default=None
        A MediaPipe face landmarker model file for the Tasks API (see :func:`read_video`).
    progress : callable, default=None
        Called as ``progress(video, n_done, n_total)`` while a video is tracked.
    with_audio : bool, default=True
        Write each utterance's speech. False writes the head pose alone (``<id>.csv``),
        for videos without a sound track or when the speech comes from elsewhere; it
        cannot split at pauses, which are found in the speech.
    overwrite : bool, default=False
        Replace ``<id>.wav`` and ``<id>.csv`` files that the package wrote in
        ``directory`` before (``speakers.csv`` is always merged with the new rows).
        Other files are never touched, and a non-empty folder that the package did not
        write (it keeps a manifest of what it writes) is refused even with it.

    Returns
    -------
    list of Bunch
        One per video: ``video``, ``utterance_ids``, ``n_frames``, ``n_lost`` (frames
        without a usable face), ``n_unusable`` (of those, frames in gaps too long to
        interpolate) and ``n_used`` (frames written).

    Examples
    --------
    >>> from sklearn_headmotion.datasets import extract_corpus, load_corpus
    >>> extract_corpus(["talk.mp4"], "my_corpus", split_at_pauses=True)  # doctest: +SKIP
    >>> corpus = load_corpus("my_corpus")  # doctest: +SKIP
    """
    videos = [Path(v) for v in videos]
    if not videos:
        raise ValueError("extract_corpus needs at least one video.")
    if split_at_pauses and not with_audio:
        raise ValueError(
            "split_at_pauses finds the pauses in the speech: it needs with_audio=True."
        )
    if min_duration > max_duration:
        raise ValueError(
            f"min_duration={min_duration} s is longer than max_duration={max_duration} s."
        )
    by_stem = {}
    for video in videos:
        if video.stem in by_stem:
            raise ValueError(
                f"{os.fspath(by_stem[video.stem])!r} and {os.fspath(video)!r} would both be "
                f"written as {video.stem}.*; rename one."
            )
        by_stem[video.stem] = video
    for video in videos:
        raise_if_unreadable(video, "video file")
    missing = [os.fspath(v) for v in videos if not v.is_file()]
    if missing:
        raise FileNotFoundError(f"Video file(s) not found: {missing}.")
    folder = OutputFolder(directory, overwrite=overwrite, inputs=videos)
    durations = dict(min_duration=min_duration, max_duration=max_duration, min_pause=min_pause)
    reports = []
    for video in videos:
        found = _video_utterances(
            video,
            sr=sr,
            max_gap=max_gap,
            min_confidence=min_confidence,
            split=split_at_pauses,
            durations=durations,
            model=landmarker_model,
            progress=None if progress is None else lambda d, t, v=video: progress(v, d, t),
            with_audio=with_audio,
        )
        ids = (
            [f"{video.stem}_{k:03d}" for k in range(len(found.segments))]
            if split_at_pauses
            else [video.stem]
        )
        _write_utterances(folder, ids, found, sr)
        _write_speakers(folder, dict.fromkeys(ids, video.stem))
        reports.append(
            Bunch(
                video=os.fspath(video),
                utterance_ids=ids,
                **{k: found[k] for k in ("n_frames", "n_lost", "n_unusable", "n_used")},
            )
        )
    return reports


def _write_utterances(folder, ids, found, sr):
    """Write every utterance of one video into ``folder``, or (on any error) none of them."""
    names = [(f"{uid}.wav", f"{uid}.csv") for uid in ids]
    if found.audio is None:  # pose only
        names = [(None, pose) for _, pose in names]
    folder.check([n for pair in names for n in pair if n is not None])
    written = []
    try:
        for (wav, pose), (a, b), (sa, sb) in zip(names, found.segments, found.samples):
            if wav is not None:
                written.append(folder.claim(wav))
                _write_wav(written[-1], found.audio[sa:sb], sr)
            written.append(folder.claim(pose))
            write_head_csv(written[-1], found.head[a:b], found.frame_rate, overwrite=True)
    except BaseException:
        for path in written:
            Path(path).unlink(missing_ok=True)
        raise
