"""``headmotion score``: other systems' outputs scored, with or without a truth.

A thin layer over :func:`sklearn_headmotion.comparison.score_systems`: the flags are
checked and the corpora read here, the scoring is the library's, and what it returns
is printed and written (:func:`~sklearn_headmotion.comparison.write_scores`).
"""

import sys

from .._files import raise_if_unreadable
from . import _options as options
from ._common import (
    CommandError,
    cache_folder,
    corpus_of,
    corpus_options,
    evaluation_of,
    prediction_folders,
    print_comparison,
    report_cache,
)

__all__ = ["add_command", "score"]


def add_command(commands):
    """Add ``score`` to the sub-command parsers."""
    parser = commands.add_parser(
        "score",
        help="score other systems' predictions or videos, with or without a truth",
        description=(
            "With --truth: score prediction files (one per utterance, named by its id: "
            ".csv as 'headmotion predict' writes, OpenFace CSV or .bvh; any frame rate) "
            "against a corpus with every figure of 'compare': speed synchrony, synchrony "
            "above chance, naturalness, rhythm, the paper's MSE/CCA, intervals and paired "
            "differences from the references (the mean pose, smooth random motion, the "
            "energy-timed rule: statistics of each fold's training utterances). Without "
            "--truth: score each system on its own speech (a generator's videos, tracked "
            "as 'extract' tracks them, with their sound track; or pose files with <id>.wav "
            "beside them) with truth-free figures: speech coupling above chance, "
            "amplitude, rhythm, stillness and the distances to a reference population of "
            "real people, with intervals over clips and paired differences between "
            "systems on the same speech."
        ),
    )
    parser.add_argument(
        "--truth",
        metavar="DIR",
        help="the corpus folder (see load_corpus); without it, truth-free figures only",
    )
    parser.add_argument(
        "--predictions",
        action="append",
        default=[],
        required=True,
        metavar="NAME=DIR",
        help="a system's output: DIR holds one file per utterance, named by its id: "
        "pose files (<id>.csv, OpenFace CSV, <id>.bvh) or videos (<id>.mp4, .mov, .webm, "
        ".mkv, .avi, .gif; the video extra; tracked once, then read from --cache); "
        "repeat for several systems",
    )
    _add_truth_free_options(parser)
    parser.add_argument(
        "-o",
        "--out",
        "--output",
        dest="out",
        metavar="DIR",
        default="headmotion_scores",
        help="output folder (default: %(default)s)",
    )
    options.add_evaluation_options(parser)
    options.add_jobs_option(
        parser, "worker processes, -1 for every core, -2 all but one (default: one)"
    )
    parser.add_argument(
        "--random-state", type=int, default=0, metavar="N", help="seed (default: %(default)s)"
    )
    options.add_corpus_options(parser)
    options.add_overwrite_option(parser)
    options.add_quiet_option(parser)
    parser.set_defaults(func=score)


def _add_truth_free_options(parser):
    """The options of scoring without a truth, and of tracking the videos."""
    parser.add_argument(
        "--reference",
        metavar="DIR",
        help="without --truth: a corpus of real people (pose files and <id>.wav; "
        "speakers.csv names their speakers, each counted once) to compare with, instead "
        "of the package's (the real development recordings)",
    )
    parser.add_argument(
        "--no-tracker-rows",
        dest="tracker_rows",
        action="store_false",
        help="without --truth: leave out the '<name> as tracked' rows, which score pose "
        "files (and the built-in rows) as the video tracker would have measured them",
    )
    parser.add_argument(
        "--builtin",
        action="store_true",
        help="without --truth: add the built-in models (natural, energy-timed) predicting "
        "from the same speech",
    )
    parser.add_argument(
        "--crop",
        metavar="X:Y:W:H",
        type=options.crop_option,
        help="track only this panel of every video (pixels: left, top, width, height)",
    )
    parser.add_argument(
        "--largest-face",
        action="store_true",
        help="track the largest face where a video shows several",
    )


def _checked_output(args, folders):
    """The output folder refused before any work if the report cannot go there."""
    from .._files import OutputFolder
    from ..comparison import check_report_folder
    from ..comparison._report import TRUTH_FREE_FILES, truth_free_files

    if args.truth is None:
        inputs = [*folders.values(), *([args.reference] if args.reference else [])]
        OutputFolder(args.out, overwrite=args.overwrite, inputs=inputs).check(TRUTH_FREE_FILES)
        return inputs
    inputs = [args.truth, *folders.values()]
    folder = check_report_folder(args.out, overwrite=args.overwrite, inputs=inputs)
    folder.check(truth_free_files(beside_a_truth=True))
    return inputs


def _reference(args):
    """``--reference``: a corpus of real people at the reference population's rate."""
    from ..datasets import load_corpus
    from ..metrics import reference_population

    if not args.reference:
        return None
    rate = float(reference_population().frame_rate)
    options_ = {**corpus_options(args), "frame_rate": rate, "center": "utterance"}
    corpus = load_corpus(args.reference, **options_)
    corpus.source = f"the corpus {args.reference}"
    return corpus


def _check_truth_flags(args, folders):
    """With ``--truth``: no flag of the truth-free scoring, every folder readable."""
    for flag, given in (("--reference", args.reference), ("--builtin", args.builtin)):
        if given:
            raise CommandError(
                f"{flag} is for scoring without --truth (on each clip's own speech)"
            )
    for folder in folders.values():
        raise_if_unreadable(folder, "predictions folder", folder=True)


def _truth(args):
    """``--truth``: the corpus the predictions are of, read with the corpus options."""
    args.corpus = args.truth
    return corpus_of(args)


def score(args):
    """Score every ``--predictions`` folder; print the tables, write the report."""
    from ..comparison import score_systems, write_scores
    from ..comparison._tables import format_truth_free

    folders = prediction_folders(args.predictions)
    evaluation = evaluation_of(args) if args.truth else "auto"
    if args.truth:
        _check_truth_flags(args, folders)
    inputs = _checked_output(args, folders)
    truth = _truth(args) if args.truth else None
    cache = cache_folder(args)
    result = score_systems(
        folders,
        builtin=args.builtin,
        tracker_rows=args.tracker_rows and not args.truth,
        reference=_reference(args),
        truth=truth,
        center=args.center,
        evaluation="split" if evaluation == "split" else "cross-validation",
        folds=args.folds,
        cache=cache,
        crop=args.crop,
        largest_face=args.largest_face,
        n_jobs=args.n_jobs,
        random_state=args.random_state,
        verbose=0 if args.quiet else 1,
    )
    if result.against_truth is not None:
        report_cache(result.against_truth.cache, args.quiet)
        print_comparison(result.against_truth)
        print("\nWithout the truth, on each utterance's own speech:\n")
    print(format_truth_free(result))
    if result.n_tracked or result.n_from_cache:
        print(
            f"\nvideos: {result.n_tracked} tracked, {result.n_from_cache} read from the "
            f"cache ({cache})",
            file=sys.stderr,
        )
    for path in write_scores(result, args.out, overwrite=args.overwrite, inputs=inputs):
        print(f"wrote {path}")
    return 0
