"""``headmotion render``: head motion as an animated head with its speech (MP4 or GIF)."""

import os
import sys
from pathlib import Path

import numpy as np

from .._files import check_output_file, raise_if_unreadable
from .._progress import one_step
from ..features._audio_formats import AUDIO_FORMATS
from . import _options as options
from ._common import (
    CommandError,
    centred,
    check_durations,
    check_frame_rate,
    load_system,
    read_motion_file,
)

__all__ = ["add_command", "render"]


def add_command(commands):
    """Add ``render`` to the sub-command parsers."""
    _add_render(commands)


def _add_render(commands):
    render_parser = commands.add_parser(
        "render",
        help="render head motion as an animated head with its speech (MP4 or GIF)",
        description=(
            "Render tracks side by side: a trained model's prediction for --audio and/or "
            "motion files (CSV, OpenFace CSV, BVH), resampled to --frame-rate. MP4 carries the "
            "speech as its soundtrack; GIF is silent."
        ),
    )
    render_parser.add_argument(
        "-o", "--output", required=True, metavar="FILE", help=".mp4 or .gif"
    )
    render_parser.add_argument(
        "--audio",
        metavar="FILE",
        help="the speech (soundtrack; --model's input): " + AUDIO_FORMATS,
    )
    render_parser.add_argument(
        "--model",
        action="append",
        default=[],
        metavar="MODEL",
        help=options.MODEL_HELP + "; repeatable",
    )
    render_parser.add_argument(
        "--motion", action="append", default=[], metavar="FILE", help="pose file (repeatable)"
    )
    render_parser.add_argument(
        "--title", action="append", metavar="TEXT", help="panel titles, models first"
    )
    options.add_seed_option(render_parser)
    options.add_rendering_options(render_parser)
    render_parser.set_defaults(func=render)


def render(args):
    from ..visualization import render_head_motion

    check_frame_rate(args.frame_rate)
    if args.pose_rate is not None:
        check_frame_rate(args.pose_rate, "--pose-rate")
    if not args.model and not args.motion:
        raise CommandError("give at least one --model or --motion to render")
    if args.model and not args.audio:
        raise CommandError("--model predicts from speech: give --audio too")
    if args.audio:
        raise_if_unreadable(args.audio, "audio file")
    if args.audio and not os.path.isfile(args.audio):
        raise CommandError(f"audio file not found: {args.audio}")
    sources = [*(("model", m) for m in args.model), *(("motion", m) for m in args.motion)]
    titles = args.title or [Path(path).stem for _, path in sources]
    if len(titles) != len(sources):
        raise CommandError(f"{len(titles)} --title for {len(sources)} tracks")
    inputs = [p for _, p in sources] + ([args.audio] if args.audio else [])
    check_output_file(args.output, inputs, overwrite=args.overwrite)
    given = {
        title: read_motion_file(path, args.frame_rate, args.pose_rate)
        for title, (kind, path) in zip(titles, sources)
        if kind == "motion"
    }
    tracks = {}
    for title, (kind, path) in zip(titles, sources):
        if kind == "model":
            tracks[title] = _model_take(load_system(path, args.trust_pickle), title, given, args)
        else:
            tracks[title] = given[title]
    tracks = centred(check_durations(tracks, args.frame_rate), args.keep_offsets)
    with one_step(f"rendering {len(tracks)} track(s)", enabled=not args.quiet):
        n = render_head_motion(
            tracks,
            args.output,
            args.frame_rate,
            audio=args.audio,
            size=args.size,
            overwrite=args.overwrite,
        )
    print(f"wrote {args.output} ({n} frames at {args.frame_rate} frames/s)")
    return 0


def _model_take(system, title, given, args):
    """The model's take for ``--audio``; if a given motion is that very take (the output
    of ``predict`` with the same seed), the next seed's, so that two takes are shown."""
    seed = options.DEFAULT_SEED if args.seed is None else args.seed
    take = system.take(args.audio, random_state=seed, frame_rate=args.frame_rate)
    for name, motion in given.items():
        n = min(len(motion), len(take))
        if system.draws_takes and np.allclose(motion[:n], take[:n], atol=1e-3):
            print(
                f"{name} is {title}'s take of seed {seed}: drawing seed {seed + 1} beside it",
                file=sys.stderr,
            )
            return system.take(args.audio, random_state=seed + 1, frame_rate=args.frame_rate)
    return take
