"""A blind rating test of head motion: a kit of clips with a web page, and its results."""

import csv
import hashlib
import itertools
import json
import os
import warnings
from importlib import resources
from numbers import Integral, Real
from pathlib import Path

import numpy as np
from scipy import stats
from sklearn.utils import Bunch, check_random_state

from .._compat import Interval, StrOptions, validate_params
from .._files import OutputFolder, atomic_output, raise_if_unreadable
from ._render import render_head_motion

KEY_COLUMNS = ("kit_id", "clip", "system", "sentence")
#: Optional key column: the clip a repeated clip (an attention check) repeats.
REPEAT_COLUMN = "repeat_of"
#: What a kit writes in its folder (the rest of the folder is never touched).
KIT_FILES = ("key.csv", "rating")
#: Name of the still-head low anchor's system in a kit.
STILL_ANCHOR = "anchor (still head)"
#: Largest difference between the two scores of a repeated clip that passes the check.
ATTENTION_TOLERANCE = 1
ANSWER_COLUMNS = ("kit_id", "rater", "task", "clip", "other_clip", "answer")
SCALE = ("bad", "poor", "fair", "good", "excellent")


def _check_systems(systems, audio):
    if not systems:
        raise ValueError("A rating kit needs at least one system.")
    for name, tracks in systems.items():
        if not str(name).strip():
            raise ValueError("System names must not be empty.")
        if len(tracks) != len(audio):
            raise ValueError(
                f"System {name!r} has {len(tracks)} track(s) for {len(audio)} sentence(s); "
                "give one track per audio file, in the same order."
            )
    for path in audio:
        raise_if_unreadable(path, "audio file")
        if not os.path.isfile(path):
            raise FileNotFoundError(f"Audio file not found: {os.fspath(path)!r}.")
    stems = [Path(p).stem for p in audio]
    if len(set(stems)) != len(stems):
        raise ValueError(f"Sentences need distinct file names, got {stems}.")


def _kit_pairs(key, systems, rng):
    """Blind A/B pairs: every two systems on every sentence, sides and order random."""
    by_sentence = {}
    for row in key:
        by_sentence.setdefault(row["sentence"], {})[row["system"]] = row["clip"]
    pairs = []
    for clips in by_sentence.values():
        for a, b in itertools.combinations(list(systems), 2):
            pair = [clips[a], clips[b]]
            pairs.append(pair if rng.random_sample() < 0.5 else pair[::-1])
    return [pairs[i] for i in rng.permutation(len(pairs))]


@validate_params(
    {
        "systems": [dict],
        "audio": ["array-like"],
        "directory": [str, os.PathLike],
        "frame_rate": [Interval(Real, 0, 1000, closed="right")],
        "pairs": ["boolean"],
        "size": [Interval(Integral, 32, 2048, closed="both")],
        "random_state": ["random_state"],
        "anchor": [StrOptions({"still"}), None],
        "repeats": [Interval(Integral, 0, None, closed="left")],
        "overwrite": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def make_rating_kit(
    systems,
    audio,
    directory,
    *,
    frame_rate=25.0,
    pairs=False,
    size=320,
    random_state=None,
    anchor=None,
    repeats=0,
    overwrite=False,
):
    """Write a blind rating test: clips of several systems, a web page, a hidden key.

    For every sentence and system, a clip of the animated head with the sentence's
    speech is rendered (:func:`render_head_motion`); the clips get blind names
    (``clip_000.mp4``, ...) in a random order, and the page shows them (and the pairs)
    to every rater in an order of their own, recorded in the answers' ``position``
    column. ``<directory>/rating/`` (the page
    ``index.html`` and ``clips/``) is what raters get: the page plays each clip and
    collects a 1-5 score (1 bad ... 5 excellent, the mean-opinion-score scale), and with
    ``pairs=True`` also an A/B preference between every two systems on each sentence,
    and saves the answers as a CSV download. ``<directory>/key.csv`` says which system
    made each clip: keep it back. :func:`mean_opinion_scores` (or ``headmotion
    rating-results``) reads the answers against it. The kit is written whole or not at
    all.

    Parameters
    ----------
    systems : dict
        ``{name: [track per sentence]}``, each track (n_frames, 3) pitch, yaw, roll in
        degrees at ``frame_rate``, e.g. the recorded motion and two systems'
        predictions.
    audio : list of str or path-like
        One speech file per sentence, in the order of the tracks.
    directory : str or path-like
        Folder to create (it must not exist, or be empty, unless ``overwrite``).
    frame_rate : float, default=25.0
        Frame rate of the tracks and the clips.
    pairs : bool, default=False
        Add the pairwise preference questions (needs two systems or more).
    size : int, default=320
        Width and height of the clips in pixels.
    random_state : int, RandomState instance or None, default=None
        Order of the clips, sides of the pairs and the repeated clips.
    anchor : {"still"}, default=None
        Add a low anchor: ``"still"`` is a system of its own (named
        ``"anchor (still head)"``), the head not moving at all, rated like the others. A
        hidden reference is simply the recorded motion given as one of ``systems``.
    repeats : int, default=0
        Attention checks: this many clips (drawn at random) appear a second time under
        another blind name. :func:`mean_opinion_scores` reports, per rater, whether the
        two scores of each repeated clip are within one point, and leaves the repeats
        out of the mean scores.
    overwrite : bool, default=False
        Replace a kit that the package wrote in ``directory`` before: its ``key.csv``
        and ``rating/`` folder, each written whole before it replaces the old one.
        Other files in the folder are never touched, and a non-empty folder that the
        package did not write (no manifest, see the page on model files and your
        recordings) is refused even with it.

    Returns
    -------
    Bunch
        ``page`` (path of index.html), ``key`` (path of key.csv), ``kit_id``,
        ``n_clips``, ``n_pairs``.

    Examples
    --------
    >>> from sklearn_headmotion import load_pretrained
    >>> from sklearn_headmotion.visualization import make_rating_kit
    >>> systems = {"natural": load_pretrained("natural"), "still": load_pretrained("energy-timed")}
    >>> make_rating_kit(systems, ["a.wav", "b.wav"], "kit/", random_state=0)  # doctest: +SKIP
    """
    audio = [os.fspath(p) for p in audio]
    _check_systems(systems, audio)
    if anchor == "still":
        if STILL_ANCHOR in systems:
            raise ValueError(f"A system is already named {STILL_ANCHOR!r}.")
        first = next(iter(systems.values()))
        systems = {**systems, STILL_ANCHOR: [np.zeros_like(np.asarray(t)) for t in first]}
    if pairs and len(systems) < 2:
        raise ValueError("Pairwise preferences need at least two systems.")
    target = Path(directory)
    folder = OutputFolder(target, overwrite=overwrite, inputs=audio)
    folder.check(KIT_FILES)
    rng = check_random_state(random_state)
    jobs = [(s, k) for s in systems for k in range(len(audio))]
    order = rng.permutation(len(jobs))
    key = [
        {
            "clip": f"clip_{rank:03d}.mp4",
            "system": str(jobs[j][0]),
            "sentence": Path(audio[jobs[j][1]]).stem,
            "_job": jobs[j],
        }
        for rank, j in enumerate(order)
    ]
    if repeats > len(key):
        raise ValueError(f"repeats={repeats} but the kit has only {len(key)} clips to repeat.")
    for n, original in enumerate(rng.choice(len(key), size=repeats, replace=False)):
        row = key[original]
        key.append({**row, "clip": f"clip_{len(order) + n:03d}.mp4", REPEAT_COLUMN: row["clip"]})
    digest = hashlib.sha256(
        json.dumps([[r["clip"], r["system"], r["sentence"]] for r in key]).encode()
        + str(rng.randint(2**31)).encode()
    )
    kit_id = digest.hexdigest()[:12]
    originals = [row for row in key if REPEAT_COLUMN not in row]
    kit_pairs = _kit_pairs(originals, systems, rng) if pairs else []
    # The kit's own entries, each written whole before any replaces the old one: the
    # rating folder (clips and page), then the key.
    with folder.new_folder("rating") as partial:
        (Path(partial) / "clips").mkdir()
        for row in key:
            system, k = row["_job"]
            render_head_motion(
                {"": systems[system][k]},
                Path(partial) / "clips" / row["clip"],
                frame_rate,
                audio=audio[k],
                size=size,
            )
        page = {"kit_id": kit_id, "clips": [r["clip"] for r in key], "pairs": kit_pairs}
        page["scale"] = list(SCALE)
        template = resources.files(__package__).joinpath("_rating_page.html").read_text()
        html = template.replace("__KIT_JSON__", json.dumps(page).replace("</", "<\\/"))
        (Path(partial) / "index.html").write_text(html, encoding="utf-8")
        with atomic_output(folder.claim("key.csv"), overwrite=True) as key_file:
            _write_key(key_file, kit_id, key)
    return Bunch(
        page=target / "rating" / "index.html",
        key=target / "key.csv",
        kit_id=kit_id,
        n_clips=len(key),
        n_pairs=len(kit_pairs),
    )


def _write_key(path, kit_id, key):
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow([*KEY_COLUMNS, REPEAT_COLUMN])
        for row in key:
            writer.writerow(
                [kit_id, row["clip"], row["system"], row["sentence"], row.get(REPEAT_COLUMN, "")]
            )


def _read_rows(path, columns, what):
    raise_if_unreadable(path, what.lower())
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{what} not found: {os.fspath(path)!r}.")
    try:
        # utf-8-sig: a byte-order mark (spreadsheets write one) is accepted.
        with open(path, newline="", encoding="utf-8-sig") as handle:
            reader = csv.DictReader(handle)
            missing = set(columns) - set(reader.fieldnames or ())
            if missing:
                raise ValueError(
                    f"{os.fspath(path)!r} is not a rating-kit {what.lower()}: it lacks the "
                    f"column(s) {sorted(missing)} (expected {', '.join(columns)})."
                )
            return list(reader)
    except UnicodeDecodeError as err:
        raise ValueError(
            f"{os.fspath(path)!r} is not UTF-8 text (byte {err.start}): not a rating-kit "
            f"{what.lower()}, or saved in another encoding."
        ) from err


def _read_key(path):
    rows = _read_rows(path, KEY_COLUMNS, "Key file")
    kit_ids = {r["kit_id"] for r in rows}
    if len(kit_ids) != 1:
        raise ValueError(f"{os.fspath(path)!r}: expected one kit_id, found {sorted(kit_ids)}.")
    clips = {r["clip"]: r for r in rows}
    for line, row in enumerate(rows, start=2):
        repeated = row.get(REPEAT_COLUMN) or ""
        if repeated and repeated not in clips:
            raise ValueError(
                f"{os.fspath(path)!r}, line {line}: {row['clip']!r} repeats {repeated!r}, "
                "which is not in the key."
            )
    return kit_ids.pop(), clips


def _read_answers(path, kit_id, clips, answered):
    """Add one file's answers to ``answered``: (rater, question) -> (answer, where).

    The rule: one answer per rater and question. The same answer given again (a
    repeated row, the same file twice) counts once; two different answers are an error
    that names both rows.
    """
    rows = _read_rows(path, ANSWER_COLUMNS, "Answers file")
    name = os.fspath(path)
    if not rows:
        warnings.warn(
            f"{name!r} has the answer columns but no answers (a page downloaded before any "
            "answer?): it is left out, and counts no rater.",
            UserWarning,
            stacklevel=3,
        )
    for line, row in enumerate(rows, start=2):
        where = f"{name!r}, line {line}"
        rater = row["rater"].strip()
        if not rater:
            raise ValueError(f"{where}: the rater column is empty.")
        if row["kit_id"] != kit_id:
            raise ValueError(
                f"{where}: answers to kit {row['kit_id']!r}, but the key is "
                f"for kit {kit_id!r}: an answers file from another kit."
            )
        for column in ("clip", "other_clip") if row["task"] == "pair" else ("clip",):
            if row[column] not in clips:
                raise ValueError(f"{where}: clip {row[column]!r} is not in the key.")
        if row["task"] == "score":
            if row["answer"] not in {"1", "2", "3", "4", "5"}:
                raise ValueError(f"{where}: score {row['answer']!r} is not 1, 2, 3, 4 or 5.")
            question = ("score", row["clip"])
        elif row["task"] == "pair":
            pair = (row["clip"], row["other_clip"])
            if pair[0] == pair[1]:
                raise ValueError(f"{where}: a pair of clip {pair[0]!r} with itself.")
            if row["answer"] not in pair:
                raise ValueError(
                    f"{where}: the preferred clip {row['answer']!r} is neither of the pair {pair}."
                )
            question = ("pair", tuple(sorted(pair)))
        else:
            raise ValueError(f"{where}: unknown task {row['task']!r}.")
        earlier = answered.get((rater, question))
        if earlier is not None and earlier[0] != row["answer"]:
            raise ValueError(
                f"rater {rater!r} answered {question[0]} {question[1]} twice, differently: "
                f"{earlier[0]!r} at {earlier[1]} and {row['answer']!r} at {where}."
            )
        answered.setdefault((rater, question), (row["answer"], where))


def _tally(answered, clips):
    """Scores ``[(system, score)]`` and preferences ``[(winner, loser)]``, one per answer.

    Repeated clips (attention checks) are left out of the scores.
    """
    scores, preferences = [], []
    for (_, (task, subject)), (answer, _) in answered.items():
        if task == "score":
            if not clips[subject].get(REPEAT_COLUMN):
                scores.append((clips[subject]["system"], int(answer)))
        else:
            loser = subject[1] if answer == subject[0] else subject[0]
            preferences.append((clips[answer]["system"], clips[loser]["system"]))
    return scores, preferences


def _rater_checks(answered, clips):
    """Per rater: scores given, agreement with the other raters, attention checks."""
    by_rater = {}
    for (rater, (task, subject)), (answer, _) in answered.items():
        if task == "score":
            by_rater.setdefault(rater, {})[subject] = int(answer)
    rows = []
    for rater, given in sorted(by_rater.items()):
        originals = {c: v for c, v in given.items() if not clips[c].get(REPEAT_COLUMN)}
        checks = [
            abs(v - given[clips[c][REPEAT_COLUMN]]) <= ATTENTION_TOLERANCE
            for c, v in given.items()
            if clips[c].get(REPEAT_COLUMN) and clips[c][REPEAT_COLUMN] in given
        ]
        mine, others = [], []
        for clip, value in originals.items():
            rest = [s[clip] for r, s in by_rater.items() if r != rater and clip in s]
            if rest:
                mine.append(value)
                others.append(np.mean(rest))
        agreement = None
        if len(mine) >= 3 and np.ptp(mine) > 0 and np.ptp(others) > 0:
            agreement = float(np.corrcoef(mine, others)[0, 1])
        rows.append(
            dict(
                rater=rater,
                n_scores=len(originals),
                agreement=agreement,
                attention_checks=len(checks),
                attention_passed=None if not checks else all(checks),
            )
        )
    return rows


def _mean_interval(values, confidence):
    values = np.asarray(values, dtype=float)
    mean = float(values.mean())
    if len(values) < 2:
        return mean, None, None
    half = stats.t.ppf(0.5 + confidence / 2, len(values) - 1) * stats.sem(values)
    return mean, float(mean - half), float(mean + half)


def _wilson(wins, n, confidence):
    z = stats.norm.ppf(0.5 + confidence / 2)
    rate = wins / n
    centre = (rate + z**2 / (2 * n)) / (1 + z**2 / n)
    half = z * np.sqrt(rate * (1 - rate) / n + z**2 / (4 * n**2)) / (1 + z**2 / n)
    return float(rate), float(centre - half), float(centre + half)


@validate_params(
    {
        "key": [str, os.PathLike],
        "answers": ["array-like"],
        "confidence_level": [Interval(Real, 0, 1, closed="neither")],
        "exclude_failing": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def mean_opinion_scores(key, answers, *, confidence_level=0.95, exclude_failing=False):
    """Mean opinion score per system and pairwise preference rates of a rating test.

    Parameters
    ----------
    key : str or path-like
        The kit's ``key.csv`` (see :func:`make_rating_kit`).
    answers : list of str or path-like
        Answers files downloaded from the kit's page, any number of raters.
    confidence_level : float, default=0.95
        Level of the intervals: Student's t interval of each mean score over its
        ratings, Wilson's interval of each preference rate.
    exclude_failing : bool, default=False
        Leave out every answer of the raters who failed an attention check (a repeated
        clip scored more than one point apart).

    Returns
    -------
    Bunch
        ``scores``: list of dicts ``system, n_ratings, mos, low, high`` (best first;
        ``low``/``high`` None with fewer than 2 ratings); ``preferences``: list of dicts
        ``system, other, n, rate, low, high`` (how often ``system`` was preferred to
        ``other``); ``n_raters`` (distinct names in the rater column that answered);
        ``raters``: list of dicts ``rater, n_scores, agreement`` (Pearson's r of the
        rater's scores with the other raters' mean score of the same clips; None with
        fewer than 3 shared clips), ``attention_checks`` (repeated clips scored twice),
        ``attention_passed`` (None without checks) and ``excluded``. One answer counts
        per rater and question: repeated identical answers (a row twice, a file given
        twice) count once, different ones are an error. Repeated clips count only as
        attention checks, not in the scores.

    Examples
    --------
    >>> from sklearn_headmotion.visualization import format_rating_results, mean_opinion_scores
    >>> results = mean_opinion_scores("kit/key.csv", ["answers_ann.csv"])  # doctest: +SKIP
    >>> print(format_rating_results(results))  # doctest: +SKIP
    """
    answers = list(answers)
    if not answers:
        raise ValueError("No answers file given.")
    kit_id, clips = _read_key(key)
    answered = {}
    for path in answers:
        _read_answers(path, kit_id, clips, answered)
    if not answered:
        shown = ", ".join(repr(os.fspath(p)) for p in answers)
        raise ValueError(f"No answers in {shown}: nothing to score.")
    raters = _rater_checks(answered, clips)
    failing = {r["rater"] for r in raters if r["attention_passed"] is False}
    for row in raters:
        row["excluded"] = exclude_failing and row["rater"] in failing
    if exclude_failing:
        answered = {k: v for k, v in answered.items() if k[0] not in failing}
    scores, preferences = _tally(answered, clips)
    systems = sorted({row["system"] for row in clips.values()})
    score_rows = []
    for system in systems:
        values = [v for s, v in scores if s == system]
        if values:
            mos, low, high = _mean_interval(values, confidence_level)
            score_rows.append(
                dict(system=system, n_ratings=len(values), mos=mos, low=low, high=high)
            )
    score_rows.sort(key=lambda r: -r["mos"])
    preference_rows = []
    for a, b in itertools.combinations(systems, 2):
        wins = sum(1 for w, lose in preferences if (w, lose) == (a, b))
        n = wins + sum(1 for w, lose in preferences if (w, lose) == (b, a))
        if n:
            rate, low, high = _wilson(wins, n, confidence_level)
            preference_rows.append(dict(system=a, other=b, n=n, rate=rate, low=low, high=high))
    n_raters = len({rater for rater, _ in answered})
    return Bunch(scores=score_rows, preferences=preference_rows, n_raters=n_raters, raters=raters)


@validate_params({"results": [dict]}, prefer_skip_nested_validation=True)
def format_rating_results(results):
    """The results of :func:`mean_opinion_scores` as a Markdown table.

    Parameters
    ----------
    results : Bunch
        What :func:`mean_opinion_scores` returns.

    Returns
    -------
    str
        One table of mean opinion scores, and one of preferences when there are any.

    Examples
    --------
    >>> from sklearn_headmotion.visualization import format_rating_results, mean_opinion_scores
    >>> results = mean_opinion_scores("kit/key.csv", ["answers_ann.csv"])  # doctest: +SKIP
    >>> print(format_rating_results(results))  # doctest: +SKIP
    """

    def interval(low, high, digits):
        return "-" if low is None else f"[{low:.{digits}f}, {high:.{digits}f}]"

    def cell(name):  # a system name cannot break the table
        return " ".join(str(name).split()).replace("|", "\\|")

    lines = [
        f"Mean opinion score ({results.n_raters} rater(s)); 95% intervals",
        "",
        "| system | ratings | MOS | interval |",
        "|---|---:|---:|---|",
    ]
    for r in results.scores:
        lines.append(
            f"| {cell(r['system'])} | {r['n_ratings']} | {r['mos']:.2f} | "
            f"{interval(r['low'], r['high'], 2)} |"
        )
    if results.get("raters"):
        lines += ["", "| rater | scores | agreement | attention checks |", "|---|---:|---:|---|"]
        for r in results.raters:
            agreement = "-" if r["agreement"] is None else f"{r['agreement']:+.2f}"
            checks = (
                "-"
                if r["attention_passed"] is None
                else (
                    f"{'passed' if r['attention_passed'] else 'FAILED'} ({r['attention_checks']})"
                )
            )
            checks += " (excluded)" if r.get("excluded") else ""
            lines.append(f"| {cell(r['rater'])} | {r['n_scores']} | {agreement} | {checks} |")
    if results.preferences:
        lines += [
            "",
            "| preferred | over | answers | rate | interval |",
            "|---|---|---:|---:|---|",
        ]
        for r in results.preferences:
            lines.append(
                f"| {cell(r['system'])} | {cell(r['other'])} | {r['n']} | {r['rate']:.0%} | "
                f"{interval(r['low'] * 100, r['high'] * 100, 0)} |"
            )
    return "\n".join(lines)
