"""``headmotion convert``: a pose file of one format into another's."""

import math

from .._files import check_output_file
from . import _options as options
from ._common import CommandError


def add_command(commands):
    """Add ``convert`` to the sub-command parsers."""
    convert_parser = commands.add_parser(
        "convert",
        help="turn a pose file into another format (a talking-head generator's, CSV, BVH)",
        description=(
            "Read head motion from any pose file the package reads (its CSV, OpenFace CSV, "
            "BVH, a LivePortrait template, AniTalker's or AniPortrait's .npy, StyleTalk's, "
            "DreamTalk's or SadTalker's .mat, or a video through the tracker) and write it "
            "in any format it writes. The input's format comes from its extension and, "
            ".npy and .mat, from its content; generators' files, which store no frame rate, "
            "are read at the generator's rate unless --frame-rate says otherwise."
        ),
    )
    convert_parser.add_argument("input", metavar="IN", help="the pose file (or video) to read")
    convert_parser.add_argument(
        "-o", "--output", required=True, metavar="OUT", help="the file to write"
    )
    options.add_pose_format_options(convert_parser)
    convert_parser.add_argument(
        "--from-format",
        default=None,
        metavar="F",
        help="the input's format, where its extension and content do not tell it",
    )
    convert_parser.add_argument(
        "--frame-rate",
        type=float,
        default=None,
        metavar="R",
        help="the input's frame rate, overriding what it stores or its generator's rate",
    )
    options.add_overwrite_option(convert_parser)
    convert_parser.set_defaults(func=convert)


def convert(args):
    from ..datasets import read_pose, write_pose
    from ..datasets._pose_formats import pose_format_of

    rate = args.frame_rate
    if rate is not None and not (math.isfinite(rate) and rate > 0):
        raise CommandError(f"--frame-rate must be a positive number, got {rate}")
    try:
        pose_format_of(args.output, args.format, for_writing=True)
    except ValueError as err:
        raise CommandError(str(err)) from None
    inputs = [args.input, *([args.template] if args.template else [])]
    check_output_file(args.output, inputs, overwrite=args.overwrite)
    pose = read_pose(args.input, args.from_format, frame_rate=rate)
    write_pose(
        args.output,
        pose.angles,
        pose.frame_rate,
        args.format,
        template=args.template,
        overwrite=args.overwrite,
    )
    read = f"{len(pose.angles)} frames of {pose.format} at {pose.frame_rate:g}/s"
    print(f"wrote {args.output} ({read})")
    return 0
