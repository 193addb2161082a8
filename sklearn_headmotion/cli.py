"""The ``headmotion`` command: compare the systems, train a model, predict head motion."""

import argparse
import contextlib
import os
import sys
from pathlib import Path

from ._version import __version__
from .systems import SYSTEMS, describe_systems

MODEL_FORMAT = "sklearn_headmotion.model/1"


class CommandError(Exception):
    """An error to report to the user without a traceback."""


@contextlib.contextmanager
def _cluster(scheduler):
    """joblib's work on the Dask cluster at ``scheduler`` (nothing changes without one)."""
    if scheduler is None:
        yield
        return
    from .utils import dask_backend

    try:
        with dask_backend(scheduler) as client:
            print(f"running on the Dask cluster at {scheduler} ({client})", file=sys.stderr)
            yield
    except (ImportError, OSError) as err:
        raise CommandError(str(err)) from err


def _compare(args):
    from .comparison import format_table, run_comparison, write_report

    corpus = _load(args.corpus) if args.corpus else None
    try:
        with _cluster(args.scheduler):
            result = run_comparison(
                corpus, quick=args.quick, n_jobs=args.n_jobs, random_state=args.random_state
            )
    except ValueError as err:
        raise CommandError(str(err)) from err
    print(format_table(result))
    print(f"\nCCA chance level (unrelated test pairs): {result.cca_chance:.4f}")
    for path in write_report(result, args.out):
        print(f"wrote {path}")
    return 0


def _load(folder):
    from .datasets import load_corpus

    if not Path(folder).is_dir():
        raise CommandError(f"corpus folder not found: {folder}")
    try:
        return load_corpus(folder)
    except ValueError as err:
        raise CommandError(str(err)) from err


def _build_pipeline(name, sr, n_jobs, random_state):
    from sklearn.pipeline import Pipeline

    from .systems import make_features, make_system

    features = make_features(sr=sr, n_jobs=n_jobs)
    model = make_system(name, random_state=random_state, n_jobs=n_jobs)
    return Pipeline([*features.steps, ("model", model)])


# Model files: ``.skops`` files are loaded securely (only the types below are built);
# any other name is a joblib pickle, which runs code when loaded: trusted files only.
_SKOPS_SUFFIX = ".skops"
_TRUSTED_MODULES = ("sklearn_headmotion.", "sklearn.", "hmmlearn.", "numpy.")
_TRUSTED_TYPES = ("collections.deque",)  # hmmlearn's convergence history


def _write_model(bundle, path):
    """Write the model bundle whole or not at all, as skops or joblib by the suffix."""
    partial = f"{path}.partial"
    try:
        if os.fspath(path).endswith(_SKOPS_SUFFIX):
            try:
                import skops.io as sio
            except ImportError as err:
                raise CommandError(
                    "writing .skops model files needs skops: pip install "
                    "'sklearn-headmotion[secure]'"
                ) from err
            sio.dump(bundle, partial)
        else:
            import joblib

            joblib.dump(bundle, partial)
        os.replace(partial, path)
    finally:
        if os.path.exists(partial):
            os.remove(partial)


def _train(args):
    from .datasets import make_talking_head_corpus
    from .features import Resampler
    from .systems import FRAME_RATE

    if os.path.isdir(args.output):
        raise CommandError(f"-o names a folder, not a model file: {args.output}")
    folder = os.path.dirname(os.path.abspath(args.output))
    if not os.path.isdir(folder):
        raise CommandError(f"the folder of the model file does not exist: {folder}")
    corpus = _load(args.corpus) if args.corpus else make_talking_head_corpus(random_state=0)
    pipeline = _build_pipeline(args.model, corpus.sr, args.n_jobs, args.random_state)
    y = Resampler(source_rate=corpus.frame_rate, target_rate=FRAME_RATE).fit_transform(corpus.head)
    print(f"training {args.model} on {len(y)} utterances ...", file=sys.stderr)
    try:
        with _cluster(args.scheduler):
            pipeline.fit(corpus.audio, y)
    except ValueError as err:
        raise CommandError(str(err)) from err
    bundle = {
        "format": MODEL_FORMAT,
        "version": __version__,
        "model": args.model,
        "pipeline": pipeline,
        "sr": corpus.sr,
        "frame_rate": FRAME_RATE,
    }
    _write_model(bundle, args.output)
    print(f"wrote {args.output}")
    return 0


def _load_skops(path):
    try:
        import skops.io as sio
    except ImportError as err:
        raise CommandError(
            f"{path} is a skops model file; reading it needs skops: pip install "
            "'sklearn-headmotion[secure]'"
        ) from err
    try:
        untrusted = sio.get_untrusted_types(file=path)
    except Exception as err:  # any failure to parse means: not a skops file
        raise CommandError(f"{path} is not a sklearn_headmotion model file ({err})") from err
    refused = [t for t in untrusted if not (t.startswith(_TRUSTED_MODULES) or t in _TRUSTED_TYPES)]
    if refused:
        raise CommandError(
            f"{path} contains types that are not sklearn_headmotion's, scikit-learn's, "
            f"hmmlearn's or NumPy's: {refused}; it is refused. Load it yourself with "
            "skops.io.load(..., trusted=[...]) only if you trust where it comes from."
        )
    return sio.load(path, trusted=untrusted)


def _read_model(path):
    if not os.path.isfile(path):
        raise CommandError(f"model file not found: {path}")
    if path.endswith(_SKOPS_SUFFIX):
        bundle = _load_skops(path)
    else:
        import joblib

        try:
            bundle = joblib.load(path)
        except Exception as err:  # any unpickling failure means: not one of our files
            raise CommandError(f"{path} is not a sklearn_headmotion model file ({err})") from err
    if not isinstance(bundle, dict) or bundle.get("format") != MODEL_FORMAT:
        raise CommandError(
            f"{path} is not a sklearn_headmotion model file (write one with 'headmotion train')"
        )
    return bundle


def _predict(args):
    import numpy as np

    from .datasets import write_bvh, write_head_csv
    from .features import Resampler

    if not (np.isfinite(args.frame_rate) and 0 < args.frame_rate <= 1000):
        raise CommandError(
            f"--frame-rate must be a positive number of frames per second up to 1000, "
            f"got {args.frame_rate}"
        )
    if os.path.exists(args.output) and not os.path.isdir(args.output):
        raise CommandError(f"-o names a file, not a folder: {args.output}")
    bundle = _read_model(args.model)
    missing = [p for p in args.audio if not os.path.isfile(p)]
    if missing:
        raise CommandError(f"audio file(s) not found: {', '.join(missing)}")
    stems = {}
    for path in args.audio:
        if Path(path).stem in stems:
            raise CommandError(
                f"{stems[Path(path).stem]} and {path} would both be written as "
                f"{Path(path).stem}.{args.format}; predict them into different folders"
            )
        stems[Path(path).stem] = path
    os.makedirs(args.output, exist_ok=True)
    to_output_rate = Resampler(source_rate=bundle["frame_rate"], target_rate=args.frame_rate)
    for path in args.audio:
        try:
            head = bundle["pipeline"].predict([path])
        except ValueError as err:
            raise CommandError(str(err)) from err
        head = to_output_rate.fit_transform(head)[0]
        stem = Path(path).stem
        if args.format == "csv":
            out = os.path.join(args.output, f"{stem}.csv")
            write_head_csv(out, head, args.frame_rate)
        else:
            out = os.path.join(args.output, f"{stem}.bvh")
            write_bvh(out, head, args.frame_rate)
        print(f"wrote {out}")
    return 0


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


def _extract(args):
    from .datasets import extract_corpus

    try:
        reports = extract_corpus(
            args.videos,
            args.output,
            split_at_pauses=args.split_at_pauses,
            max_gap=args.max_gap,
            landmarker_model=args.landmarker_model,
            progress=_progress_bar,
        )
    except (ValueError, ImportError) as err:
        raise CommandError(str(err)) from err
    for report in reports:
        lost = report.n_lost / report.n_frames
        print(
            f"{report.video}: {len(report.utterance_ids)} utterance(s), "
            f"{report.n_used}/{report.n_frames} frames written; {report.n_lost} frames "
            f"({lost:.1%}) without a usable face, {report.n_unusable} of them in gaps "
            f"longer than --max-gap"
        )
    print(f"corpus written to {args.output} (read it with load_corpus or --corpus)")
    return 0


def _read_motion_file(path, frame_rate):
    """A CSV/OpenFace/BVH pose file's angles, resampled to ``frame_rate``."""
    from .datasets._corpus import _pose_reader
    from .features import Resampler

    if not os.path.isfile(path):
        raise CommandError(f"motion file not found: {path}")
    try:
        angles, rate, _ = _pose_reader(Path(path))  # load_corpus's defaults
    except ValueError as err:
        raise CommandError(str(err)) from err
    return Resampler(source_rate=rate, target_rate=frame_rate).fit_transform([angles])[0]


def _predict_motion(model_path, audio, frame_rate):
    """A trained model's head motion for one speech file, at ``frame_rate``."""
    from .features import Resampler

    bundle = _read_model(model_path)
    try:
        head = bundle["pipeline"].predict([audio])
    except ValueError as err:
        raise CommandError(f"{audio}: {err}") from err
    return Resampler(source_rate=bundle["frame_rate"], target_rate=frame_rate).fit_transform(head)[
        0
    ]


def _check_durations(tracks, frame_rate):
    """The tracks (``{title: angles}``) of one sentence must last the same time."""
    lengths = {title: len(track) for title, track in tracks.items()}
    if max(lengths.values()) - min(lengths.values()) > 2:
        shown = ", ".join(f"{t} {n / frame_rate:.2f} s" for t, n in lengths.items())
        raise CommandError(f"the motions differ in duration ({shown}): not one recording?")
    n = min(lengths.values())
    return {title: track[:n] for title, track in tracks.items()}


def _render(args):
    from .visualization import render_head_motion

    if not args.model and not args.motion:
        raise CommandError("give at least one --model or --motion to render")
    if args.model and not args.audio:
        raise CommandError("--model predicts from speech: give --audio too")
    if args.audio and not os.path.isfile(args.audio):
        raise CommandError(f"audio file not found: {args.audio}")
    sources = [*(("model", m) for m in args.model), *(("motion", m) for m in args.motion)]
    titles = args.title or [Path(path).stem for _, path in sources]
    if len(titles) != len(sources):
        raise CommandError(f"{len(titles)} --title for {len(sources)} tracks")
    tracks = {}
    for title, (kind, path) in zip(titles, sources):
        if kind == "model":
            tracks[title] = _predict_motion(path, args.audio, args.frame_rate)
        else:
            tracks[title] = _read_motion_file(path, args.frame_rate)
    tracks = _check_durations(tracks, args.frame_rate)
    try:
        n = render_head_motion(
            tracks, args.output, args.frame_rate, audio=args.audio, size=args.size
        )
    except (ValueError, ImportError) as err:
        raise CommandError(str(err)) from err
    print(f"wrote {args.output} ({n} frames at {args.frame_rate} frames/s)")
    return 0


def _system_tracks(spec, audio, frame_rate):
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
            tracks.append(_read_motion_file(str(found[0]), frame_rate))
        return name, tracks
    return name, [_predict_motion(path, speech, frame_rate) for speech in audio]


def _rating_kit(args):
    from .visualization import make_rating_kit

    missing = [p for p in args.audio if not os.path.isfile(p)]
    if missing:
        raise CommandError(f"audio file(s) not found: {', '.join(missing)}")
    systems = dict(_system_tracks(spec, args.audio, args.frame_rate) for spec in args.system)
    if len(systems) != len(args.system):
        raise CommandError("two --system share a name")
    for k in range(len(args.audio)):
        sentence = _check_durations({n: t[k] for n, t in systems.items()}, args.frame_rate)
        for name in systems:
            systems[name][k] = sentence[name]
    try:
        kit = make_rating_kit(
            systems,
            args.audio,
            args.output,
            frame_rate=args.frame_rate,
            pairs=args.pairs,
            size=args.size,
            random_state=args.random_state,
        )
    except (ValueError, ImportError) as err:
        raise CommandError(str(err)) from err
    print(
        f"wrote {kit.n_clips} clips and {kit.n_pairs} pairs (kit {kit.kit_id}): give raters "
        f"the folder {kit.page.parent}; keep {kit.key} back"
    )
    return 0


def _rating_results(args):
    from .visualization import format_rating_results, mean_opinion_scores

    try:
        results = mean_opinion_scores(args.key, args.answers)
    except ValueError as err:
        raise CommandError(str(err)) from err
    print(format_rating_results(results))
    return 0


def build_parser():
    """Build the argument parser of the ``headmotion`` command.

    Returns
    -------
    argparse.ArgumentParser
        The parser, with one sub-command per task.
    """
    parser = argparse.ArgumentParser(
        prog="headmotion",
        description=(
            "Speech-driven head motion synthesis: predict head rotation (pitch, yaw, "
            "roll) from speech with trajectory HMMs or a neural network."
        ),
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    compare = commands.add_parser(
        "compare",
        help="reproduce the paper's comparison of systems",
        description=(
            "Train and score trajectory HMMs (graf4, fine6, kmeans8; recognised and true "
            "classes), the BP network and the baselines on one train/test split; write "
            "report.md, results.csv, results.json and figures."
        ),
    )
    compare.add_argument(
        "--corpus",
        metavar="DIR",
        help="corpus folder (see load_corpus); default: the synthetic corpus",
    )
    compare.add_argument(
        "--quick", action="store_true", help="small corpus and few iterations (about a minute)"
    )
    compare.add_argument(
        "--out",
        metavar="DIR",
        default="headmotion_results",
        help="output folder (default: %(default)s)",
    )
    compare.add_argument(
        "--n-jobs", type=int, default=None, metavar="N", help="parallel jobs (default: one)"
    )
    compare.add_argument(
        "--random-state", type=int, default=0, metavar="N", help="seed (default: %(default)s)"
    )
    _add_scheduler_option(compare)
    compare.set_defaults(func=_compare)

    train = commands.add_parser("train", help="train a model and save it")
    train.add_argument(
        "--corpus", metavar="DIR", help="corpus folder; default: the synthetic corpus"
    )
    train.add_argument(
        "--model",
        choices=list(SYSTEMS),
        required=True,
        help="named system: " + "; ".join(describe_systems()),
    )
    train.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="FILE",
        help=(
            "model file to write: NAME.skops for a file others can load safely (needs "
            "the 'secure' extra), any other name for a joblib pickle (load only your own)"
        ),
    )
    train.add_argument(
        "--n-jobs", type=int, default=None, metavar="N", help="parallel jobs (default: one)"
    )
    train.add_argument("--random-state", type=int, default=0, metavar="N")
    _add_scheduler_option(train)
    train.set_defaults(func=_train)

    predict = commands.add_parser(
        "predict",
        help="predict head motion for speech files",
        description=(
            "Predict head motion for each audio file. A .skops model file is loaded "
            "securely (only the package's, scikit-learn's, hmmlearn's and NumPy's types "
            "are built); any other model file is a pickle, which runs code when loaded: "
            "use only files you trust."
        ),
    )
    predict.add_argument(
        "model", help="model file written by 'headmotion train' (.skops, or a trusted pickle)"
    )
    predict.add_argument("audio", nargs="+", help="speech files (WAV, FLAC, OGG)")
    predict.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    predict.add_argument("--format", choices=("csv", "bvh"), default="csv")
    predict.add_argument(
        "--frame-rate",
        type=float,
        default=25.0,
        help="frame rate of the output (default: %(default)s)",
    )
    predict.set_defaults(func=_predict)

    extract = commands.add_parser(
        "extract",
        help="turn talking videos into a corpus folder (needs the 'video' extra)",
        description=(
            "Track the head (MediaPipe face mesh and a rigid fit of its canonical face) "
            "and take the speech of each video; write <id>.wav and <id>.csv per utterance "
            "and speakers.csv, ready for 'headmotion compare --corpus DIR'."
        ),
    )
    extract.add_argument("videos", nargs="+", metavar="VIDEO", help="video files with speech")
    extract.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    extract.add_argument(
        "--split-at-pauses",
        action="store_true",
        help="cut recordings into utterances of 2-10 s at silences, skipping stretches "
        "without a face",
    )
    extract.add_argument(
        "--max-gap",
        type=float,
        default=0.2,
        metavar="SECONDS",
        help="longest stretch without a face to interpolate (default: %(default)s)",
    )
    extract.add_argument(
        "--landmarker-model",
        metavar="FILE",
        help="a MediaPipe face_landmarker.task model to track with the Tasks API",
    )
    extract.set_defaults(func=_extract)
    _add_rendering_commands(commands)
    return parser


def _add_scheduler_option(command):
    command.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the parallel work on the Dask cluster whose scheduler is at ADDRESS "
        "(e.g. tcp://10.0.0.5:8786; needs the 'cluster' extra); results are the same",
    )


def _add_clip_options(command):
    command.add_argument(
        "--frame-rate", type=float, default=25.0, help="frames per second (default: 25)"
    )
    command.add_argument(
        "--size", type=int, default=320, help="pixels of each head's square (default: 320)"
    )


def _add_rendering_commands(commands):
    """The sub-commands that render motion and run a rating test."""
    render = commands.add_parser(
        "render",
        help="render head motion as an animated head with its speech (MP4 or GIF)",
        description=(
            "Render tracks side by side: a trained model's prediction for --audio and/or "
            "motion files (CSV, OpenFace CSV, BVH), resampled to --frame-rate. MP4 carries the "
            "speech as its soundtrack; GIF is silent."
        ),
    )
    render.add_argument("-o", "--output", required=True, metavar="FILE", help=".mp4 or .gif")
    render.add_argument("--audio", metavar="WAV", help="the speech (soundtrack; --model's input)")
    render.add_argument(
        "--model", action="append", default=[], metavar="FILE", help="model file (repeatable)"
    )
    render.add_argument(
        "--motion", action="append", default=[], metavar="FILE", help="pose file (repeatable)"
    )
    render.add_argument(
        "--title", action="append", metavar="TEXT", help="panel titles, models first"
    )
    _add_clip_options(render)
    render.set_defaults(func=_render)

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
        required=True,
        metavar="NAME=PATH",
        help="a system: a model file, or a folder of <sentence>.csv/.bvh motion files "
        "(e.g. the recorded motion); repeatable",
    )
    kit.add_argument("-o", "--output", required=True, metavar="DIR", help="kit folder")
    kit.add_argument("--pairs", action="store_true", help="add A/B preference questions")
    _add_clip_options(kit)
    kit.add_argument("--random-state", type=int, default=0, metavar="N")
    kit.set_defaults(func=_rating_kit)

    results = commands.add_parser(
        "rating-results",
        help="mean opinion scores and preferences from a rating test's answers",
    )
    results.add_argument("key", help="the kit's key.csv")
    results.add_argument("answers", nargs="+", help="answers files downloaded by raters")
    results.set_defaults(func=_rating_results)


def main(argv=None):
    """Run the ``headmotion`` command.

    Parameters
    ----------
    argv : list of str, default=None
        Arguments without the program name; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        Exit status: 0 on success, 1 on an error reported to the user.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return args.func(args)
    except (CommandError, FileNotFoundError) as err:
        print(f"headmotion: error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
