"""The ``headmotion`` command: compare the systems, train a model, predict head motion."""

import argparse
import sys

from . import _commands as commands_
from ._commands import CommandError
from ._version import __version__
from .systems import SYSTEMS
from .systems._registry import describe_systems


def build_parser():
    """Build the argument parser of the ``headmotion`` command.

    Returns
    -------
    argparse.ArgumentParser
        The parser, with one sub-command per task.
    """
    parser = argparse.ArgumentParser(
        prog="headmotion",
        description=(
            "Speech-driven head motion synthesis: predict head rotation (pitch, yaw, "
            "roll) from speech with trajectory HMMs or a neural network."
        ),
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    compare = commands.add_parser(
        "compare",
        help="reproduce the paper's comparison of systems",
        description=(
            "Train and score trajectory HMMs (graf4, fine6, kmeans8; recognized and true "
            "classes), the BP network, the speech-timed avatar system and the baselines on "
            "one train/test split; write report.md, results.csv, results.json and figures. "
            "The default synthetic corpus takes about 4 minutes on an otherwise idle "
            "2-core machine with --n-jobs 2 (3 min 50 s, measured 2026-12-17)."
        ),
    )
    compare.add_argument(
        "--corpus",
        metavar="DIR",
        help="corpus folder (see load_corpus); default: the synthetic corpus",
    )
    compare.add_argument(
        "--quick",
        action="store_true",
        help="small corpus and few iterations (29 s on an idle 2-core machine with --n-jobs 2)",
    )
    compare.add_argument(
        "--out",
        metavar="DIR",
        default="headmotion_results",
        help="output folder (default: %(default)s)",
    )
    compare.add_argument(
        "--n-jobs", type=int, default=None, metavar="N", help="parallel jobs (default: one)"
    )
    compare.add_argument(
        "--random-state", type=int, default=0, metavar="N", help="seed (default: %(default)s)"
    )
    _add_scheduler_option(compare)
    _add_corpus_options(compare)
    _add_overwrite_option(compare)
    _add_quiet_option(compare)
    compare.set_defaults(func=commands_.compare)

    train = commands.add_parser("train", help="train a model and save it")
    train.add_argument(
        "--corpus", metavar="DIR", help="corpus folder; default: the synthetic corpus"
    )
    train.add_argument(
        "--model",
        choices=list(SYSTEMS),
        required=True,
        help="named system: " + "; ".join(describe_systems()),
    )
    train.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="FILE",
        help=(
            "model file to write: NAME.skops for a file others can load safely (needs "
            "the 'secure' extra), any other name for a joblib pickle (load only your own)"
        ),
    )
    train.add_argument(
        "--n-jobs", type=int, default=None, metavar="N", help="parallel jobs (default: one)"
    )
    train.add_argument("--random-state", type=int, default=0, metavar="N")
    _add_scheduler_option(train)
    _add_corpus_options(train)
    _add_overwrite_option(train)
    _add_quiet_option(train)
    train.set_defaults(func=commands_.train)

    predict = commands.add_parser(
        "predict",
        help="predict head motion for speech files",
        description=(
            "Predict head motion for each audio file. A .skops model file is loaded "
            "securely (only the types the package's model files contain are built); any "
            "other model file is a pickle, which runs code when loaded: it is read only "
            "with --trust-pickle."
        ),
    )
    predict.add_argument(
        "model",
        help="model file written by 'headmotion train' (.skops; a pickle needs --trust-pickle)",
    )
    predict.add_argument("audio", nargs="+", help="speech files (WAV, FLAC, OGG)")
    predict.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="DIR|FILE",
        help="output folder, or for one recording a file whose extension (.csv, .bvh, "
        ".glb) sets the format",
    )
    predict.add_argument(
        "--format",
        choices=("csv", "bvh", "glb", "livelink"),
        default=None,
        help="csv (time and angles), bvh (a small skeleton), glb (glTF 2.0 with an "
        "animated Head node, for Blender and three.js) or livelink (Unreal's Live Link "
        "Face CSV); default: the file's extension, else csv",
    )
    predict.add_argument(
        "--frame-rate",
        type=float,
        default=25.0,
        help="frame rate of the output (default: %(default)s)",
    )
    predict.add_argument(
        "--seed",
        type=int,
        default=None,
        metavar="N",
        help="draw a take with this seed instead of the system's own (systems that "
        "sample: natural, energy-timed, the HMM systems, mlp-context); each seed moves its "
        "own way",
    )
    predict.add_argument(
        "--center",
        choices=("utterance",),
        default=None,
        help="subtract each prediction's mean pose (as load_corpus's center='utterance')",
    )
    predict.add_argument(
        "--motion-scale",
        type=float,
        default=None,
        metavar="X",
        help="scale the motion (1: the training motion's amplitude and speed; 0: still); "
        "for systems with that setting (natural)",
    )
    _add_overwrite_option(predict)
    _add_trust_pickle_option(predict)
    _add_quiet_option(predict)
    predict.set_defaults(func=commands_.predict)
    _add_stream_command(commands)

    extract = commands.add_parser(
        "extract",
        help="turn talking videos into a corpus folder (needs the 'video' extra)",
        description=(
            "Track the head (MediaPipe face mesh and a rigid fit of its canonical face) "
            "and take the speech of each video; write <id>.wav and <id>.csv per utterance "
            "and speakers.csv, ready for 'headmotion compare --corpus DIR'."
        ),
    )
    extract.add_argument("videos", nargs="+", metavar="VIDEO", help="video files with speech")
    extract.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    extract.add_argument(
        "--split-at-pauses",
        action="store_true",
        help="cut recordings into utterances of 2-10 s at silences, skipping stretches "
        "without a face",
    )
    extract.add_argument(
        "--no-audio",
        action="store_true",
        help="write the head pose only (<id>.csv), for videos without a sound track",
    )
    extract.add_argument(
        "--max-gap",
        type=float,
        default=0.2,
        metavar="SECONDS",
        help="longest stretch without a face to interpolate (default: %(default)s)",
    )
    extract.add_argument(
        "--landmarker-model",
        metavar="FILE",
        help="a MediaPipe face_landmarker.task model to track with the Tasks API",
    )
    _add_overwrite_option(extract)
    _add_quiet_option(extract)
    extract.set_defaults(func=commands_.extract)
    _add_rendering_commands(commands)
    return parser


def _add_stream_command(commands):
    from . import _stream_command

    stream = commands.add_parser(
        "stream",
        help="stream head motion from speech as it is spoken (live avatars)",
        description=(
            "Predict head motion while speech comes in: from a file (at real-time pace "
            "with --realtime), from raw PCM on standard input ('-', e.g. arecord -f "
            "S16_LE -r 16000 -c 1 -t raw | headmotion stream model.skops -), or from the "
            "microphone (the 'microphone' extra). Poses go to standard output as JSON "
            "lines or CSV as soon as they are final, a fixed latency (the look-ahead plus "
            "one frame) after their time, and to avatar software over VMC with --vmc. "
            "Systems that stream: natural, energy-timed, mlp-paper, mlp-context and the "
            "random baselines."
        ),
    )
    stream.add_argument("model", help="model file written by 'headmotion train'")
    stream.add_argument(
        "audio",
        nargs="?",
        help="speech file, or '-' for raw mono PCM at the model's rate on standard input",
    )
    stream.add_argument(
        "--microphone", action="store_true", help="listen to the default microphone"
    )
    stream.add_argument(
        "--realtime", action="store_true", help="read a file at the pace it would be spoken"
    )
    stream.add_argument(
        "--raw-format",
        choices=sorted(_stream_command.RAW_FORMATS),
        default="s16le",
        help="sample format of raw PCM on standard input (default: %(default)s)",
    )
    stream.add_argument(
        "--lookahead",
        type=float,
        default=0.3,
        metavar="S",
        help="seconds of speech heard past a pose before it is sent (default: %(default)s)",
    )
    stream.add_argument(
        "--chunk-ms",
        type=int,
        default=20,
        metavar="MS",
        help="milliseconds of audio per step (default: %(default)s)",
    )
    stream.add_argument(
        "--output-format",
        choices=("jsonl", "csv", "none"),
        default="jsonl",
        help="poses on standard output (default: %(default)s)",
    )
    stream.add_argument(
        "--vmc",
        nargs="?",
        const="127.0.0.1:39539",
        metavar="HOST:PORT",
        help="also send the head bone's rotation over the VMC protocol (OSC over UDP; "
        "the 'avatar' extra) to HOST:PORT (default when given alone: 127.0.0.1:39539)",
    )
    stream.add_argument(
        "--seed", type=int, default=None, metavar="N", help="seed of the takes (sampling systems)"
    )
    _add_trust_pickle_option(stream)
    _add_quiet_option(stream)
    stream.set_defaults(func=_stream_command.stream)


def _add_corpus_options(command):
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
    _add_pose_rate_option(command)


def _add_pose_rate_option(command):
    command.add_argument(
        "--pose-rate",
        type=float,
        default=None,
        metavar="R",
        help="the pose files' own frame rate, overriding their timestamps or header "
        "(for OpenFace files whose timestamps are wrong)",
    )


def _add_quiet_option(command):
    command.add_argument(
        "--quiet", action="store_true", help="no progress lines on stderr (errors still show)"
    )


def _add_overwrite_option(command):
    command.add_argument(
        "--overwrite",
        action="store_true",
        help="replace output files that exist (never the command's own inputs)",
    )


def _add_trust_pickle_option(command):
    command.add_argument(
        "--trust-pickle",
        action="store_true",
        help="read model files that are not .skops: pickles run code as they load, so "
        "only for files you made yourself",
    )


def _add_scheduler_option(command):
    command.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the parallel work on the Dask cluster whose scheduler is at ADDRESS "
        "(e.g. tcp://10.0.0.5:8786; needs the 'cluster' extra); results are the same",
    )


def _add_clip_options(command):
    command.add_argument(
        "--frame-rate", type=float, default=25.0, help="frames per second (default: 25)"
    )
    command.add_argument(
        "--size", type=int, default=320, help="pixels of each head's square (default: 320)"
    )
    _add_pose_rate_option(command)
    command.add_argument(
        "--keep-offsets",
        action="store_true",
        help="keep every track's mean pose (by default each track is centred on its own "
        "mean, so that a tracker's offset does not give a system away)",
    )


def _add_rendering_commands(commands):
    """The sub-commands that render motion and run a rating test."""
    render = commands.add_parser(
        "render",
        help="render head motion as an animated head with its speech (MP4 or GIF)",
        description=(
            "Render tracks side by side: a trained model's prediction for --audio and/or "
            "motion files (CSV, OpenFace CSV, BVH), resampled to --frame-rate. MP4 carries the "
            "speech as its soundtrack; GIF is silent."
        ),
    )
    render.add_argument("-o", "--output", required=True, metavar="FILE", help=".mp4 or .gif")
    render.add_argument("--audio", metavar="WAV", help="the speech (soundtrack; --model's input)")
    render.add_argument(
        "--model", action="append", default=[], metavar="FILE", help="model file (repeatable)"
    )
    render.add_argument(
        "--motion", action="append", default=[], metavar="FILE", help="pose file (repeatable)"
    )
    render.add_argument(
        "--title", action="append", metavar="TEXT", help="panel titles, models first"
    )
    _add_clip_options(render)
    _add_quiet_option(render)
    _add_overwrite_option(render)
    _add_trust_pickle_option(render)
    render.set_defaults(func=commands_.render)

    kit = commands.add_parser(
        "rating-kit",
        help="write a blind rating test (clips, a web page, a hidden key)",
        description=(
            "Render every sentence for every system as a blind clip and write OUT/rating/ "
            "(index.html and clips/, for raters) and OUT/key.csv (keep it back)."
        ),
    )
    kit.add_argument("audio", nargs="+", metavar="WAV", help="the sentences' speech")
    kit.add_argument(
        "--system",
        action="append",
        required=True,
        metavar="NAME=PATH",
        help="a system: a model file, or a folder of <sentence>.csv/.bvh motion files "
        "(e.g. the recorded motion); repeatable",
    )
    kit.add_argument("-o", "--output", required=True, metavar="DIR", help="kit folder")
    kit.add_argument("--pairs", action="store_true", help="add A/B preference questions")
    kit.add_argument(
        "--anchor",
        choices=("still",),
        default=None,
        help="add a low anchor: a still head, rated like the systems (a hidden reference "
        "is the recorded motion given as a --system)",
    )
    kit.add_argument(
        "--repeats",
        type=int,
        default=0,
        metavar="N",
        help="attention checks: N clips shown twice; rating-results reports whether each "
        "rater scored them alike",
    )
    _add_clip_options(kit)
    kit.add_argument("--random-state", type=int, default=0, metavar="N")
    _add_overwrite_option(kit)
    _add_trust_pickle_option(kit)
    _add_quiet_option(kit)
    kit.set_defaults(func=commands_.rating_kit)

    results = commands.add_parser(
        "rating-results",
        help="mean opinion scores and preferences from a rating test's answers",
    )
    results.add_argument("key", help="the kit's key.csv")
    results.add_argument("answers", nargs="+", help="answers files downloaded by raters")
    results.add_argument(
        "--exclude-failing",
        action="store_true",
        help="leave out the raters who failed an attention check",
    )
    results.set_defaults(func=commands_.rating_results)


def main(argv=None):
    """Run the ``headmotion`` command.

    Parameters
    ----------
    argv : list of str, default=None
        Arguments without the program name; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        Exit status: 0 on success, 1 on an error reported to the user.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return args.func(args)
    except (CommandError, ValueError, OSError, ImportError) as err:
        # Every error the package raises for bad input names the problem: one line.
        print(f"headmotion: error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
