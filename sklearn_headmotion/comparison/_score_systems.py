"""Systems scored from their output folders, as ``headmotion score`` scores them.

:func:`score_systems` is the whole of ``headmotion score`` but the printing: it reads
each system's folder (pose files or videos, each with its speech), adds the built-in
models' rows if asked, builds the reference population from a real corpus if one is
given, and scores every system on its own speech (the truth-free figures); with a
truth, it also scores the systems against it as :func:`score_predictions` does, and
the truth's own truth-free figures come beside theirs. :func:`write_scores` writes
what it returns, the files the command writes.
"""

import os
from numbers import Integral

from sklearn.utils import Bunch

from .._compat import Interval, StrOptions, validate_params
from .._progress import one_step

__all__ = ["AS_TRACKED", "BUILTIN_ROWS", "MEASURED", "score_systems", "write_scores"]

#: The built-in models that ``builtin=True`` adds, and their rows' names.
BUILTIN_ROWS = {"natural": "builtin-natural", "energy-timed": "builtin-energy-timed"}


#: How a row's motion was measured: from videos through the tracker, from pose files as
#: they are, from pose files with the tracker's effect applied, or from a folder of both.
MEASURED = ("video", "pose", "as tracked", "video and pose")
#: The suffix of a pose-file row scored as the tracker would have measured it.
AS_TRACKED = " as tracked"


def _reference_of(corpus, frame_rate, source):
    """The reference population of a corpus of real people's clips, one entry per speaker."""
    from ..features import speech_energy
    from ..metrics import reference_population

    energy = [
        speech_energy(a, corpus.sr, frame_rate, len(h)) for a, h in zip(corpus.audio, corpus.head)
    ]
    return reference_population(
        corpus.head, energy, frame_rate=frame_rate, speakers=corpus.get("speakers"), source=source
    )


def _measured(videos):
    """``"video"`` when every clip of a system was tracked, ``"pose"`` when none was."""
    if all(videos):
        return "video"
    return "pose" if not any(videos) else "video and pose"


def _pairs_on_equal_terms(measured):
    """Every two rows, but a pose file's row as it is never beside a row as tracked."""
    names = list(measured)
    return [
        (a, b)
        for i, a in enumerate(names)
        for b in names[i + 1 :]
        if {measured[a], measured[b]} != {"pose", "as tracked"}
    ]


def _add_as_tracked(motion, energy, ids, measured, frame_rate, random_state):
    """Beside every pose-file row, the same motion as the tracker would have measured it."""
    from ..metrics import as_tracked

    for name in [n for n, kind in measured.items() if kind == "pose"]:
        row = name + AS_TRACKED
        motion[row] = as_tracked(motion[name], frame_rate=frame_rate, random_state=random_state)
        energy[row], ids[row], measured[row] = energy[name], ids[name], "as tracked"


def _builtin_rows(speech_of, frame_rate, verbose):
    """The built-in models on every speech: ``{row: (ids, motion, energy)}``.

    ``speech_of`` maps each id to ``(source, energy)``; each clip's speech is read again
    from its source, one at a time.
    """
    from ..systems import load_pretrained
    from ._system_outputs import clip_speech

    systems = {row: load_pretrained(model) for model, row in BUILTIN_ROWS.items()}
    rows = {row: (list(speech_of), [], [e for _, e in speech_of.values()]) for row in systems}
    message = f"predicting {len(speech_of)} clips with the built-in models"
    with one_step(message, enabled=verbose > 0):
        for source, _ in speech_of.values():
            audio = clip_speech(source)
            for row, system in systems.items():
                rows[row][1].append(system.take(audio, frame_rate=frame_rate))
    return rows


def _clips_of(systems, frame_rate, *, crop, largest_face, cache, verbose):
    """Every system's clips, read from its folder (:func:`read_system_clips`)."""
    from ._system_outputs import read_system_clips

    clips = {}
    for name, folder in systems.items():
        with one_step(f"reading {name} ({folder})", enabled=verbose > 0):
            clips[name] = read_system_clips(
                folder,
                name=name,
                frame_rate=frame_rate,
                crop=crop,
                largest_face=largest_face,
                cache=cache,
            )
    return clips


def _without_truth(
    systems, *, builtin, tracker_rows, reference, crop, largest_face, cache, random_state,
    verbose,
):  # fmt: skip
    from ..metrics import reference_population
    from ._truth_free import truth_free_scores

    population = reference_population()
    rate = float(population.frame_rate)
    if reference is not None:
        with one_step("the reference population", enabled=verbose > 0):
            population = _reference_of(reference, rate, reference.get("source", "a corpus"))
    clips = _clips_of(
        systems, rate, crop=crop, largest_face=largest_face, cache=cache, verbose=verbose
    )
    motion = {name: c.motion for name, c in clips.items()}
    energy = {name: c.energy for name, c in clips.items()}
    ids = {name: c.ids for name, c in clips.items()}
    speech_of = {}
    for c in clips.values():
        for uid, source, loudness in zip(c.ids, c.speech, c.energy):
            speech_of.setdefault(uid, (source, loudness))
    measured = {name: _measured(c.videos) for name, c in clips.items()}
    if builtin:
        for row, (row_ids, row_motion, row_energy) in _builtin_rows(
            speech_of, rate, verbose
        ).items():
            motion[row], energy[row], ids[row] = row_motion, row_energy, row_ids
            measured[row] = "pose"
    if tracker_rows:
        _add_as_tracked(motion, energy, ids, measured, rate, random_state)
    with one_step("scoring", enabled=verbose > 0):
        result = truth_free_scores(
            motion,
            energy=energy,
            frame_rate=rate,
            ids=ids,
            diversity={name: c.diversity for name, c in clips.items()},
            reference=population,
            pairs=_pairs_on_equal_terms(measured),
            random_state=random_state,
        )
    for row in result.rows:
        row["measured"] = measured[row["system"]]
    result.omitted = {name: c.omitted for name, c in clips.items() if c.omitted}
    result.n_tracked = sum(c.n_tracked for c in clips.values())
    result.n_from_cache = sum(c.n_from_cache for c in clips.values())
    result.against_truth = None
    return result


def _with_truth(systems, truth, *, center, evaluation, folds, crop, largest_face, cache,
                n_jobs, random_state, verbose):  # fmt: skip
    from ..features import speech_energy
    from ._run import score_predictions
    from ._system_outputs import read_predictions
    from ._truth_free import truth_free_scores

    predictions = {
        name: read_predictions(
            folder,
            truth,
            center=center,
            name=name,
            cache=cache,
            crop=crop,
            largest_face=largest_face,
        )  # fmt: skip
        for name, folder in systems.items()
    }
    against_truth = score_predictions(
        truth,
        predictions,
        evaluation=evaluation,
        folds=folds,
        cache=cache,
        n_jobs=n_jobs,
        random_state=random_state,
        verbose=verbose,
    )
    rate = float(truth.frame_rate)
    # Each utterance's speech energy, read one utterance at a time from the corpus.
    energy = [
        speech_energy(truth.audio[i], truth.sr, rate, len(truth.head[i]))
        for i in range(len(truth.head))
    ]
    motion = {"truth": list(truth.head), **predictions}
    with one_step("truth-free figures", enabled=verbose > 0):
        result = truth_free_scores(
            motion,
            energy={name: energy for name in motion},
            frame_rate=rate,
            sr=truth.sr,
            random_state=random_state,
        )
    result.omitted, result.n_tracked, result.n_from_cache = {}, 0, 0
    result.against_truth = against_truth
    return result


@validate_params(
    {
        "systems": [dict],
        "builtin": ["boolean"],
        "tracker_rows": ["boolean"],
        "reference": [Bunch, None],
        "truth": [Bunch, None],
        "center": [StrOptions({"utterance"}), None],
        "evaluation": [StrOptions({"cross-validation", "split"})],
        "folds": [Interval(Integral, 2, None, closed="left"), StrOptions({"speakers"}), None],
        "cache": [str, os.PathLike, None],
        "crop": [tuple, None],
        "largest_face": ["boolean"],
        "n_jobs": [Integral, None],
        "random_state": ["random_state"],
        "verbose": ["verbose"],
    },
    prefer_skip_nested_validation=True,
)
def score_systems(
    systems,
    *,
    builtin=False,
    tracker_rows=True,
    reference=None,
    truth=None,
    center=None,
    evaluation="cross-validation",
    folds=None,
    cache=None,
    crop=None,
    largest_face=False,
    n_jobs=None,
    random_state=0,
    verbose=0,
):
    """Score systems from their output folders, each on its own speech.

    Each folder holds a system's output, one clip per speech: pose files (any format
    the package reads, each with its speech beside it, ``<id>.wav``) or videos with
    their sound track (tracked as ``headmotion extract`` tracks them). Every system is
    scored on its own speech with the truth-free figures (speech coupling above chance,
    amplitude, rhythm, stillness, take diversity), beside a reference population of
    real people and with bootstrap intervals; systems that rendered the same speech are
    paired. With a ``truth``, the folders hold predictions of its utterances and are
    also scored against it (:func:`score_predictions`), and the truth's own truth-free
    figures come first.

    Parameters
    ----------
    systems : dict of str to str or path-like
        Name -> the system's folder.
    builtin : bool, default=False
        Add the built-in models' rows (``builtin-natural``, ``builtin-energy-timed``),
        predicted from every clip's speech. Not with ``truth``.
    tracker_rows : bool, default=True
        Beside every row of pose files (the built-in rows among them), score the same
        motion as the video tracker would have measured it
        (:func:`~sklearn_headmotion.metrics.as_tracked`), in a row ``<name> as
        tracked``: the real people of the reference, and any system's videos, were
        measured through the tracker. Without ``truth`` only (ignored with one).
    reference : Bunch, default=None
        A corpus of real people (:func:`~sklearn_headmotion.datasets.load_corpus`, at
        the reference population's 25 frames/s, each clip centred) to build the
        reference population from; its ``source`` field, if any, names it. None: the
        package's own population. Not with ``truth``.
    truth : Bunch, default=None
        A corpus (:func:`~sklearn_headmotion.datasets.load_corpus`) whose utterances
        the folders predict, to score against as well.
    center : {None, "utterance"}, default=None
        With ``truth``: centre each prediction on its own mean pose, as the corpus.
    evaluation : {"cross-validation", "split"}, default="cross-validation"
        With ``truth``: how the references are fitted (:func:`score_predictions`).
    folds : int >= 2, "speakers" or None, default=None
        With ``truth``: the cross-validation's folds.
    cache : str or path-like, default=None
        The cache folder (features of the truth, tracked videos); None computes and
        tracks everything anew.
    crop : tuple of int, default=None
        ``(x, y, width, height)``: track only that panel of each video.
    largest_face : bool, default=False
        Track the largest face of each frame where there are several.
    n_jobs : int, default=None
        Worker processes for the scoring against a truth.
    random_state : int, RandomState instance or None, default=0
        Seeds the bootstrap resamples (and the fits against a truth).
    verbose : int, default=0
        Progress on standard error: 0 none, 1 a line per step.

    Returns
    -------
    result : Bunch
        :func:`truth_free_scores`'s fields (``rows``: one mapping per system, as
        ``results.json`` holds them, with ``measured``: one of :data:`MEASURED`, without
        a truth; ``reference``, ``differences``, ``frame_rate``),
        and ``omitted`` (name -> the clips left out, with why), ``n_tracked`` and
        ``n_from_cache`` (videos tracked now, and read from the cache),
        ``against_truth`` (:func:`score_predictions`'s result, or None without a
        truth).

    Raises
    ------
    ValueError
        A folder without clips or with a clip without speech, a system named like a
        built-in row, ``builtin`` or ``reference`` with a ``truth`` (each named).

    See Also
    --------
    write_scores : Write the result as ``headmotion score`` does.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import soundfile
    >>> from sklearn_headmotion import make_talking_head_corpus as make_corpus
    >>> from sklearn_headmotion.comparison import score_systems
    >>> from sklearn_headmotion.datasets import write_head_csv
    >>> corpus = make_corpus(n_utterances=4, duration=(3, 4), random_state=0)
    >>> folder = tempfile.TemporaryDirectory()
    >>> for uid, audio, head in zip(corpus.utterance_ids, corpus.audio, corpus.head):
    ...     write_head_csv(Path(folder.name) / f"{uid}.csv", head, corpus.frame_rate)
    ...     soundfile.write(Path(folder.name) / f"{uid}.wav", audio, corpus.sr)
    >>> result = score_systems({"recorded": folder.name}, random_state=0)
    >>> [row["system"] for row in result.rows], result.rows[0]["n_clips"]
    (['recorded', 'recorded as tracked'], 4)
    >>> result.rows[0]["verdicts"]["amplitude"]["position"] in ("inside", "below", "above")
    True
    >>> folder.cleanup()
    """
    if not systems:
        raise ValueError("No system to score: give at least one name -> folder.")
    clashes = [name for name in systems if builtin and name in BUILTIN_ROWS.values()]
    if clashes:
        raise ValueError(f"the system name {clashes[0]!r} is the built-in row's")
    if truth is None:
        return _without_truth(
            systems,
            builtin=builtin,
            tracker_rows=tracker_rows,
            reference=reference,
            crop=crop,
            largest_face=largest_face,
            cache=cache,
            random_state=random_state,
            verbose=verbose,
        )
    for given, what in ((builtin, "builtin=True"), (reference is not None, "a reference")):
        if given:
            raise ValueError(f"{what} is for scoring without a truth (on each clip's own speech)")
    return _with_truth(
        systems,
        truth,
        center=center,
        evaluation=evaluation,
        folds=folds,
        crop=crop,
        largest_face=largest_face,
        cache=cache,
        n_jobs=n_jobs,
        random_state=random_state,
        verbose=verbose,
    )


@validate_params(
    {
        "result": [Bunch],
        "out_dir": [str, os.PathLike],
        "overwrite": ["boolean"],
        "inputs": ["array-like"],
    },
    prefer_skip_nested_validation=True,
)
def write_scores(result, out_dir, *, overwrite=False, inputs=()):
    """Write :func:`score_systems`'s result as ``headmotion score`` does.

    Without a truth: ``truth_free.md``, ``truth_free.csv``, ``results.json`` and the
    coupling-against-amplitude figure. With one: the report against the truth
    (:func:`write_report`'s files, its ``results.json``) and the truth-free files beside
    it, their JSON as ``truth_free.json``.

    Parameters
    ----------
    result : Bunch
        From :func:`score_systems`.
    out_dir : str or path-like
        The report's folder (created with its parents where missing).
    overwrite : bool, default=False
        Replace the files a report wrote there before.
    inputs : list of str or path-like, default=()
        The folders read, never written into.

    Returns
    -------
    paths : list of str
        The files written (the figures only where matplotlib is installed).

    Examples
    --------
    >>> from sklearn_headmotion.comparison import score_systems, write_scores
    >>> result = score_systems({"mine": "my_outputs/"})  # doctest: +SKIP
    >>> write_scores(result, "scores/", inputs=["my_outputs/"])  # doctest: +SKIP
    """
    from ._report import write_report, write_truth_free_report

    if result.get("against_truth") is None:
        return write_truth_free_report(result, out_dir, overwrite=overwrite, inputs=inputs)
    written = write_report(result.against_truth, out_dir, overwrite=overwrite)
    return written + write_truth_free_report(
        result, out_dir, overwrite=True, inputs=inputs, beside_a_truth=True
    )
