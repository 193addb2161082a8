"""``headmotion compare``, ``train`` and ``adapt``: the commands that read a corpus."""

import math
from pathlib import Path

from .._files import check_output_file
from .._progress import one_step
from ..systems import SYSTEMS
from ..systems._registry import describe_systems
from . import _options as options
from ._common import CommandError, cluster, corpus_files, corpus_of, load_system


def add_commands(commands):
    """Add ``compare`` and ``train`` to the sub-command parsers."""
    compare_parser = commands.add_parser(
        "compare",
        help="reproduce the paper's comparison of systems",
        description=(
            "Train and score trajectory HMMs (graf4, fine6, kmeans8; recognized and true "
            "classes), the BP network, the speech-timed avatar system and the baselines on "
            "one train/test split; write report.md, results.csv, results.json and figures. "
            "The default synthetic corpus takes about a minute on an otherwise idle "
            "2-core machine with --n-jobs 2 (67 s, 120 s with one job; medians of 3, "
            "2026-12-21)."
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
        help="small corpus and few iterations (8.5 s on an idle 2-core machine with --n-jobs 2)",
    )
    compare_parser.add_argument(
        "--out",
        metavar="DIR",
        default="headmotion_results",
        help="output folder (default: %(default)s)",
    )
    options.add_jobs_option(
        compare_parser,
        "worker processes, -1 for one per core (default: one); the figures are the same "
        "for any number",
    )
    compare_parser.add_argument(
        "--random-state", type=int, default=0, metavar="N", help="seed (default: %(default)s)"
    )
    options.add_scheduler_option(compare_parser)
    options.add_corpus_options(compare_parser)
    options.add_overwrite_option(compare_parser)
    options.add_quiet_option(compare_parser)
    compare_parser.set_defaults(func=compare)

    train_parser = commands.add_parser("train", help="train a model and save it")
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
            "model file to write: NAME.skops for a file others can load safely (needs "
            "the 'secure' extra), any other name for a joblib pickle (load only your own)"
        ),
    )
    options.add_jobs_option(train_parser, "parallel jobs, -1 for one per core (default: one)")
    train_parser.add_argument("--random-state", type=int, default=0, metavar="N")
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
    options.add_trust_pickle_option(adapt_parser)
    options.add_quiet_option(adapt_parser)
    adapt_parser.set_defaults(func=adapt)


def compare(args):
    from ..comparison import check_report_folder, format_table, run_comparison, write_report

    if args.corpus and not Path(args.corpus).is_dir():
        raise CommandError(f"corpus folder not found: {args.corpus}")
    check_report_folder(args.out, overwrite=args.overwrite)
    corpus = corpus_of(args) if args.corpus else None
    with cluster(args.scheduler, args.scheduler_timeout):
        result = run_comparison(
            corpus,
            quick=args.quick,
            n_jobs=args.n_jobs,
            random_state=args.random_state,
            verbose=0 if args.quiet else 1,
        )
    print(format_table(result))
    print(f"\nCCA chance level (unrelated test pairs): {result.cca_chance:.4f}")
    for path in write_report(result, args.out, overwrite=args.overwrite):
        print(f"wrote {path}")
    return 0


def train(args):
    from ..datasets import make_talking_head_corpus
    from ..systems import train_system

    if args.corpus:
        check_output_file(args.output, corpus_files(args), overwrite=args.overwrite)
        corpus = corpus_of(args)
    else:
        check_output_file(args.output, (), overwrite=args.overwrite)
        corpus = make_talking_head_corpus(random_state=0)
    message = f"training {args.model} on {len(corpus.audio)} utterances"
    with (
        cluster(args.scheduler, args.scheduler_timeout),
        one_step(message, enabled=not args.quiet),
    ):
        system = train_system(
            args.model, corpus, random_state=args.random_state, n_jobs=args.n_jobs
        )
    print(f"wrote {system.save(args.output, overwrite=args.overwrite)}")
    return 0


def adapt(args):
    prior = args.prior_seconds
    if not (math.isfinite(prior) and prior >= 0):
        raise CommandError(f"--prior-seconds must be a number of seconds >= 0, got {prior}")
    check_output_file(args.output, [*corpus_files(args), args.model], overwrite=args.overwrite)
    system = load_system(args.model, args.trust_pickle)
    corpus = corpus_of(args)
    message = f"adapting {system.name} to {len(corpus.audio)} utterances"
    with one_step(message, enabled=not args.quiet):
        adapted = system.adapt(corpus, prior_seconds=prior, random_state=args.random_state)
    model = adapted.pipeline.steps[-1][1]
    print(
        f"adapted on {model.adaptation_seconds_:.1f} s (the speaker's weight "
        f"{model.adaptation_weight_:.2f})"
    )
    print(f"wrote {adapted.save(args.output, overwrite=args.overwrite)}")
    return 0
