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
        ".glb) sets the format",
    )
    predict_parser.add_argument(
        "--format",
        choices=("csv", "bvh", "glb", "livelink"),
        default=None,
        help="csv (time and angles), bvh (a small skeleton), glb (glTF 2.0 with an "
        "animated Head node, for Blender and three.js) or livelink (Unreal's Live Link "
        "Face CSV); default: the file's extension, else csv",
    )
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


#: The writers of ``predict``'s formats, and the extension of each.
_PREDICT_FORMATS = {
    "csv": ("write_head_csv", ".csv"),
    "bvh": ("write_bvh", ".bvh"),
    "glb": ("write_gltf", ".glb"),
    "livelink": ("write_live_link_csv", ".csv"),
}


def _predict_outputs(args):
    """``{output file: recording}``, the format, and whether -o names one file."""
    suffix = Path(args.output).suffix.lower()
    to_file = suffix in {".csv", ".bvh", ".glb"} and not os.path.isdir(args.output)
    if to_file:
        output_format = args.format or suffix[1:]
        if _PREDICT_FORMATS[output_format][1] != suffix:
            raise CommandError(f"--format {output_format} does not write {suffix} files")
        if len(args.audio) != 1:
            raise CommandError(
                f"-o {args.output} names one file but {len(args.audio)} recordings were "
                "given; give a folder"
            )
        return {args.output: args.audio[0]}, output_format, True
    if os.path.exists(args.output) and not os.path.isdir(args.output):
        raise CommandError(f"-o names a file, not a folder: {args.output}")
    output_format = args.format or "csv"
    outputs = {}
    for path in args.audio:
        out = os.path.join(args.output, Path(path).stem + _PREDICT_FORMATS[output_format][1])
        if out in outputs:
            raise CommandError(
                f"{outputs[out]} and {path} would both be written as {out}; predict them "
                "into different folders"
            )
        outputs[out] = path
    return outputs, output_format, False


def predict(args):
    from .. import datasets

    check_frame_rate(args.frame_rate)
    scale = args.motion_scale
    if scale is not None and not (math.isfinite(scale) and scale >= 0):
        raise CommandError(f"--motion-scale must be a non-negative number, got {scale}")
    check_model_first("predict", args.model, args.audio)
    check_audio_files(args.audio)
    outputs, output_format, to_file = _predict_outputs(args)
    inputs = [*args.audio, args.model]
    folder = None
    if to_file:
        check_output_file(args.output, inputs, overwrite=args.overwrite)
    else:
        folder = OutputFolder(args.output, overwrite=args.overwrite, inputs=inputs)
        folder.check([os.path.basename(out) for out in outputs])
    system = load_system(args.model, args.trust_pickle)
    if args.motion_scale is not None:
        system.set_motion_scale(args.motion_scale)
    write = getattr(datasets, _PREDICT_FORMATS[output_format][0])
    for out, path in outputs.items():
        with one_step(f"predicting {path}", enabled=not args.quiet):
            head = _predicted(system, path, args)
        if folder is None:
            write(out, head, args.frame_rate, overwrite=args.overwrite)
        else:
            write(folder.claim(os.path.basename(out)), head, args.frame_rate, overwrite=True)
        print(f"wrote {out}")
    return 0


def _predicted(system, path, args):
    """One recording's motion as ``predict``'s options ask: a take, centred or not."""
    head = system.take(path, random_state=args.seed, frame_rate=args.frame_rate)
    if args.center == "utterance":
        head = head - head.mean(axis=0)
    return head
