"""Options shared by several ``headmotion`` sub-commands."""

import argparse

from ..systems._names import DEFAULT_TAKE_SEED


def add_corpus_options(command):
    """load_corpus's options for a command that reads a corpus folder."""
    command.add_argument(
        "--frame-rate",
        type=float,
        default=None,
        metavar="R",
        help="resample every pose file to R frames per second (default: the files' own "
        "rate; with mixed rates, the highest)",
    )
    command.add_argument(
        "--center",
        choices=("utterance",),
        default=None,
        help="subtract each utterance's mean pose (for trackers whose offsets are not "
        "calibrated, such as video-based ones)",
    )
    command.add_argument(
        "--layout",
        choices=("auto", "flat", "sibling", "speakers"),
        default="auto",
        help="where the files are: flat (<id>.wav beside <id>.csv|.bvh), sibling (wav/ "
        "beside bvh/, pose_csv/ or csv/, as GENEA), speakers (a sub-folder per speaker, as "
        "BEAT); auto (default) where only one fits",
    )
    command.add_argument(
        "--recursive", action="store_true", help="also read the folders below, at any depth"
    )
    command.add_argument(
        "--skip-unpaired",
        action="store_true",
        help="skip audio files without a pose file (and pose files without audio), each "
        "named in a warning; by default they are an error",
    )
    command.add_argument(
        "--up-axis",
        choices=("y", "z"),
        default=None,
        help="BVH skeletons' up axis (default: each file's own, from its spine and neck)",
    )
    command.add_argument(
        "--preset",
        choices=("beat", "genea", "zeggs", "iemocap"),
        default=None,
        help="a corpus's conventions: its layout, head joint and chain; iemocap reads "
        "IEMOCAP's root (only the marker-wearing actor's sentences)",
    )
    add_pose_rate_option(command)
    command.add_argument(
        "--cache",
        metavar="DIR",
        default=None,
        help="feature cache: each utterance's features are computed once into DIR and "
        "reused by later runs on the same files (default: $HEADMOTION_CACHE, else "
        "~/.cache/sklearn-headmotion/features)",
    )


def add_pose_rate_option(command):
    command.add_argument(
        "--pose-rate",
        type=float,
        default=None,
        metavar="R",
        help="the pose files' own frame rate, overriding their timestamps or header "
        "(for OpenFace files whose timestamps are wrong)",
    )


def add_pose_format_options(command):
    """``--format`` and ``--template``: the pose file a command writes.

    The names are checked when the command runs (by the registry of pose formats, which
    ``--help`` does not import).
    """
    command.add_argument(
        "--format",
        metavar="F",
        default=None,
        help="csv (time and angles), bvh (a small skeleton), glb (glTF 2.0, for Blender "
        "and three.js), livelink (Unreal's Live Link Face CSV), or a talking-head "
        "generator's file: liveportrait (.pkl driving template), anitalker or "
        "aniportrait (.npy), styletalk or dreamtalk, sadtalker (.mat); default: the "
        "file's extension, else csv",
    )
    command.add_argument(
        "--template",
        metavar="FILE",
        default=None,
        help="for liveportrait, styletalk/dreamtalk and sadtalker: a file of that format "
        "(from your own driving video) whose every field but the head rotation is kept",
    )


def add_quiet_option(command):
    command.add_argument(
        "--quiet", action="store_true", help="no progress lines on stderr (errors still show)"
    )


def add_overwrite_option(command):
    command.add_argument(
        "--overwrite",
        action="store_true",
        help="replace output files that exist (never the command's own inputs)",
    )


def add_trust_pickle_option(command):
    command.add_argument(
        "--trust-pickle",
        action="store_true",
        help="read model files that are not .skops: pickles run code as they load, so "
        "only for files you made yourself",
    )


def add_scheduler_option(command):
    command.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the parallel work on the Dask cluster whose scheduler is at ADDRESS "
        "(e.g. tcp://10.0.0.5:8786; needs the 'cluster' extra); results are the same",
    )
    command.add_argument(
        "--scheduler-timeout",
        type=float,
        default=20.0,
        metavar="S",
        help="seconds to wait for the scheduler to answer (default: %(default)s)",
    )


def jobs_count(text):
    """``--n-jobs``: as joblib reads it: a count, -1 for every core, -2 all but one..."""
    try:
        n_jobs = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of jobs") from None
    if n_jobs == 0:
        raise argparse.ArgumentTypeError(
            "0 jobs: give a positive count, or -1 for every core, -2 for all cores but one"
        )
    return n_jobs


def add_jobs_option(command, help):
    command.add_argument("--n-jobs", type=jobs_count, default=None, metavar="N", help=help)


def add_clip_options(command):
    command.add_argument(
        "--frame-rate", type=float, default=25.0, help="frames per second (default: 25)"
    )
    command.add_argument(
        "--size", type=int, default=320, help="pixels of each head's square (default: 320)"
    )
    add_pose_rate_option(command)
    command.add_argument(
        "--keep-offsets",
        action="store_true",
        help="keep every track's mean pose (by default each track is centred on its own "
        "mean, so that a tracker's offset does not give a system away)",
    )


#: How a model is named on the command line.
MODEL_HELP = (
    "a model file written by 'headmotion train' (.skops; a pickle needs --trust-pickle), "
    "or a built-in model of real speech: natural, energy-timed (a file of that name wins)"
)


#: The seed of the take a command draws when none is given: the same speech gives the
#: same take in ``predict``, ``stream`` and ``render``, whatever its file's encoding.
DEFAULT_SEED = DEFAULT_TAKE_SEED


def add_seed_option(command):
    command.add_argument(
        "--seed",
        type=int,
        default=None,
        metavar="N",
        help=f"the take to draw, for systems that sample (natural, energy-timed, the HMM "
        f"systems, mlp-context): each seed moves its own way; the default, {DEFAULT_SEED}, "
        "gives the same take of the same speech in predict, stream and render",
    )


def add_write_pickle_option(command):
    command.add_argument(
        "--trust-pickle",
        action="store_true",
        help="write a joblib pickle when the model file's name does not end in .skops "
        "(a pickle runs code as it loads: only for yourself); without it such a name "
        "is refused",
    )


def add_evaluation_options(command):
    """How a corpus is split: cross-validation folds, or the paper's single split."""
    command.add_argument(
        "--folds",
        type=folds_count,
        default=None,
        metavar="K",
        help="cross-validation folds: a number (default: 5, fewer for fewer speakers or "
        "utterances), or 'speakers' for one speaker per fold (3 or more speakers)",
    )
    command.add_argument(
        "--split",
        action="store_true",
        help="one train/test split instead of cross-validation (the paper's: the last "
        "30/163 of one speaker's utterances, or whole speakers held out)",
    )


def folds_count(text):
    """``--folds``: a whole number of at least 2, or ``speakers``."""
    if text == "speakers":
        return text
    try:
        folds = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is neither a number of folds nor 'speakers'"
        ) from None
    if folds < 2:
        raise argparse.ArgumentTypeError(f"{folds} folds: give 2 or more, or 'speakers'")
    return folds


def crop_option(value):
    """``X:Y:W:H`` -> ``(x, y, width, height)`` in pixels."""
    try:
        x, y, width, height = (int(part) for part in value.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{value!r}: give X:Y:W:H in pixels (left, top, width, height), e.g. 0:0:512:512"
        ) from None
    if x < 0 or y < 0 or width < 1 or height < 1:
        raise argparse.ArgumentTypeError(
            f"{value!r}: X and Y must be 0 or more, the width and height 1 or more"
        )
    return x, y, width, height


def add_predictions_option(command, *, required):
    command.add_argument(
        "--predictions",
        action="append",
        default=[],
        required=required,
        metavar="NAME=DIR",
        help="another system's predictions to score beside the others: DIR holds one file "
        "per utterance, named by its id (<id>.csv as 'headmotion predict' writes, "
        "OpenFace CSV or <id>.bvh; any frame rate, resampled to the truth's; --center "
        "applies to them too); repeat for several systems",
    )


def add_rendering_options(command):
    """The options of every command that renders clips: size, rate, files, progress."""
    add_clip_options(command)
    add_overwrite_option(command)
    add_trust_pickle_option(command)
    add_quiet_option(command)
