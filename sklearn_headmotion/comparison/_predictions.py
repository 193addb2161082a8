"""Other systems' predictions, read from folders and matched to a corpus's utterances."""

import os
import warnings
from numbers import Real
from pathlib import Path

import numpy as np
from sklearn.utils import Bunch

from .._compat import Interval, StrOptions, validate_params
from .._files import raise_if_unreadable
from ..datasets._loading import read_pose_file
from ..features import Resampler
from ._system_clips import VIDEO_CLIP_SUFFIXES, tracked_video

__all__ = ["read_predictions"]

#: The files a predictions folder may hold, in the order they are looked for: pose files,
#: then videos (a generator's output, tracked as ``headmotion extract`` tracks them).
PREDICTION_SUFFIXES = (".csv", ".bvh", *VIDEO_CLIP_SUFFIXES)


def _prediction_files(folder, ids):
    """``id -> path`` of the predictions of ``ids`` in ``folder``, and the extra files."""
    found, twice = {}, []
    for uid in ids:
        candidates = [folder / f"{uid}{suffix}" for suffix in PREDICTION_SUFFIXES]
        present = [p for p in candidates if p.is_file()]
        if len(present) > 1:
            twice.append(f"{uid} ({', '.join(p.name for p in present)})")
        elif present:
            found[uid] = present[0]
    if twice:
        raise ValueError(
            f"{os.fspath(folder)!r} has two prediction files for {len(twice)} utterance(s): "
            f"{', '.join(twice[:5])}; keep one."
        )
    taken = {p.resolve() for p in found.values()}
    extra = sorted(
        os.fspath(p.relative_to(folder))
        for p in folder.rglob("*")
        if p.suffix.lower() in PREDICTION_SUFFIXES and p.is_file() and p.resolve() not in taken
    )
    return found, extra


def _check_not_the_truth(folder, corpus):
    """Refuse a predictions folder that holds the corpus's own pose files."""
    for _, pose in corpus.get("files") or ():
        if Path(pose).resolve().parent == folder.resolve():
            raise ValueError(
                f"{os.fspath(folder)!r} is the corpus's own folder (it holds the true pose "
                f"file {Path(pose).name}): give the folder of the predictions."
            )


@validate_params(
    {
        "folder": [str, os.PathLike],
        "corpus": [Bunch],
        "center": [StrOptions({"utterance"}), None],
        "pose_rate": [Interval(Real, 0, None, closed="neither"), None],
        "tolerance": [Interval(Real, 0, None, closed="left")],
        "name": [str, None],
        "cache": [str, os.PathLike, None],
        "crop": [tuple, None],
        "largest_face": ["boolean"],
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
    (``<id>.mp4``, ``.mov``, ``.webm``, ``.mkv``, ``.avi``, ``.gif``; the ``video``
    extra), whose head is tracked as :func:`~sklearn_headmotion.datasets.read_video`
    tracks it (every gap filled). Any frame rate: each is resampled (linearly) to the
    corpus's.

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
        Folder of tracked videos' poses (``tracked/`` below it), so that a video is
        tracked once; None tracks every time.
    crop : tuple of int, default=None
        ``(x, y, width, height)``: track only that panel of each video.
    largest_face : bool, default=False
        Track the largest face where a video shows several.

    Returns
    -------
    list of ndarray of shape (n_frames_i, 3)
        One per corpus utterance, in the corpus's order, at its ``frame_rate``.

    Raises
    ------
    ValueError
        A missing prediction (the message lists the utterances), two files for one
        utterance, a duration more than ``tolerance`` from the truth's (both named),
        NaN or non-numeric rows (file and row named), or the corpus's own folder.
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
    root = Path(folder)
    what = f"the predictions {name!r}" if name else "the predictions"
    raise_if_unreadable(root, f"the folder of {what}", folder=True)
    if not root.is_dir():
        if root.exists():
            raise NotADirectoryError(f"{what}: {os.fspath(folder)!r} is not a folder.")
        raise FileNotFoundError(f"{what}: folder not found: {os.fspath(folder)!r}.")
    _check_not_the_truth(root, corpus)
    ids = [str(uid) for uid in corpus.utterance_ids]
    found, extra = _prediction_files(root, ids)
    missing = [uid for uid in ids if uid not in found]
    if missing:
        raise ValueError(
            f"{what} in {os.fspath(folder)!r} have no file for {len(missing)} of the "
            f"{len(ids)} utterances: {', '.join(missing[:10])}"
            f"{' ...' if len(missing) > 10 else ''} (expected <id>.csv, <id>.bvh or a video)."
        )
    if extra:
        warnings.warn(
            f"{what}: {len(extra)} file(s) in {os.fspath(folder)!r} match no utterance of "
            f"the corpus and are not scored: {', '.join(extra[:10])}.",
            UserWarning,
            stacklevel=2,
        )
    motion = []
    for uid, truth in zip(ids, corpus.head):
        path = found[uid]
        if path.suffix.lower() in VIDEO_CLIP_SUFFIXES:
            tracked = tracked_video(path, crop, largest_face, cache)
            angles, rate = tracked.head, tracked.frame_rate
            if np.isnan(angles).any():
                raise ValueError(f"{what}: {os.fspath(path)!r} shows no face to track.")
        else:
            angles, rate, _ = read_pose_file(path, pose_rate=pose_rate)
        seconds, true_seconds = (len(angles) - 1) / rate, (len(truth) - 1) / corpus.frame_rate
        if abs(seconds - true_seconds) > tolerance:
            raise ValueError(
                f"{what}: {os.fspath(path)!r} lasts {seconds:.3f} s but the truth of {uid} "
                f"{true_seconds:.3f} s; more than {tolerance} s apart."
            )
        if abs(rate - corpus.frame_rate) > 1e-3 * corpus.frame_rate:
            resampler = Resampler(source_rate=rate, target_rate=corpus.frame_rate)
            angles = resampler.fit_transform([angles])[0]
        angles = np.asarray(angles, dtype=float)
        motion.append(angles - angles.mean(axis=0) if center == "utterance" else angles)
    return motion
