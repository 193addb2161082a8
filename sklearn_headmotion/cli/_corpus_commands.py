"""``headmotion compare``, ``train`` and ``adapt``: the commands that fit on a corpus."""

import math
import os

from .._files import check_output_file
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
    evaluation_of,
    load_system,
    prediction_folders,
    print_comparison,
    report_cache,
)


def add_commands(commands):
    """Add ``compare``, ``train`` and ``adapt`` to the sub-command parsers."""
    _add_compare(commands)
    _add_train(commands)
    _add_adapt(commands)


def _add_compare(commands):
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
    options.add_evaluation_options(compare_parser)
    options.add_predictions_option(compare_parser, required=False)
    options.add_scheduler_option(compare_parser)
    options.add_corpus_options(compare_parser)
    options.add_overwrite_option(compare_parser)
    options.add_quiet_option(compare_parser)
    compare_parser.set_defaults(func=compare)


def _add_train(commands):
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


def _add_adapt(commands):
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


def compare(args):
    from ..comparison import check_report_folder, run_comparison

    if args.corpus:
        check_corpus_folder(args.corpus)
    evaluation = evaluation_of(args)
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
    from ..comparison import write_report

    print_comparison(result)
    for path in write_report(result, args.out, overwrite=args.overwrite):
        print(f"wrote {path}")
    return 0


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
