"""``headmotion compare``, ``score``, ``train`` and ``adapt``: the commands that read a corpus."""

import argparse
import math
import os

from .._files import check_output_file, raise_if_unreadable
from .._progress import one_step
from ..systems._names import SYSTEMS, describe_systems
from . import _options as options
from ._common import (
    CommandError,
    cache_folder,
    check_corpus_folder,
    cluster,
    corpus_files,
    corpus_of,
    load_system,
    prediction_folders,
    report_cache,
)


def add_commands(commands):
    """Add ``compare``, ``score``, ``train`` and ``adapt`` to the sub-command parsers."""
    compare_parser = commands.add_parser(
        "compare",
        help="reproduce the paper's comparison of systems",
        description=(
            "Train and score trajectory HMMs (graf4, fine6, kmeans8; recognized and true "
            "classes), the BP network, the speech-timed avatar system, the built-in model "
            "(as shipped and adapted) and the baselines; write report.md, results.csv, "
            "results.json, utterances.csv and figures. The embedded corpus uses the "
            "paper's split (133/30); a --corpus is cross-validated: folds of whole "
            "speakers with 3 or more speakers, of contiguous utterances otherwise, every "
            "utterance scored once; the figures are the same for any --n-jobs."
        ),
    )
    compare_parser.add_argument(
        "--corpus",
        metavar="DIR",
        help="corpus folder (see load_corpus); default: the synthetic corpus",
    )
    compare_parser.add_argument(
        "--quick",
        action="store_true",
        help="a small corpus and few iterations: a check in seconds, not the paper's figures",
    )
    compare_parser.add_argument(
        "-o",
        "--out",
        "--output",
        dest="out",
        metavar="DIR",
        default="headmotion_results",
        help="output folder (default: %(default)s)",
    )
    options.add_jobs_option(
        compare_parser,
        "worker processes, -1 for every core, -2 all but one (default: one); the figures "
        "are the same for any number",
    )
    compare_parser.add_argument(
        "--random-state", type=int, default=0, metavar="N", help="seed (default: %(default)s)"
    )
    add_evaluation_options(compare_parser)
    add_predictions_option(compare_parser, required=False)
    options.add_scheduler_option(compare_parser)
    options.add_corpus_options(compare_parser)
    options.add_overwrite_option(compare_parser)
    options.add_quiet_option(compare_parser)
    compare_parser.set_defaults(func=compare)

    score_parser = commands.add_parser(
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
    score_parser.add_argument(
        "--truth",
        metavar="DIR",
        help="the corpus folder (see load_corpus); without it, truth-free figures only",
    )
    score_parser.add_argument(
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
    score_parser.add_argument(
        "--reference",
        metavar="DIR",
        help="without --truth: a corpus of real people (pose files and <id>.wav) to "
        "compare with, instead of the package's (the real development clips)",
    )
    score_parser.add_argument(
        "--builtin",
        action="store_true",
        help="without --truth: add the built-in models (natural, energy-timed) predicting "
        "from the same speech",
    )
    score_parser.add_argument(
        "--crop",
        metavar="X:Y:W:H",
        type=_crop,
        help="track only this panel of every video (pixels: left, top, width, height)",
    )
    score_parser.add_argument(
        "--largest-face",
        action="store_true",
        help="track the largest face where a video shows several",
    )
    score_parser.add_argument(
        "-o",
        "--out",
        "--output",
        dest="out",
        metavar="DIR",
        default="headmotion_scores",
        help="output folder (default: %(default)s)",
    )
    add_evaluation_options(score_parser)
    options.add_jobs_option(
        score_parser, "worker processes, -1 for every core, -2 all but one (default: one)"
    )
    score_parser.add_argument(
        "--random-state", type=int, default=0, metavar="N", help="seed (default: %(default)s)"
    )
    options.add_corpus_options(score_parser)
    options.add_overwrite_option(score_parser)
    options.add_quiet_option(score_parser)
    score_parser.set_defaults(func=score)

    train_parser = commands.add_parser(
        "train",
        help="train a model and save it",
        description=(
            "Train one named system on a corpus folder (or the synthetic corpus) and save "
            "it as a model file that predict, stream, render and rating-kit read. A .skops "
            "file loads safely anywhere; any other name is a pickle, written only with "
            "--trust-pickle. Features are cached (--cache), so a second training on the "
            "same corpus does not compute them again."
        ),
    )
    train_parser.add_argument(
        "--corpus", metavar="DIR", help="corpus folder; default: the synthetic corpus"
    )
    train_parser.add_argument(
        "--model",
        choices=list(SYSTEMS),
        required=True,
        help="named system: " + "; ".join(describe_systems()),
    )
    train_parser.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="FILE",
        help=(
            "model file to write: NAME.skops, a file others can load safely (needs "
            "the 'secure' extra); another name writes a joblib pickle, with --trust-pickle"
        ),
    )
    options.add_jobs_option(
        train_parser, "parallel jobs, -1 for every core, -2 all but one (default: one)"
    )
    train_parser.add_argument("--random-state", type=int, default=0, metavar="N")
    options.add_write_pickle_option(train_parser)
    options.add_scheduler_option(train_parser)
    options.add_corpus_options(train_parser)
    options.add_overwrite_option(train_parser)
    options.add_quiet_option(train_parser)
    train_parser.set_defaults(func=train)

    adapt_parser = commands.add_parser(
        "adapt",
        help="adapt a model to one speaker from a corpus of their speech and head pose",
        description=(
            "Move a trained model (a file or a built-in model) towards the speaker of "
            "--corpus: every fitted quantity is shrunk from the model's towards the "
            "speaker's own fit, the more the longer the corpus (20-60 s adapt well; under "
            "5 s of speech is refused). Systems that adapt: natural."
        ),
    )
    adapt_parser.add_argument("model", help=options.MODEL_HELP)
    adapt_parser.add_argument(
        "--corpus", metavar="DIR", required=True, help="the speaker's corpus folder"
    )
    adapt_parser.add_argument(
        "-o", "--output", required=True, metavar="FILE", help="model file to write (.skops)"
    )
    adapt_parser.add_argument(
        "--prior-seconds",
        type=float,
        default=30.0,
        metavar="S",
        help="the model's weight, in seconds of the speaker's data (default: %(default)s)",
    )
    adapt_parser.add_argument("--random-state", type=int, default=0, metavar="N")
    options.add_corpus_options(adapt_parser)
    options.add_overwrite_option(adapt_parser)
    adapt_parser.add_argument(
        "--trust-pickle",
        action="store_true",
        help="read a model that is a pickle, and write one when -o does not end in "
        ".skops (pickles run code as they load: only files you made yourself)",
    )
    options.add_quiet_option(adapt_parser)
    adapt_parser.set_defaults(func=adapt)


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


def _crop(value):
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


def _read_predictions(args, corpus, folders):
    from ..comparison import read_predictions

    return {
        name: read_predictions(
            folder,
            corpus,
            center=args.center,
            name=name,
            cache=cache_folder(args),
            crop=getattr(args, "crop", None),
            largest_face=getattr(args, "largest_face", False),
        )
        for name, folder in folders.items()
    }


def _evaluation(args):
    if args.split and args.folds is not None:
        raise CommandError("--split and --folds exclude each other: one split has no folds")
    return "split" if args.split else "auto"


def _report(result, args):
    from ..comparison import format_table, write_report

    print(format_table(result))
    print(
        f"\n{result.settings['evaluation_description']}; intervals over "
        f"{result.settings['n_interval_units']} {result.settings['intervals_over']}."
    )
    print(f"CCA chance level (unrelated test pairs): {result.cca_chance:.4f}")
    for path in write_report(result, args.out, overwrite=args.overwrite):
        print(f"wrote {path}")
    return 0


def compare(args):
    from ..comparison import check_report_folder, run_comparison

    if args.corpus:
        check_corpus_folder(args.corpus)
    evaluation = _evaluation(args)
    folders = prediction_folders(args.predictions)
    if folders and not args.corpus:
        raise CommandError("--predictions needs --corpus: the predictions of its utterances")
    inputs = [args.corpus, *folders.values()] if args.corpus else []
    check_report_folder(args.out, overwrite=args.overwrite, inputs=inputs)
    # The synthetic corpus is made in memory each time: its features are not kept.
    cache = cache_folder(args) if args.corpus else None
    corpus = corpus_of(args) if args.corpus else None
    predictions = _read_predictions(args, corpus, folders) if folders else None
    with cluster(args.scheduler, args.scheduler_timeout):
        result = run_comparison(
            corpus,
            predictions=predictions,
            evaluation=evaluation,
            folds=args.folds,
            quick=args.quick,
            cache=cache,
            n_jobs=args.n_jobs,
            random_state=args.random_state,
            verbose=0 if args.quiet else 1,
        )
    if cache is not None:
        report_cache(result.cache, args.quiet)
    return _report(result, args)


def score(args):
    from ..comparison import check_report_folder, score_predictions
    from ..comparison._truth_free_report import truth_free_files

    if args.truth is None:
        from ._truth_free import score_without_truth

        return score_without_truth(args)
    without = (("--reference", args.reference), ("--builtin", args.builtin))
    for flag, given in without:
        if given:
            raise CommandError(
                f"{flag} is for scoring without --truth (on each clip's own speech)"
            )
    args.corpus = args.truth
    evaluation = _evaluation(args)
    folders = prediction_folders(args.predictions)
    folder = check_report_folder(
        args.out, overwrite=args.overwrite, inputs=[args.truth, *folders.values()]
    )
    folder.check(truth_free_files(beside_a_truth=True))
    for folder in folders.values():
        raise_if_unreadable(folder, "predictions folder", folder=True)
    cache = cache_folder(args)
    corpus = corpus_of(args)
    predictions = _read_predictions(args, corpus, folders)
    result = score_predictions(
        corpus,
        predictions,
        evaluation="split" if evaluation == "split" else "cross-validation",
        folds=args.folds,
        cache=cache,
        n_jobs=args.n_jobs,
        random_state=args.random_state,
        verbose=0 if args.quiet else 1,
    )
    report_cache(result.cache, args.quiet)
    status = _report(result, args)
    from ._truth_free import truth_free_beside_the_truth

    truth_free_beside_the_truth(args, corpus, predictions, folders)
    return status


def check_model_output(path, trust_pickle):
    """A model file to write: ``.skops``, or a pickle only with ``--trust-pickle``."""
    if str(path).endswith(".skops") or trust_pickle:
        return
    stem, suffix = os.path.splitext(str(path))
    raise CommandError(
        f"{path}: model files are written as .skops, which load safely anywhere; a "
        f"{suffix or 'file without .skops'} would be a pickle, which runs code when it is "
        f"loaded. Name it {stem}.skops, or pass --trust-pickle to write a pickle."
    )


def train(args):
    from ..datasets import make_talking_head_corpus
    from ..systems import train_system

    inputs = corpus_files(args) if args.corpus else ()
    check_output_file(args.output, inputs, overwrite=args.overwrite)
    check_model_output(args.output, args.trust_pickle)
    cache = cache_folder(args) if args.corpus else None
    corpus = corpus_of(args) if args.corpus else make_talking_head_corpus(random_state=0)
    message = f"training {args.model} on {len(corpus.audio)} utterances"
    with (
        cluster(args.scheduler, args.scheduler_timeout),
        one_step(message, enabled=not args.quiet),
    ):
        system = train_system(
            args.model, corpus, random_state=args.random_state, n_jobs=args.n_jobs, cache=cache
        )
    if cache is not None:
        report_cache(system.cache_summary, args.quiet)
    print(f"wrote {system.save(args.output, overwrite=args.overwrite)}")
    return 0


def adapt(args):
    prior = args.prior_seconds
    if not (math.isfinite(prior) and prior >= 0):
        raise CommandError(f"--prior-seconds must be a number of seconds >= 0, got {prior}")
    check_output_file(args.output, [*corpus_files(args), args.model], overwrite=args.overwrite)
    check_model_output(args.output, args.trust_pickle)
    system = load_system(args.model, args.trust_pickle)
    cache = cache_folder(args)
    corpus = corpus_of(args)
    message = f"adapting {system.name} to {len(corpus.audio)} utterances"
    with one_step(message, enabled=not args.quiet):
        adapted = system.adapt(
            corpus, prior_seconds=prior, random_state=args.random_state, cache=cache
        )
    model = adapted.pipeline.steps[-1][1]
    print(
        f"adapted on {model.adaptation_seconds_:.1f} s (the speaker's weight "
        f"{model.adaptation_weight_:.2f})"
    )
    print(f"wrote {adapted.save(args.output, overwrite=args.overwrite)}")
    return 0
