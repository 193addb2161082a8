"""``headmotion score`` without ``--truth``: systems scored on their own speech."""

import sys

from .._files import OutputFolder
from .._progress import one_step
from ._common import CommandError, cache_folder, corpus_options, prediction_folders, take_of

__all__ = ["score_without_truth"]

#: The built-in models ``--builtin`` adds, and their rows' names.
BUILTIN_ROWS = {"natural": "builtin-natural", "energy-timed": "builtin-energy-timed"}


def _reference(args, frame_rate):
    """The reference population of ``--reference``: a corpus of real people's clips."""
    from ..datasets import load_corpus
    from ..features import speech_energy
    from ..metrics import reference_population

    options = {**corpus_options(args), "frame_rate": frame_rate, "center": "utterance"}
    with one_step(f"reading the reference population {args.reference}", enabled=not args.quiet):
        corpus = load_corpus(args.reference, **options)
        energy = [
            speech_energy(a, corpus.sr, frame_rate, len(h))
            for a, h in zip(corpus.audio, corpus.head)
        ]
    return reference_population(
        corpus.head, energy, frame_rate=frame_rate, source=f"the corpus {args.reference}"
    )


def _builtin_rows(speech_of, frame_rate, quiet):
    """The built-in models on every speech: ``{row: (ids, motion, energy)}``.

    ``speech_of`` maps each id to ``(source, energy)``; each clip's speech is read again
    from its source, one at a time.
    """
    from ..comparison._system_clips import clip_speech
    from ..systems import load_pretrained

    systems = {row: load_pretrained(model) for model, row in BUILTIN_ROWS.items()}
    rows = {row: (list(speech_of), [], [e for _, e in speech_of.values()]) for row in systems}
    with one_step(
        f"predicting {len(speech_of)} clips with the built-in models", enabled=not quiet
    ):
        for source, _ in speech_of.values():
            audio = clip_speech(source)
            for row, system in systems.items():
                rows[row][1].append(take_of(system, audio, None, frame_rate))
    return rows


def score_without_truth(args):
    """Read every system's clips, score them and the reference, write the report."""
    from ..comparison import truth_free_scores
    from ..comparison._system_clips import read_system_clips
    from ..comparison._truth_free_report import (
        TRUTH_FREE_FILES,
        format_truth_free,
        write_truth_free_report,
    )
    from ..metrics import reference_population

    folders = prediction_folders(args.predictions)
    inputs = [*folders.values(), *([args.reference] if args.reference else [])]
    OutputFolder(args.out, overwrite=args.overwrite, inputs=inputs).check(TRUTH_FREE_FILES)
    reference = reference_population()
    rate = float(reference.frame_rate)
    if args.reference:
        reference = _reference(args, rate)
    cache = cache_folder(args)
    motion, energy, ids, omitted, diversity = {}, {}, {}, {}, {}
    speech_of, n_tracked, n_cached = {}, 0, 0
    for name, folder in folders.items():
        if name in BUILTIN_ROWS.values() and args.builtin:
            raise CommandError(f"--predictions {name}=...: that name is --builtin's row")
        with one_step(f"reading {name} ({folder})", enabled=not args.quiet):
            clips = read_system_clips(
                folder,
                name=name,
                frame_rate=rate,
                crop=args.crop,
                largest_face=args.largest_face,
                cache=cache,
            )
        motion[name], energy[name], ids[name] = clips.motion, clips.energy, clips.ids
        diversity[name] = clips.diversity
        omitted[name] = clips.omitted
        n_tracked, n_cached = n_tracked + clips.n_tracked, n_cached + clips.n_from_cache
        for uid, source, loudness in zip(clips.ids, clips.speech, clips.energy):
            speech_of.setdefault(uid, (source, loudness))
    if args.builtin:
        for row, (row_ids, row_motion, row_energy) in _builtin_rows(
            speech_of, rate, args.quiet
        ).items():
            motion[row], energy[row], ids[row] = row_motion, row_energy, row_ids
    with one_step("scoring", enabled=not args.quiet):
        result = truth_free_scores(
            motion,
            energy=energy,
            frame_rate=rate,
            ids=ids,
            diversity=diversity,
            reference=reference,
            random_state=args.random_state,
        )
    result.omitted = {name: gone for name, gone in omitted.items() if gone}
    print(format_truth_free(result))
    if n_tracked or n_cached:
        print(
            f"\nvideos: {n_tracked} tracked, {n_cached} read from the cache ({cache})",
            file=sys.stderr,
        )
    for path in write_truth_free_report(result, args.out, overwrite=args.overwrite, inputs=inputs):
        print(f"wrote {path}")
    return 0


def truth_free_beside_the_truth(args, corpus, predictions, folders):
    """With ``--truth``: the truth-free figures of every system and of the truth itself.

    Each utterance's speech energy is read one utterance at a time from the corpus.
    """
    from ..comparison import truth_free_scores
    from ..comparison._truth_free_report import format_truth_free, write_truth_free_report
    from ..features import speech_energy

    rate = float(corpus.frame_rate)
    energy = [
        speech_energy(corpus.audio[i], corpus.sr, rate, len(corpus.head[i]))
        for i in range(len(corpus.head))
    ]
    motion = {"truth": list(corpus.head), **predictions}
    with one_step("truth-free figures", enabled=not args.quiet):
        result = truth_free_scores(
            motion,
            energy={name: energy for name in motion},
            frame_rate=rate,
            sr=corpus.sr,
            random_state=args.random_state,
        )
    print("\nWithout the truth, on each utterance's own speech:\n")
    print(format_truth_free(result))
    inputs = [args.truth, *folders.values()]
    for path in write_truth_free_report(
        result, args.out, overwrite=True, inputs=inputs, beside_a_truth=True
    ):
        print(f"wrote {path}")
