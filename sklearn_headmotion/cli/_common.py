"""What several ``headmotion`` sub-commands share: errors, models, corpora, motion files.

Every error for the user is a :class:`CommandError`, a ``ValueError`` or an
``OSError`` with a message that names the problem; ``main`` prints it in one line.
"""

import contextlib
import math
import os
import sys
from pathlib import Path


class CommandError(Exception):
    """An error to report to the user without a traceback."""


@contextlib.contextmanager
def cluster(scheduler):
    """joblib's work on the Dask cluster at ``scheduler`` (nothing changes without one)."""
    if scheduler is None:
        yield
        return
    from ..utils import dask_backend

    try:
        with dask_backend(scheduler) as client:
            print(f"running on the Dask cluster at {scheduler} ({client})", file=sys.stderr)
            yield
    except (ImportError, OSError) as err:
        raise CommandError(str(err)) from err


def _highest_pose_rate(folder):
    """The highest frame rate among a folder's pose files (their own timestamps)."""
    from ..datasets._corpus import _POSE_SUFFIXES, _pose_reader

    rates = [
        _pose_reader(p)[1]
        for p in sorted(Path(folder).iterdir())
        if p.suffix.lower() in _POSE_SUFFIXES and p.name != "speakers.csv" and p.is_file()
    ]
    return max(rates), sorted(set(rates))


def load_corpus_folder(folder, frame_rate=None, center=None, pose_rate=None):
    """The corpus in ``folder``, and the files it holds.

    ``frame_rate``, ``center`` and ``pose_rate`` are ``load_corpus``'s. Without a frame
    rate, a folder
    whose pose files have different rates is resampled to the highest of them, and the
    command says so.
    """
    from ..datasets import load_corpus

    if not Path(folder).is_dir():
        raise CommandError(f"corpus folder not found: {folder}")
    files = [str(p) for p in Path(folder).iterdir()]
    options = {"path": folder, "center": center, "pose_rate": pose_rate}
    try:
        return load_corpus(**options, frame_rate=frame_rate), files
    except ValueError as err:
        if frame_rate is not None or "different frame rates" not in str(err):
            raise
    highest, rates = _highest_pose_rate(folder)
    shown = ", ".join(f"{r:g}" for r in rates)
    print(
        f"the pose files have frame rates {shown}: all are resampled to {highest:g} "
        "frames/s (choose another with --frame-rate)",
        file=sys.stderr,
    )
    return load_corpus(**options, frame_rate=highest), files


def corpus_of(args):
    if args.pose_rate is not None:
        check_frame_rate(args.pose_rate, "--pose-rate")
    return load_corpus_folder(args.corpus, args.frame_rate, args.center, args.pose_rate)


def load_system(path, trust_pickle):
    from ..systems import load_model

    return load_model(path, trust_pickle=trust_pickle)


def check_frame_rate(value, flag="--frame-rate"):
    """A frame rate from the command line: positive, finite, at most 1000."""
    if not (math.isfinite(value) and 0 < value <= 1000):
        raise CommandError(
            f"{flag} must be a positive number of frames per second up to 1000, got {value}"
        )
    return value


def read_motion_file(path, frame_rate, pose_rate=None):
    """A CSV/OpenFace/BVH pose file's angles, resampled to ``frame_rate``.

    ``pose_rate`` overrides the file's own rate (its timestamps or header).
    """
    from ..datasets._corpus import _pose_reader
    from ..features import Resampler

    if not os.path.isfile(path):
        raise CommandError(f"motion file not found: {path}")
    angles, rate, _ = _pose_reader(Path(path), pose_rate=pose_rate)  # load_corpus's defaults
    return Resampler(source_rate=rate, target_rate=frame_rate).fit_transform([angles])[0]


def check_durations(tracks, frame_rate):
    """The tracks (``{title: angles}``) of one sentence must last the same time."""
    lengths = {title: len(track) for title, track in tracks.items()}
    if max(lengths.values()) - min(lengths.values()) > 2:
        shown = ", ".join(f"{t} {n / frame_rate:.2f} s" for t, n in lengths.items())
        raise CommandError(f"the motions differ in duration ({shown}): not one recording?")
    n = min(lengths.values())
    return {title: track[:n] for title, track in tracks.items()}


def centred(tracks, keep_offsets):
    """Every track (``{title: angles}``) on its own mean pose, unless offsets are kept."""
    if keep_offsets:
        return tracks
    return {title: track - track.mean(axis=0) for title, track in tracks.items()}
