"""Where a corpus's files are: the folder layouts :func:`load_corpus` reads, and presets.

A layout turns a folder into a list of utterances, each an id, an audio file, a pose
file and a speaker:

- ``"flat"``: ``<id>.wav`` beside ``<id>.csv`` (or ``.bvh``) in one folder, speakers from
  its ``speakers.csv``; with ``recursive=True`` every folder below it too (ids are then
  the paths below the root, ``sub/<id>``; a folder without ``speakers.csv`` is one
  speaker named by its path);
- ``"sibling"``: ``wav/<id>.wav`` beside ``bvh/<id>.bvh``, ``pose_csv/<id>.csv`` or
  ``csv/<id>.csv`` (the GENEA Challenge 2022 and 2023 ``trn``/``val`` folders, and their
  ``main-agent``/``interloctr`` folders; a 2023 split's folder reads its ``main-agent/``),
  speakers from its ``speakers.csv`` or else the split's GENEA ``metadata.csv``;
- ``"speakers"``: one sub-folder per speaker, named by it, each flat (BEAT).
"""

import csv
import os
from pathlib import Path

import numpy as np

from ..exceptions import CorpusError
from ._io import is_pose_table, read_text_lines

__all__ = ["CORPUS_PRESETS", "LAYOUTS", "SPEAKERS_FILE", "find_utterances"]

#: A folder's index of each utterance's speaker (``utterance_id,speaker``), not a pose file.
SPEAKERS_FILE = "speakers.csv"

AUDIO_SUFFIXES = (".wav", ".flac", ".ogg")
#: Pose files: the package's, and the talking-head generators'.
POSE_SUFFIXES = (".csv", ".bvh", ".pkl", ".npy", ".mat")
LAYOUTS = ("flat", "sibling", "speakers")
#: The pose folders of a sibling layout, in the order they are looked for.
SIBLING_POSE_FOLDERS = ("bvh", "pose_csv", "csv")

#: The corpora's own conventions, as ``load_corpus(..., preset=NAME)`` defaults. Each
#: reads the head joint relative to the upper spine, so that the neck's rotation (which
#: carries much of a real head's motion) is part of it. The up axis is left to each
#: file's skeleton (the corpora are Y-up as distributed; a take converted to Z-up is
#: read as Z-up, see :func:`~sklearn_headmotion.datasets.read_bvh`).
CORPUS_PRESETS = {
    # BEAT (Liu et al. 2022, ECCV): beat_english_v0.2.1/<speaker>/<id>.wav and <id>.bvh,
    # Vicon motion capture at 120 frames/s, Y-up; Hips, Spine..Spine3, Neck, Neck1, Head.
    "beat": {"layout": "speakers", "joint": "Head", "relative_to": "Spine3", "up_axis": None},
    # GENEA Challenge 2022/2023 (Talking With Hands 16.2M, Lee et al. 2019):
    # trn/wav/ and trn/bvh/ (2023: trn/main-agent/ and trn/interloctr/), 30 frames/s,
    # Y-up; b_spine3, b_neck0, b_head.
    "genea": {"layout": "sibling", "joint": "b_head", "relative_to": "b_spine3", "up_axis": None},
    # ZEGGS (Ghorbani et al. 2023): data/clean/<id>.wav and <id>.bvh of one speaker,
    # 60 frames/s, Y-up; Spine3, Neck, Neck1, Head.
    "zeggs": {"layout": "flat", "joint": "Head", "relative_to": "Spine3", "up_axis": None},
}


def _data_files(folder):
    """The audio and pose files directly in ``folder``: two dicts stem -> path."""
    audio, pose = {}, {}
    for p in sorted(folder.iterdir()):
        suffix = p.suffix.lower()
        if p.is_dir() or suffix not in AUDIO_SUFFIXES + POSE_SUFFIXES:
            continue  # a folder named like a data file (sub.wav) is not one
        if not p.is_file():
            raise CorpusError(
                f"{os.fspath(p)!r} is not a regular file (a pipe or a device?); the "
                "corpus's pose and audio files must be.",
                path=folder,
            )
        if p.name == SPEAKERS_FILE or (suffix == ".csv" and not is_pose_table(p)):
            continue  # BEAT's labels, GENEA's metadata: tables that are not pose
        kind, found = ("audio", audio) if suffix in AUDIO_SUFFIXES else ("pose", pose)
        if p.stem in found:
            raise CorpusError(
                f"{os.fspath(folder)!r} has two {kind} files for {p.stem!r}: "
                f"{found[p.stem].name} and {p.name}; keep one.",
                path=folder,
            )
        found[p.stem] = p
    return audio, pose


def _folders(root, recursive):
    """``root`` and, when recursive, every folder below it (hidden ones left out)."""
    if not recursive:
        return [root]
    found = [root]
    for where, names, _ in os.walk(root):
        names[:] = sorted(n for n in names if not n.startswith("."))
        found += [Path(where) / n for n in names]
    return found


def _pairs(audio_folders, pose_folders):
    """Audio and pose files of the same stem, and the unpaired ones."""
    audio, pose = {}, {}
    for folder in audio_folders:
        audio.update(_data_files(folder)[0])
    for folder in pose_folders:
        pose.update(_data_files(folder)[1])
    ids = sorted(set(audio) & set(pose))
    unpaired = (
        [audio[s] for s in sorted(set(audio) - set(pose))],
        [pose[s] for s in sorted(set(pose) - set(audio))],
    )
    return [(s, audio[s], pose[s]) for s in ids], unpaired


def _speakers_file(folder, ids):
    """Speakers of ``ids`` (stems) from ``folder/speakers.csv``, or None without one."""
    path = folder / SPEAKERS_FILE
    if not path.exists():
        return None
    rows = list(csv.DictReader(read_text_lines(path, "Speakers file", CorpusError)))
    if rows and not {"utterance_id", "speaker"} <= set(rows[0]):
        raise CorpusError(
            f"{os.fspath(path)!r} needs the columns utterance_id and speaker.", path=path
        )
    mapping = {row["utterance_id"].strip(): row["speaker"].strip() for row in rows}
    missing = [i for i in ids if i not in mapping]
    if missing:
        raise CorpusError(
            f"{os.fspath(path)!r} has no speaker for {len(missing)} utterance(s): {missing[:10]}.",
            path=path,
        )
    return [mapping[i] for i in ids]


def _flat(root, recursive):
    utterances, unpaired = [], ([], [])
    for folder in _folders(root, recursive):
        pairs, lost = _pairs([folder], [folder])
        unpaired[0].extend(lost[0]), unpaired[1].extend(lost[1])
        if not pairs:
            continue
        below = folder.relative_to(root).as_posix()
        speakers = _speakers_file(folder, [stem for stem, _, _ in pairs])
        default = "speaker0" if below == "." else below
        for k, (stem, audio, pose) in enumerate(pairs):
            uid = stem if below == "." else f"{below}/{stem}"
            utterances.append((uid, audio, pose, default if speakers is None else speakers[k]))
    return utterances, unpaired


def _sibling_pose_folder(root):
    found = [name for name in SIBLING_POSE_FOLDERS if (root / name).is_dir()]
    if len(found) > 1:
        raise CorpusError(
            f"{os.fspath(root)!r} has several pose folders ({', '.join(found)}) beside wav/: "
            "keep one, or load each with layout='flat' from its own folder.",
            path=root,
        )
    return found[0] if found else None


#: GENEA 2023's two sides of a conversation; a split folder holds one of each.
GENEA_AGENTS = ("main-agent", "interloctr")


def _sibling_root(root):
    """The folder holding ``wav/`` and the pose folder: ``root`` or its ``main-agent/``.

    GENEA 2023's ``trn/`` holds ``main-agent/`` and ``interloctr/``, each a sibling
    layout: the split's folder reads the main agent, never the interlocutor.
    """
    if (root / "wav").is_dir() or not (root / GENEA_AGENTS[0] / "wav").is_dir():
        return root
    return root / GENEA_AGENTS[0]


def _genea_metadata(root):
    """The split's ``metadata.csv`` for a sibling root, and which agent it is, or None."""
    if root.name in GENEA_AGENTS and (root.parent / "metadata.csv").is_file():
        return root.parent / "metadata.csv", root.name
    if (root / "metadata.csv").is_file():
        return root / "metadata.csv", GENEA_AGENTS[0]
    return None


def _metadata_speakers(path, agent, stems):
    """Speakers of ``stems`` from a GENEA split's ``metadata.csv``.

    GENEA 2023 (Kucherenko et al. 2023; the dataset's README, Zenodo
    10.5281/zenodo.8199132): a header ``prefix, main-agent_id, main-agent_has_fingers,
    interloctr_id, interloctr_has_fingers`` and files ``<prefix>_main-agent.wav``; the
    speaker is the agent's ``_id`` column. GENEA 2022 (Yoon et al. 2022; Zenodo
    10.5281/zenodo.6998230): rows ``<prefix>, <finger flag>, <speaker id>`` without a
    header and files ``<prefix>.wav``; the speaker is the last column.
    """
    rows = [row for row in csv.reader(read_text_lines(path, "Metadata file", CorpusError)) if row]
    header = [name.strip() for name in rows[0]] if rows else []
    column = f"{agent}_id"
    if "prefix" in header:
        if column not in header:
            raise CorpusError(
                f"{os.fspath(path)!r} has no column {column!r} for the {agent}'s speakers; "
                f"it has {header}.",
                path=path,
            )
        index, rows = header.index(column), rows[1:]
    else:
        index = -1
    mapping = {row[0].strip(): row[index].strip() for row in rows}
    speakers, missing = [], []
    for stem in stems:
        prefix = stem[: -len(agent) - 1] if stem.endswith(f"_{agent}") else stem
        prefix = stem if stem in mapping else prefix
        if prefix in mapping:
            speakers.append(mapping[prefix])
        else:
            missing.append(stem)
    if missing:
        raise CorpusError(
            f"{os.fspath(path)!r} has no row for {len(missing)} recording(s): {missing[:10]}.",
            path=path,
        )
    return speakers


def _sibling(root, recursive):
    root = _sibling_root(root)
    pose_folder = _sibling_pose_folder(root)
    if not (root / "wav").is_dir() or pose_folder is None:
        raise CorpusError(
            f"{os.fspath(root)!r} is not a sibling layout: it needs wav/ beside one of "
            f"{', '.join(f'{n}/' for n in SIBLING_POSE_FOLDERS)}.",
            path=root,
        )
    pairs, unpaired = _pairs(
        _folders(root / "wav", recursive), _folders(root / pose_folder, recursive)
    )
    stems = [stem for stem, _, _ in pairs]
    speakers = _speakers_file(root, stems)
    metadata = _genea_metadata(root)
    if speakers is None and metadata is not None:
        speakers = _metadata_speakers(*metadata, stems)
    return [
        (stem, audio, pose, "speaker0" if speakers is None else speakers[k])
        for k, (stem, audio, pose) in enumerate(pairs)
    ], unpaired


def _speaker_folders(root):
    return [p for p in sorted(root.iterdir()) if p.is_dir() and not p.name.startswith(".")]


def _speakers(root, recursive):
    utterances, unpaired = [], ([], [])
    for folder in _speaker_folders(root):
        found, lost = _flat(folder, recursive)
        unpaired[0].extend(lost[0]), unpaired[1].extend(lost[1])
        utterances += [(uid, audio, pose, folder.name) for uid, audio, pose, _ in found]
    return utterances, unpaired


def _has_audio(folder):
    return any(p.suffix.lower() in AUDIO_SUFFIXES and p.is_file() for p in folder.iterdir())


def _guess_layout(root):
    """The one layout that ``root``'s top level fits, or an error naming what was tried."""
    top_audio = _has_audio(root)
    sibling_root = _sibling_root(root)
    sibling = (sibling_root / "wav").is_dir() and _sibling_pose_folder(sibling_root) is not None
    subfolders = [f for f in _speaker_folders(root) if not (sibling and f.name in GENEA_AGENTS)]
    with_audio = [f for f in subfolders if _has_audio(f)]
    indexed = [f.name for f in with_audio if (f / "speakers.csv").exists()]
    fits = [
        name
        for name, fit in (
            ("flat", top_audio),
            ("sibling", sibling),
            ("speakers", not top_audio and not sibling and bool(with_audio) and not indexed),
        )
        if fit
    ]
    if len(fits) == 1:
        return fits[0]
    found = (
        f"{'audio files' if top_audio else 'no audio file'} at its top, "
        f"{len(subfolders)} sub-folder(s), {len(with_audio)} of them with audio files"
        + (f" and speakers.csv ({', '.join(indexed[:3])})" if indexed else "")
    )
    reason = "fits both " + " and ".join(fits) if fits else "fits none of them"
    raise CorpusError(
        f"Cannot tell the layout of {os.fspath(root)!r}: tried flat (<id>.wav beside "
        "<id>.csv|.bvh), sibling (wav/ beside bvh/, pose_csv/ or csv/) and speakers (one "
        f"sub-folder per speaker); it {reason}. Found {found}. Pass layout='flat', "
        "layout='sibling' or layout='speakers' (and recursive=True for files at any depth).",
        path=root,
    )


def find_utterances(root, *, layout="auto", recursive=False):
    """The utterances of a corpus folder: ``(id, audio, pose, speaker)`` and the unpaired.

    Parameters
    ----------
    root : path-like
        The corpus folder.
    layout : {"auto", "flat", "sibling", "speakers"}, default="auto"
        See the module's docstring; ``"auto"`` decides from the folder's top level and
        is an error where more than one layout or none fits.
    recursive : bool, default=False
        Also read the folders below (any depth).

    Returns
    -------
    utterances : list of (str, Path, Path, str)
        Sorted by id.
    unpaired : (list of Path, list of Path)
        Audio files without a pose file, and pose files without audio.
    layout : str
        The layout read.
    """
    root = Path(root)
    if layout == "auto":
        layout = _guess_layout(root)
    finder = {"flat": _flat, "sibling": _sibling, "speakers": _speakers}[layout]
    utterances, unpaired = finder(root, recursive)
    ids = [u[0] for u in utterances]
    if len(set(ids)) != len(ids):
        twice = sorted({i for i in ids if ids.count(i) > 1})
        where = [os.fspath(u[1]) for u in utterances if u[0] in twice[:1]]
        raise CorpusError(
            f"{os.fspath(root)!r}: the utterance id(s) {twice[:5]} occur in several "
            f"folders ({', '.join(where)}); ids must be unique across the corpus.",
            path=root,
        )
    utterances.sort(key=lambda u: u[0])
    return utterances, unpaired, layout


def speaker_array(utterances):
    """The speakers of ``utterances`` as an array (the groups of a corpus)."""
    return np.array([u[3] for u in utterances])
