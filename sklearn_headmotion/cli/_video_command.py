"""``headmotion extract``: a corpus folder from talking videos (the ``video`` extra)."""

import sys
from pathlib import Path

from . import _options as options
from ._common import CommandError


def add_command(commands):
    """Add ``extract`` to the sub-command parsers."""
    extract_parser = commands.add_parser(
        "extract",
        help="turn talking videos into a corpus folder (needs the 'video' extra)",
        description=(
            "Track the head (MediaPipe face mesh and a rigid fit of its canonical face) "
            "and take the speech of each video; write <id>.wav and <id>.csv per utterance "
            "and speakers.csv, ready for 'headmotion compare --corpus DIR'."
        ),
    )
    extract_parser.add_argument(
        "videos", nargs="+", metavar="VIDEO", help="video files with speech"
    )
    extract_parser.add_argument(
        "-o", "--output", required=True, metavar="DIR", help="output folder"
    )
    extract_parser.add_argument(
        "--split-at-pauses",
        action="store_true",
        help="cut recordings into utterances of 2-10 s at silences, skipping stretches "
        "without a face",
    )
    extract_parser.add_argument(
        "--no-audio",
        action="store_true",
        help="write the head pose only (<id>.csv), for videos without a sound track",
    )
    extract_parser.add_argument(
        "--max-gap",
        type=float,
        default=0.2,
        metavar="SECONDS",
        help="longest stretch without a face to interpolate (default: %(default)s)",
    )
    extract_parser.add_argument(
        "--landmarker-model",
        metavar="FILE",
        help="a MediaPipe face_landmarker.task model to track with the Tasks API",
    )
    options.add_overwrite_option(extract_parser)
    options.add_quiet_option(extract_parser)
    extract_parser.set_defaults(func=extract)


def _progress_bar(video, done, total):
    """One line on stderr, redrawn in place on a terminal, every 10% otherwise."""
    if total <= 0:
        return
    step = max(1, total // 10)
    if not sys.stderr.isatty() and done % step and done != total:
        return
    width = 30
    filled = width * min(done, total) // total
    end = "\n" if done >= total or not sys.stderr.isatty() else ""
    bar = "#" * filled + "-" * (width - filled)
    print(f"\r{Path(video).name}: [{bar}] {done}/{total} frames", end=end, file=sys.stderr)


def extract(args):
    from ..datasets import extract_corpus

    if args.no_audio and args.split_at_pauses:
        raise CommandError("--split-at-pauses finds the pauses in the speech: not with --no-audio")
    reports = extract_corpus(
        args.videos,
        args.output,
        split_at_pauses=args.split_at_pauses,
        max_gap=args.max_gap,
        landmarker_model=args.landmarker_model,
        progress=None if args.quiet else _progress_bar,
        with_audio=not args.no_audio,
        overwrite=args.overwrite,
    )
    for report in reports:
        lost = report.n_lost / report.n_frames
        print(
            f"{report.video}: {len(report.utterance_ids)} utterance(s), "
            f"{report.n_used}/{report.n_frames} frames written; {report.n_lost} frames "
            f"({lost:.1%}) without a usable face, {report.n_unusable} of them in gaps "
            f"longer than --max-gap"
        )
    if args.no_audio:
        print(f"head pose written to {args.output} (no speech: add <id>.wav files for a corpus)")
    else:
        print(f"corpus written to {args.output} (read it with load_corpus or --corpus)")
    return 0
