"""Loading a folder of recordings: audio files paired with head-motion files."""

import os
import warnings
from numbers import Integral, Real
from pathlib import Path

from .._compat import Interval, StrOptions, validate_params
from .._files import raise_if_unreadable
from ..exceptions import CorpusError
from ._iemocap import iemocap_sentences, load_iemocap
from ._io import POSE_TABLE_COLUMNS
from ._layouts import CORPUS_PRESETS, LAYOUTS, find_utterances
from ._loading import GENERATOR_FORMATS, load_utterances

__all__ = ["load_corpus"]


def _conventions(preset, layout, **given):
    """The layout and BVH settings: the defaults, a preset's, then those given."""
    conventions = {"layout": "auto", "joint": "Head", "relative_to": None, "up_axis": None}
    conventions.update(CORPUS_PRESETS.get(preset, {}))
    conventions.update({k: v for k, v in given.items() if v is not None})
    if layout != "auto":
        conventions["layout"] = layout
    return conventions


def corpus_layout(path, layout="auto", recursive=False, preset=None):
    """The utterances ``(id, audio, pose, speaker)`` of a corpus folder, nothing read."""
    if preset == "iemocap":
        return [u for u in iemocap_sentences(Path(path)) if u[2] is not None]
    conventions = _conventions(preset, layout)
    return find_utterances(Path(path), layout=conventions["layout"], recursive=recursive)[0]


@validate_params(
    {
        "path": [str, os.PathLike],
        "sr": [Interval(Integral, 1, None, closed="left")],
        "frame_rate": [Interval(Real, 0, None, closed="neither"), None],
        "pose_format": [StrOptions({"auto", "csv", "openface", "bvh", *GENERATOR_FORMATS})],
        "joint": [str, None],
        "relative_to": [str, None],
        "up_axis": [StrOptions({"y", "z"}), None],
        "layout": [StrOptions({"auto", *LAYOUTS})],
        "recursive": ["boolean"],
        "preset": [StrOptions({*CORPUS_PRESETS, "iemocap"}), None],
        "center": [StrOptions({"utterance"}), None],
        "min_confidence": [Interval(Real, 0, 1, closed="both")],
        "max_gap": [Interval(Real, 0, None, closed="left"), None],
        "duration_tolerance": [Interval(Real, 0, None, closed="left")],
        "on_unpaired": [StrOptions({"raise", "warn"})],
        "lazy": ["boolean"],
        "pose_rate": [Interval(Real, 0, None, closed="neither"), None],
    },
    prefer_skip_nested_validation=True,
)
def load_corpus(
    path,
    *,
    sr=16000,
    frame_rate=None,
    pose_format="auto",
    joint=None,
    center=None,
    min_confidence=0.8,
    max_gap=0.2,
    duration_tolerance=0.2,
    on_unpaired="raise",
    lazy=False,
    pose_rate=None,
    layout="auto",
    recursive=False,
    preset=None,
    relative_to=None,
    up_axis=None,
):
    """Load a folder of speech recordings with the speaker's head motion.

    The folder holds pairs ``<id>.wav`` (or ``.flac``, ``.ogg``) and ``<id>.csv`` (or
    ``<id>.bvh``), and optionally ``speakers.csv`` with columns ``utterance_id,
    speaker``, in one of three layouts (``layout``): ``"flat"``, all in one folder (with
    ``recursive=True``, in any folder below it too: ids are then the paths below the
    root, and a folder without ``speakers.csv`` is one speaker named by its path);
    ``"sibling"``, ``wav/<id>.wav`` beside ``bvh/<id>.bvh``, ``pose_csv/<id>.csv`` or
    ``csv/<id>.csv`` (as the GENEA Challenge 2022 and 2023 folders); ``"speakers"``, one
    sub-folder per speaker, named by it (as BEAT). ``preset`` sets a corpus's own
    conventions (see the documentation's Corpora page). Pose files are our CSV
    (``time_s, pitch_deg, yaw_deg, roll_deg``), OpenFace 2.x CSV (recognized by its
    ``pose_Rx`` column) or BVH; see :func:`read_head_csv`, :func:`read_openface_csv`
    and :func:`read_bvh` for their conversions into the package's convention (degrees,
    [pitch, yaw, roll], pitch > 0 nose down, yaw > 0 nose to the subject's left, roll > 0
    top of the head to the subject's right).

    Alignment: frame ``i`` of a pose file lies at ``i / frame_rate`` from the start of its
    audio. When the audio lasts longer or shorter than the pose track
    (``(n_frames - 1) / frame_rate``) by at most ``duration_tolerance`` seconds, the longer of
    the two is cut to the shorter (the audio to ``(n_frames - 1) * sr / frame_rate`` samples,
    or the pose to the frames inside the audio), so features at 100 frames/s and head
    motion resampled to 100 frames/s have equal lengths. A larger difference is an error.

    Parameters
    ----------
    path : str or path-like
        The folder.
    sr : int, default=16000
        Sampling rate the audio is resampled to.
    frame_rate : float, default=None
        Frame rate of the returned head motion. None takes it from the files (CSV
        timestamps, BVH ``Frame Time``, snapped to a nominal rate within 0.1%), which
        must then agree with each other within 0.1% (the error lists every file and its
        rate). Given, every pose file whose own rate differs from it by more than 0.1% is
        resampled to it (:class:`~sklearn_headmotion.Resampler`, linear), so folders of
        clips from different cameras (25 and 30 frames/s) load together.
    pose_format : {"auto", "csv", "openface", "bvh", "liveportrait", "anitalker", \
            "aniportrait", "styletalk", "dreamtalk", "sadtalker"}, default="auto"
        Format of the pose files; ``"auto"`` decides per file, from its extension and
        content (see :data:`~sklearn_headmotion.datasets.POSE_FORMATS`).
    joint : str, default=None
        BVH joint carrying the head rotation: ``"Head"``, or the preset's.
    center : {None, "utterance"}, default=None
        ``"utterance"`` subtracts each utterance's mean pose (a camera or posture offset
        that speech cannot predict); the offsets are returned in ``offsets``.
    min_confidence : float, default=0.8
        OpenFace frames below this confidence are gaps.
    max_gap : float or None, default=0.2
        Longest OpenFace gap (seconds) that is interpolated.
    duration_tolerance : float, default=0.2
        Largest difference (seconds) between the audio's and the pose track's durations.
    on_unpaired : {"raise", "warn"}, default="raise"
        An audio file without a pose file or the reverse: an error listing them all, or
        a warning listing them and skipping them.
    lazy : bool, default=False
        Read nothing but the file names now: ``audio`` and ``head`` are
        :class:`~sklearn_headmotion.datasets.LazyRecordings` that read, resample, align
        (and center) an utterance each time it is indexed, so a corpus larger than memory
        can be featurised file by file (:func:`~sklearn_headmotion.features.cached_features`)
        and trained on in chunks. Without ``frame_rate`` each pose file is read once,
        one at a time, for its rate (mixed rates are an error naming them); ``offsets``
        and ``gaps`` are then None, and a file's other errors are raised when it is read.
    pose_rate : float, default=None
        The pose files' frame rate, overriding what they say (OpenFace timestamps, CSV
        times, BVH ``Frame Time``): for files whose timestamps are wrong, such as an
        OpenFace CSV stepping by 0.001 s. ``frame_rate`` still sets the rate returned.
    layout : {"auto", "flat", "sibling", "speakers"}, default="auto"
        Where the files are (above). ``"auto"`` decides from the folder's top level
        where exactly one layout fits (audio files at the top: flat; ``wav/`` beside a
        pose folder: sibling; only sub-folders with audio and no ``speakers.csv``:
        speakers) and is an error naming the layouts where none or several do; a
        preset's layout is used when ``layout`` is ``"auto"``.
    recursive : bool, default=False
        Also read files in the folders below, at any depth (within each speaker's
        folder, or each of a sibling layout's folders).
    preset : {"beat", "genea", "zeggs", "iemocap"}, default=None
        A corpus's conventions as defaults: its layout, head joint and the joint it is
        read relative to (BEAT: speakers, ``Head`` from ``Spine3``; GENEA: sibling,
        ``b_head`` from ``b_spine3``; ZEGGS: flat, ``Head`` from ``Spine3``); ``joint``,
        ``relative_to`` and ``up_axis`` given explicitly win. ``"iemocap"`` reads
        IEMOCAP's root with :func:`load_iemocap` (giving a layout or BVH option with it is
        an error).
    relative_to : str, default=None
        BVH: an ancestor of ``joint``; the rotations of the joints between are composed
        into the head's (:func:`read_bvh`). None: the preset's, or ``joint`` alone.
    up_axis : {"y", "z"}, default=None
        BVH skeletons' up axis (:func:`read_bvh`); None follows each skeleton (the axis
        its spine and neck offsets run along; ``"y"`` where they say nothing), so a
        corpus converted to Z-up loads right; an axis given that a file's skeleton
        contradicts is an error naming it.

    Returns
    -------
    corpus : sklearn.utils.Bunch
        ``audio`` (list of float32 waveforms at ``sr``), ``sr``, ``head`` (list of
        (n_frames_i, 3) arrays), ``frame_rate``, ``speakers``, ``utterance_ids``, ``offsets``
        ((n_utterances, 3) array of subtracted mean poses, or None), ``gaps`` (per
        utterance, the interpolated tracking gaps as (start_s, end_s)), ``files`` (the
        (audio, pose) paths) and ``DESCR``.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import soundfile
    >>> from sklearn_headmotion import load_corpus, make_talking_head_corpus
    >>> from sklearn_headmotion.datasets import write_head_csv
    >>> folder = tempfile.TemporaryDirectory()
    >>> made = make_talking_head_corpus(n_utterances=3, duration=(2, 3), random_state=0)
    >>> for uid, audio, head in zip(made.utterance_ids, made.audio, made.head):
    ...     soundfile.write(Path(folder.name) / f"{uid}.wav", audio, made.sr)
    ...     write_head_csv(Path(folder.name) / f"{uid}.csv", head, made.frame_rate)
    >>> corpus = load_corpus(folder.name, frame_rate=25)
    >>> corpus.utterance_ids.tolist(), corpus.frame_rate
    (['utt000', 'utt001', 'utt002'], 25.0)
    >>> folder.cleanup()
    """
    folder = Path(path)
    raise_if_unreadable(folder, "corpus folder", folder=True)
    if not folder.is_dir():
        raise FileNotFoundError(f"Corpus folder not found: {os.fspath(path)!r}.")
    if preset == "iemocap":
        given = {"layout": layout != "auto", "recursive": recursive, "joint": joint}
        given.update(relative_to=relative_to, up_axis=up_axis, pose_format=pose_format != "auto")
        ignored = sorted(k for k, v in given.items() if v not in (None, False))
        if ignored:
            raise ValueError(
                f"preset='iemocap' reads IEMOCAP's own layout and files; {ignored} do not "
                "apply to it."
            )

        options = dict(frame_rate=frame_rate, center=center, pose_rate=pose_rate)
        options.update(duration_tolerance=duration_tolerance, on_unpaired=on_unpaired)
        return load_iemocap(folder, sr=sr, lazy=lazy, **options)
    conventions = _conventions(
        preset, layout, joint=joint, relative_to=relative_to, up_axis=up_axis
    )
    found, (no_pose, no_audio), layout = find_utterances(
        folder, layout=conventions.pop("layout"), recursive=recursive
    )
    if no_pose or no_audio:
        not_pose = [p.with_suffix(".csv").name for p in no_pose if p.with_suffix(".csv").is_file()]
        message = (
            f"Unpaired files in {os.fspath(folder)!r}: audio without pose "
            f"{[p.name for p in no_pose]}, pose without audio {[p.name for p in no_audio]}."
            + (
                f" ({', '.join(not_pose[:5])}: not pose tables, no column "
                f"{' or '.join(POSE_TABLE_COLUMNS[:3])} or OpenFace pose_R*.)"
                if not_pose
                else ""
            )
        )
        if on_unpaired == "raise":
            raise CorpusError(message + " Pass on_unpaired='warn' to skip them.", path=folder)
        warnings.warn(message + " They are skipped.", UserWarning, stacklevel=2)
    if not found:
        raise CorpusError(
            f"{os.fspath(folder)!r} holds no paired audio and pose files ({layout} layout"
            f"{', recursive' if recursive else ''}).",
            path=folder,
        )
    settings = dict(
        sr=sr,
        frame_rate=frame_rate,
        pose_format=pose_format,
        min_confidence=min_confidence,
        max_gap=max_gap,
        duration_tolerance=duration_tolerance,
        center=center,
        pose_rate=pose_rate,
        **conventions,
    )
    return load_utterances(found, settings, lazy=lazy, where=os.fspath(folder))
