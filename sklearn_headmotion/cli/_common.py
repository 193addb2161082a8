"""What several ``headmotion`` sub-commands share: errors, models, corpora, motion files.

Every error for the user is a :class:`CommandError`, a ``ValueError`` or an
``OSError`` with a message that names the problem; ``main`` prints it in one line.
"""

import contextlib
import math
import os
import sys
from pathlib import Path

from .._files import raise_if_unreadable


class CommandError(Exception):
    """An error to report to the user without a traceback.

    Examples
    --------
    >>> from sklearn_headmotion.cli import CommandError, main
    >>> issubclass(CommandError, Exception)
    True
    """


@contextlib.contextmanager
def cluster(scheduler, timeout=20.0):
    """joblib's work on the Dask cluster at ``scheduler`` (nothing changes without one)."""
    if scheduler is None:
        yield
        return
    from ..utils import dask_backend

    try:
        with dask_backend(scheduler, timeout=timeout) as client:
            print(f"running on the Dask cluster at {scheduler} ({client})", file=sys.stderr)
            yield
    except (ImportError, OSError) as err:
        raise CommandError(str(err)) from err


def check_corpus_folder(path):
    """``--corpus``: a folder that exists and can be read, or a clear error."""
    raise_if_unreadable(path, "corpus folder", folder=True)
    if not Path(path).is_dir():
        raise CommandError(f"corpus folder not found: {path}")


#: Extensions of model files (``train -o``), to recognise one given as speech.
MODEL_SUFFIXES = (".skops", ".pkl", ".pickle", ".joblib")


def _looks_like_model(argument):
    from ..systems._pretrained import PRETRAINED

    return argument in PRETRAINED or argument.lower().endswith(MODEL_SUFFIXES)


def check_model_first(command, model, audio):
    """The model argument comes before the speech: say so when they are swapped."""
    swapped = [a for a in audio if _looks_like_model(a) and not os.path.isfile(a)]
    swapped += [a for a in audio if a.lower().endswith(MODEL_SUFFIXES) and os.path.isfile(a)]
    if swapped and not _looks_like_model(model):
        raise CommandError(
            f"{swapped[0]!r} is a model, given after the speech: the model comes first, "
            f"as in headmotion {command} {swapped[0]} {model}"
        )


def check_audio_files(paths):
    """Audio files given on the command line: readable files, or one clear error."""
    for path in paths:
        raise_if_unreadable(path, "audio file")
    missing = [p for p in paths if not os.path.isfile(p)]
    if missing:
        raise CommandError(f"audio file(s) not found: {', '.join(missing)}")


def corpus_options(args):
    """``load_corpus``'s options from a command's corpus flags."""
    if args.pose_rate is not None:
        check_frame_rate(args.pose_rate, "--pose-rate")
    if args.frame_rate is not None:
        check_frame_rate(args.frame_rate)
    return {
        "frame_rate": args.frame_rate,
        "center": args.center,
        "pose_rate": args.pose_rate,
        "layout": args.layout,
        "recursive": args.recursive,
        "preset": args.preset,
        "on_unpaired": "warn" if args.skip_unpaired else "raise",
        "up_axis": args.up_axis,
    }


def corpus_files(args):
    """The audio and pose files of ``--corpus`` (the command's inputs), found cheaply."""
    from ..datasets._corpus import corpus_layout

    check_corpus_folder(args.corpus)
    options = corpus_options(args)
    found = corpus_layout(args.corpus, options["layout"], options["recursive"], args.preset)
    return [str(p) for _, audio, pose, _ in found for p in (audio, pose)]


def corpus_of(args):
    """The corpus of ``--corpus`` with the command's options, read lazily.

    Nothing but the file names (and each pose file's frame rate) is read now: the
    utterances are read where they are featurised (:func:`cache_folder`). Without
    ``--frame-rate``, a corpus whose pose files have different rates is resampled to
    the highest of them, and the command says so.
    """
    from ..datasets import load_corpus
    from ..datasets._loading import MixedFrameRatesError

    check_corpus_folder(args.corpus)
    options = corpus_options(args)
    try:
        return load_corpus(args.corpus, lazy=True, **options)
    except MixedFrameRatesError as err:
        if options["frame_rate"] is not None:
            raise
        rates = sorted(set(err.rates))
    shown = ", ".join(f"{r:g}" for r in rates)
    print(
        f"the pose files have frame rates {shown}: all are resampled to {rates[-1]:g} "
        "frames/s (choose another with --frame-rate)",
        file=sys.stderr,
    )
    return load_corpus(args.corpus, lazy=True, **{**options, "frame_rate": rates[-1]})


def cache_folder(args):
    """``--cache`` (or the default cache folder), checked writable before any work."""
    from ..systems._corpus_cache import check_cache_folder, default_cache_folder

    folder = args.cache if args.cache is not None else default_cache_folder()
    check_cache_folder(
        folder, "--cache" if args.cache is not None else "--cache (or $HEADMOTION_CACHE)"
    )
    return os.fspath(folder)


def report_cache(summary, quiet):
    """The line that says where the features came from: computed, reused, read."""
    if quiet or not summary:
        return
    print(
        f"feature cache {summary['folder']}: {summary['computed']} utterance(s) computed, "
        f"{summary['reused']} reused; {summary['bytes'] / 1e6:.1f} MB read from it "
        "(reuse it with --cache, or remove it to free the space)",
        file=sys.stderr,
    )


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
    from ..datasets._loading import read_pose_file
    from ..features import Resampler

    raise_if_unreadable(path, "motion file")
    if not os.path.isfile(path):
        raise CommandError(f"motion file not found: {path}")
    angles, rate, _ = read_pose_file(Path(path), pose_rate=pose_rate)  # load_corpus's defaults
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


def prediction_folders(values):
    """``{name: folder}`` from ``--predictions NAME=DIR`` values."""
    folders = {}
    for value in values:
        name, sep, folder = value.partition("=")
        name = name.strip()
        if not sep or not name or not folder:
            raise CommandError(f"--predictions takes NAME=DIR, got {value!r}")
        if name in folders:
            raise CommandError(
                f"--predictions: the name {name!r} is given twice ({folders[name]} and "
                f"{folder}); give each system its own name"
            )
        folders[name] = folder
    return folders


def evaluation_of(args):
    """``--split`` or cross-validation (``--folds``): the comparison's ``evaluation``."""
    if args.split and args.folds is not None:
        raise CommandError("--split and --folds exclude each other: one split has no folds")
    return "split" if args.split else "auto"


def print_comparison(result):
    """A comparison's table, how it was evaluated and its CCA chance level."""
    from ..comparison import format_table

    print(format_table(result))
    print(
        f"\n{result.settings['evaluation_description']}; intervals over "
        f"{result.settings['n_interval_units']} {result.settings['intervals_over']}."
    )
    print(f"CCA chance level (unrelated test pairs): {result.cca_chance:.4f}")
