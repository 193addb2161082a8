"""``headmotion rating-kit`` and ``rating-results``: a blind rating test of motion."""

import os
import sys
from pathlib import Path

from .._files import OutputFolder
from .._progress import one_step
from . import _options as options
from ._common import (
    CommandError,
    centred,
    check_audio_files,
    check_corpus_folder,
    check_durations,
    check_frame_rate,
    load_system,
    read_motion_file,
)


def add_commands(commands):
    """The sub-commands of a rating test: the kit, and its results."""
    _add_rating_kit(commands)
    _add_rating_results(commands)


def _add_rating_kit(commands):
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
        default=[],
        metavar="NAME=PATH",
        help="a system: a model file or built-in model (natural, energy-timed), or a "
        "folder of <sentence>.csv/.bvh motion files (e.g. the recorded motion); repeatable",
    )
    kit.add_argument(
        "--paper-table2",
        action="store_true",
        help="the systems of the paper's subjective test (its Table 2: hmm-graf4, hmm-fine6, "
        "hmm-kmeans8, mlp-paper, random-uniform) and the HMMs with global variance, trained "
        "on --train-corpus; add the recorded motion as --system truth=DIR",
    )
    kit.add_argument(
        "--train-corpus",
        metavar="DIR",
        default=None,
        help="with --paper-table2: the corpus the systems are trained on, read with "
        "load_corpus's defaults (default: the embedded synthetic corpus, the paper's "
        "setting); for other corpus options, train with 'headmotion train' and give --system",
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
    kit.add_argument("--random-state", type=int, default=0, metavar="N")
    options.add_rendering_options(kit)
    kit.set_defaults(func=rating_kit)


def _add_rating_results(commands):
    results = commands.add_parser(
        "rating-results",
        help="mean opinion scores and preferences from a rating test's answers",
        description=(
            "Read the answers that raters downloaded from a rating kit's page (made by "
            "headmotion rating-kit) with the kit's key.csv, which says which system made "
            "each clip, and print each system's mean opinion score with its 95% interval, "
            "for --pairs kits how often each system was preferred to each other one, and "
            "per rater the number of scores, the agreement with the other raters and the "
            "attention checks (--repeats). Answers from another kit, unknown clips and "
            "scores outside 1-5 are errors naming the file and line."
        ),
    )
    results.add_argument("key", help="the kit's key.csv")
    results.add_argument("answers", nargs="+", help="answers files downloaded by raters")
    results.add_argument(
        "--exclude-failing",
        action="store_true",
        help="leave out the raters who failed an attention check",
    )
    results.set_defaults(func=rating_results)


def _system_tracks(spec, audio, frame_rate, trust_pickle, pose_rate=None):
    """``NAME=MODEL`` predicts each sentence; ``NAME=DIR`` reads ``DIR/<sentence>.*``."""
    name, sep, path = spec.partition("=")
    if not sep or not name or not path:
        raise CommandError(f"--system needs NAME=MODEL_FILE or NAME=MOTION_DIR, got {spec!r}")
    if os.path.isdir(path):
        tracks = []
        for speech in audio:
            stem = Path(speech).stem
            found = [
                p for p in sorted(Path(path).glob(f"{stem}.*")) if p.suffix in (".csv", ".bvh")
            ]
            if not found:
                raise CommandError(f"{path} has no {stem}.csv or {stem}.bvh for system {name!r}")
            tracks.append(read_motion_file(str(found[0]), frame_rate, pose_rate))
        return name, tracks
    system = load_system(path, trust_pickle)  # once for all sentences
    return name, [system.predict(speech, frame_rate=frame_rate) for speech in audio]


def _paper_table2_tracks(args, taken):
    """The paper's Table 2 systems trained (on ``--train-corpus``), predicting every sentence."""
    from ..datasets import load_corpus, make_talking_head_corpus
    from ..systems import PAPER_TABLE2_SYSTEMS, train_systems

    clash = sorted(taken & set(PAPER_TABLE2_SYSTEMS))
    if clash:
        raise CommandError(f"--system {clash[0]}=... is a name of --paper-table2's systems")
    if args.train_corpus:
        check_corpus_folder(args.train_corpus)
        corpus = load_corpus(args.train_corpus)
    else:
        corpus = make_talking_head_corpus(random_state=0)
    if "truth" not in taken:
        print(
            "the paper's test also rates the recorded motion: add it as --system truth=DIR",
            file=sys.stderr,
        )
    message = f"training {len(PAPER_TABLE2_SYSTEMS)} systems on {len(corpus.audio)} utterances"
    with one_step(message, enabled=not args.quiet):
        trained = train_systems(PAPER_TABLE2_SYSTEMS, corpus, random_state=args.random_state)
    return {
        name: [system.predict(speech, frame_rate=args.frame_rate) for speech in args.audio]
        for name, system in trained.items()
    }


def rating_kit(args):
    from ..visualization import make_rating_kit

    check_frame_rate(args.frame_rate)
    if args.pose_rate is not None:
        check_frame_rate(args.pose_rate, "--pose-rate")
    check_audio_files(args.audio)
    from ..visualization._rating import KIT_FILES

    if not args.system and not args.paper_table2:
        raise CommandError("give the systems to rate: --system NAME=PATH or --paper-table2")
    if args.train_corpus and not args.paper_table2:
        raise CommandError("--train-corpus trains the systems of --paper-table2: add it")
    inputs = [*args.audio, *(spec.partition("=")[2] for spec in args.system)]
    inputs += [args.train_corpus] if args.train_corpus else []
    OutputFolder(args.output, overwrite=args.overwrite, inputs=inputs).check(KIT_FILES)
    systems = dict(
        _system_tracks(spec, args.audio, args.frame_rate, args.trust_pickle, args.pose_rate)
        for spec in args.system
    )
    if len(systems) != len(args.system):
        raise CommandError("two --system share a name")
    if args.paper_table2:
        systems = {**_paper_table2_tracks(args, set(systems)), **systems}
    for k in range(len(args.audio)):
        sentence = check_durations({n: t[k] for n, t in systems.items()}, args.frame_rate)
        sentence = centred(sentence, args.keep_offsets)
        for name in systems:
            systems[name][k] = sentence[name]
    message = f"rendering {len(args.audio)} sentences x {len(systems)} systems"
    with one_step(message, enabled=not args.quiet):
        kit = make_rating_kit(
            systems,
            args.audio,
            args.output,
            frame_rate=args.frame_rate,
            pairs=args.pairs,
            size=args.size,
            random_state=args.random_state,
            anchor=args.anchor,
            repeats=args.repeats,
            overwrite=args.overwrite,
        )
    print(
        f"wrote {kit.n_clips} clips and {kit.n_pairs} pairs (kit {kit.kit_id}): give raters "
        f"the folder {kit.page.parent}; keep {kit.key} back"
    )
    return 0


def rating_results(args):
    from ..visualization import format_rating_results, mean_opinion_scores

    results = mean_opinion_scores(args.key, args.answers, exclude_failing=args.exclude_failing)
    print(format_rating_results(results))
    return 0
