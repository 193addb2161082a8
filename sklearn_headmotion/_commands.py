"""What each ``headmotion`` sub-command does, over the package's public functions.

``cli.py`` parses the arguments and reports errors; the functions here check the
command's files (outputs never over inputs, existing files only with ``--overwrite``,
output folders writable before any work starts), call the package and print what was
written. Every error for the user is a :class:`CommandError`, a ``ValueError`` or an
``OSError`` with a message that names the problem; ``cli.main`` prints it in one line.
"""

import contextlib
import math
import os
import sys
from pathlib import Path

from ._files import OutputFolder, check_output_file
from ._progress import one_step


class CommandError(Exception):
    """An error to report to the user without a traceback."""


@contextlib.contextmanager
def cluster(scheduler):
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


def _highest_pose_rate(folder):
    """The highest frame rate among a folder's pose files (their own timestamps)."""
    from .datasets._corpus import _POSE_SUFFIXES, _pose_reader

    rates = [
        _pose_reader(p)[1]
        for p in sorted(Path(folder).iterdir())
        if p.suffix.lower() in _POSE_SUFFIXES and p.name != "speakers.csv" and p.is_file()
    ]
    return max(rates), sorted(set(rates))


def load_corpus_folder(folder, frame_rate=None, center=None, pose_rate=None):
    """The corpus in ``folder``, and the files it holds.

    ``frame_rate``, ``center`` and ``pose_rate`` are ``load_corpus``'s. Without a frame
    rate, a folder
    whose pose files have different rates is resampled to the highest of them, and the
    command says so.
    """
    from .datasets import load_corpus

    if not Path(folder).is_dir():
        raise CommandError(f"corpus folder not found: {folder}")
    files = [str(p) for p in Path(folder).iterdir()]
    options = {"path": folder, "center": center, "pose_rate": pose_rate}
    try:
        return load_corpus(**options, frame_rate=frame_rate), files
    except ValueError as err:
        if frame_rate is not None or "different frame rates" not in str(err):
            raise
    highest, rates = _highest_pose_rate(folder)
    shown = ", ".join(f"{r:g}" for r in rates)
    print(
        f"the pose files have frame rates {shown}: all are resampled to {highest:g} "
        "frames/s (choose another with --frame-rate)",
        file=sys.stderr,
    )
    return load_corpus(**options, frame_rate=highest), files


def _corpus(args):
    if args.pose_rate is not None:
        check_frame_rate(args.pose_rate, "--pose-rate")
    return load_corpus_folder(args.corpus, args.frame_rate, args.center, args.pose_rate)


def compare(args):
    from .comparison import check_report_folder, format_table, run_comparison, write_report

    if args.corpus and not Path(args.corpus).is_dir():
        raise CommandError(f"corpus folder not found: {args.corpus}")
    check_report_folder(args.out, overwrite=args.overwrite)
    corpus = _corpus(args)[0] if args.corpus else None
    with cluster(args.scheduler):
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
    from .datasets import make_talking_head_corpus
    from .systems import train_system

    if args.corpus:
        if not Path(args.corpus).is_dir():
            raise CommandError(f"corpus folder not found: {args.corpus}")
        inputs = [str(p) for p in Path(args.corpus).iterdir()]
        check_output_file(args.output, inputs, overwrite=args.overwrite)
        corpus = _corpus(args)[0]
    else:
        check_output_file(args.output, (), overwrite=args.overwrite)
        corpus = make_talking_head_corpus(random_state=0)
    message = f"training {args.model} on {len(corpus.audio)} utterances"
    with cluster(args.scheduler), one_step(message, enabled=not args.quiet):
        system = train_system(
            args.model, corpus, random_state=args.random_state, n_jobs=args.n_jobs
        )
    print(f"wrote {system.save(args.output, overwrite=args.overwrite)}")
    return 0


def load_system(path, trust_pickle):
    from .systems import load_model

    return load_model(path, trust_pickle=trust_pickle)


def check_frame_rate(value, flag="--frame-rate"):
    """A frame rate from the command line: positive, finite, at most 1000."""
    if not (math.isfinite(value) and 0 < value <= 1000):
        raise CommandError(
            f"{flag} must be a positive number of frames per second up to 1000, got {value}"
        )
    return value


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
    from . import datasets

    check_frame_rate(args.frame_rate)
    scale = args.motion_scale
    if scale is not None and not (math.isfinite(scale) and scale >= 0):
        raise CommandError(f"--motion-scale must be a non-negative number, got {scale}")
    missing = [p for p in args.audio if not os.path.isfile(p)]
    if missing:
        raise CommandError(f"audio file(s) not found: {', '.join(missing)}")
    outputs, output_format, to_file = _predict_outputs(args)
    inputs = [*args.audio, args.model]
    folder = None
    if to_file:
        check_output_file(args.output, inputs, overwrite=args.overwrite)
    else:
        folder = OutputFolder(args.output, overwrite=args.overwrite, inputs=inputs)
        folder.check([os.path.basename(out) for out in outputs])
    system = load_system(args.model, args.trust_pickle)
    if args.seed is not None:
        system.check_takes()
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
    if args.seed is None:
        head = system.predict(path, frame_rate=args.frame_rate)
    else:
        head = system.sample(path, random_state=args.seed, frame_rate=args.frame_rate)[0]
    if args.center == "utterance":
        head = head - head.mean(axis=0)
    return head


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
    from .datasets import extract_corpus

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


def _read_motion_file(path, frame_rate, pose_rate=None):
    """A CSV/OpenFace/BVH pose file's angles, resampled to ``frame_rate``.

    ``pose_rate`` overrides the file's own rate (its timestamps or header).
    """
    from .datasets._corpus import _pose_reader
    from .features import Resampler

    if not os.path.isfile(path):
        raise CommandError(f"motion file not found: {path}")
    angles, rate, _ = _pose_reader(Path(path), pose_rate=pose_rate)  # load_corpus's defaults
    return Resampler(source_rate=rate, target_rate=frame_rate).fit_transform([angles])[0]


def _check_durations(tracks, frame_rate):
    """The tracks (``{title: angles}``) of one sentence must last the same time."""
    lengths = {title: len(track) for title, track in tracks.items()}
    if max(lengths.values()) - min(lengths.values()) > 2:
        shown = ", ".join(f"{t} {n / frame_rate:.2f} s" for t, n in lengths.items())
        raise CommandError(f"the motions differ in duration ({shown}): not one recording?")
    n = min(lengths.values())
    return {title: track[:n] for title, track in tracks.items()}


def _centred(tracks, keep_offsets):
    """Every track (``{title: angles}``) on its own mean pose, unless offsets are kept."""
    if keep_offsets:
        return tracks
    return {title: track - track.mean(axis=0) for title, track in tracks.items()}


def render(args):
    from .visualization import render_head_motion

    check_frame_rate(args.frame_rate)
    if args.pose_rate is not None:
        check_frame_rate(args.pose_rate, "--pose-rate")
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
    inputs = [p for _, p in sources] + ([args.audio] if args.audio else [])
    check_output_file(args.output, inputs, overwrite=args.overwrite)
    tracks = {}
    for title, (kind, path) in zip(titles, sources):
        if kind == "model":
            system = load_system(path, args.trust_pickle)
            tracks[title] = system.predict(args.audio, frame_rate=args.frame_rate)
        else:
            tracks[title] = _read_motion_file(path, args.frame_rate, args.pose_rate)
    tracks = _centred(_check_durations(tracks, args.frame_rate), args.keep_offsets)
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
            tracks.append(_read_motion_file(str(found[0]), frame_rate, pose_rate))
        return name, tracks
    system = load_system(path, trust_pickle)  # once for all sentences
    return name, [system.predict(speech, frame_rate=frame_rate) for speech in audio]


def rating_kit(args):
    from .visualization import make_rating_kit

    check_frame_rate(args.frame_rate)
    if args.pose_rate is not None:
        check_frame_rate(args.pose_rate, "--pose-rate")
    missing = [p for p in args.audio if not os.path.isfile(p)]
    if missing:
        raise CommandError(f"audio file(s) not found: {', '.join(missing)}")
    from .visualization._rating import KIT_FILES

    inputs = [*args.audio, *(spec.partition("=")[2] for spec in args.system)]
    OutputFolder(args.output, overwrite=args.overwrite, inputs=inputs).check(KIT_FILES)
    systems = dict(
        _system_tracks(spec, args.audio, args.frame_rate, args.trust_pickle, args.pose_rate)
        for spec in args.system
    )
    if len(systems) != len(args.system):
        raise CommandError("two --system share a name")
    for k in range(len(args.audio)):
        sentence = _check_durations({n: t[k] for n, t in systems.items()}, args.frame_rate)
        sentence = _centred(sentence, args.keep_offsets)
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
    from .visualization import format_rating_results, mean_opinion_scores

    results = mean_opinion_scores(args.key, args.answers, exclude_failing=args.exclude_failing)
    print(format_rating_results(results))
    return 0
