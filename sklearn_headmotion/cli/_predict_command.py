"""``headmotion predict``: head motion for speech files, into a folder or one file."""

import math
import os
from pathlib import Path

from .._files import OutputFolder, check_output_file
from .._progress import one_step
from ..features._audio_formats import AUDIO_FORMATS
from . import _options as options
from ._common import (
    CommandError,
    check_audio_files,
    check_frame_rate,
    check_model_first,
    load_system,
)


def add_command(commands):
    """Add ``predict`` to the sub-command parsers."""
    predict_parser = commands.add_parser(
        "predict",
        help="predict head motion for speech files",
        description=(
            "Predict head motion for each audio file. A .skops model file is loaded "
            "securely (only the types the package's model files contain are built); any "
            "other model file is a pickle, which runs code when loaded: it is read only "
            "with --trust-pickle."
        ),
    )
    predict_parser.add_argument(
        "model",
        help=options.MODEL_HELP,
    )
    predict_parser.add_argument("audio", nargs="+", help=f"speech files: {AUDIO_FORMATS}")
    predict_parser.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="DIR|FILE",
        help="output folder, or for one recording a file whose extension (.csv, .bvh, "
        ".glb, .pkl; .npy and .mat with --format) sets the format",
    )
    options.add_pose_format_options(predict_parser)
    predict_parser.add_argument(
        "--frame-rate",
        type=float,
        default=25.0,
        help="frame rate of the output (default: %(default)s)",
    )
    options.add_seed_option(predict_parser)
    predict_parser.add_argument(
        "--center",
        choices=("utterance",),
        default=None,
        help="subtract each prediction's mean pose (as load_corpus's center='utterance')",
    )
    predict_parser.add_argument(
        "--motion-scale",
        type=float,
        default=None,
        metavar="X",
        help="scale the motion (1: the training motion's amplitude and speed; 0: still); "
        "for systems with that setting (natural)",
    )
    options.add_overwrite_option(predict_parser)
    options.add_trust_pickle_option(predict_parser)
    options.add_quiet_option(predict_parser)
    predict_parser.set_defaults(func=predict)


def _predict_outputs(args):
    """``{output file: recording}``, the format, and whether -o names one file."""
    from ..datasets._pose_formats import FILE_SUFFIXES, pose_format_of

    to_file = Path(args.output).suffix.lower() in FILE_SUFFIXES
    if to_file and not os.path.isdir(args.output):
        try:
            chosen = pose_format_of(args.output, args.format, for_writing=True)
        except ValueError as err:
            raise CommandError(str(err)) from None
        if len(args.audio) != 1:
            raise CommandError(
                f"-o {args.output} names one file but {len(args.audio)} recordings were "
                "given; give a folder"
            )
        return {args.output: args.audio[0]}, chosen.name, True
    if os.path.exists(args.output) and not os.path.isdir(args.output):
        raise CommandError(f"-o names a file, not a folder: {args.output}")
    try:
        chosen = pose_format_of("x", args.format or "csv", for_writing=True)
    except ValueError as err:
        raise CommandError(str(err)) from None
    outputs = {}
    for path in args.audio:
        out = os.path.join(args.output, Path(path).stem + chosen.suffix)
        if out in outputs:
            raise CommandError(
                f"{outputs[out]} and {path} would both be written as {out}; predict them "
                "into different folders"
            )
        outputs[out] = path
    return outputs, chosen.name, False


def predict(args):
    from .. import datasets

    check_frame_rate(args.frame_rate)
    scale = args.motion_scale
    if scale is not None and not (math.isfinite(scale) and scale >= 0):
        raise CommandError(f"--motion-scale must be a non-negative number, got {scale}")
    check_model_first("predict", args.model, args.audio)
    check_audio_files(args.audio)
    outputs, output_format, to_file = _predict_outputs(args)
    inputs = [*args.audio, args.model, *([args.template] if args.template else [])]
    folder = None
    if to_file:
        check_output_file(args.output, inputs, overwrite=args.overwrite)
    else:
        folder = OutputFolder(args.output, overwrite=args.overwrite, inputs=inputs)
        folder.check([os.path.basename(out) for out in outputs])
    system = load_system(args.model, args.trust_pickle)
    if args.motion_scale is not None:
        system.set_motion_scale(args.motion_scale)
    for out, path in outputs.items():
        with one_step(f"predicting {path}", enabled=not args.quiet):
            head = _predicted(system, path, args)
        target = out if folder is None else folder.claim(os.path.basename(out))
        overwrite = args.overwrite or folder is not None
        datasets.write_pose(
            target, head, args.frame_rate, output_format, template=args.template,
            overwrite=overwrite,
        )  # fmt: skip
        print(f"wrote {out}")
    return 0


def _predicted(system, path, args):
    """One recording's motion as ``predict``'s options ask: a take, centred or not."""
    head = system.take(path, random_state=args.seed, frame_rate=args.frame_rate)
    if args.center == "utterance":
        head = head - head.mean(axis=0)
    return head
