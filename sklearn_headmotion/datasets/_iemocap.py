"""IEMOCAP's corpus: the loader of its speaking actors' sentences and their head motion.

IEMOCAP (Busso et al. 2008, "IEMOCAP: interactive emotional dyadic motion capture
database", Language Resources and Evaluation 42) has five sessions of two actors. In
each dialog only one actor wears the motion-capture markers: the letter after the
session number in the dialog's name (``Ses01F_impro01``: the female actor; ``Ses01M_``:
the male one). A sentence's id ends in the speaker's letter and a number
(``Ses01F_impro01_F000``, ``Ses01F_script01_1_M003``), so only sentences whose speaker
wore the markers carry the speaker's own head motion; the other actor's carry the
listener's, and are left out.
"""

import os
import re
import warnings
from numbers import Integral, Real
from pathlib import Path

from .._compat import Interval, StrOptions, validate_params
from ..exceptions import CorpusError
from ._iemocap_head import read_iemocap_head
from ._loading import load_utterances

__all__ = ["load_iemocap", "read_iemocap_head"]

_DIALOG = re.compile(r"^Ses(\d{2})([FM])_")
_SENTENCE = re.compile(r"_([FM])\d{3}$")


def _marker_actor(dialog, where):
    match = _DIALOG.match(dialog)
    if not match:
        raise ValueError(
            f"{where}: cannot tell from the dialog name {dialog!r} which actor wore the "
            "markers (IEMOCAP names dialogs Ses<NN><F|M>_...); it is not guessed."
        )
    return match.group(2)


def _session_folders(root, sessions):
    found = sorted(p for p in root.glob("Session*") if p.is_dir())
    if sessions is not None:
        wanted = {f"Session{int(s)}" for s in sessions}
        found = [p for p in found if p.name in wanted]
        missing = sorted(wanted - {p.name for p in found})
        if missing:
            raise FileNotFoundError(f"{os.fspath(root)!r} has no {', '.join(missing)}.")
    if not found:
        raise FileNotFoundError(
            f"{os.fspath(root)!r} holds no Session1..Session5 folder: not IEMOCAP's root "
            "(IEMOCAP_full_release)."
        )
    return found


def _speaking_sentences(session):
    """``(id, wav, motion file or None, speaker)`` of the marker-wearing actors' sentences."""
    wav_root = session / "sentences" / "wav"
    motion_root = session / "sentences" / "MOCAP_head"
    if not wav_root.is_dir():
        raise FileNotFoundError(f"{os.fspath(wav_root)!r} not found: an incomplete session?")
    found = []
    for dialog in sorted(p for p in wav_root.iterdir() if p.is_dir()):
        actor = _marker_actor(dialog.name, os.fspath(dialog))
        number = _DIALOG.match(dialog.name).group(1)
        for wav in sorted(dialog.glob("*.wav")):
            speaker = _SENTENCE.search(wav.stem)
            if speaker is None:
                raise CorpusError(
                    f"{os.fspath(wav)!r}: the sentence id does not end in _F### or _M###, "
                    "so its speaker is unknown.",
                    path=wav,
                )
            if speaker.group(1) != actor:
                continue  # the listener wore the markers: not this speaker's head
            motion = motion_root / dialog.name / f"{wav.stem}.txt"
            found.append(
                (wav.stem, wav, motion if motion.is_file() else None, f"Ses{number}{actor}")
            )
    return found


def iemocap_sentences(root, sessions=None):
    """``(id, wav, motion file or None, speaker)`` of every session's speaking sentences."""
    return [
        u for session in _session_folders(root, sessions) for u in _speaking_sentences(session)
    ]


@validate_params(
    {
        "root": [str, os.PathLike],
        "sessions": ["array-like", None],
        "sr": [Interval(Integral, 1, None, closed="left")],
        "frame_rate": [Interval(Real, 0, None, closed="neither"), None],
        "center": [StrOptions({"utterance"}), None],
        "duration_tolerance": [Interval(Real, 0, None, closed="left")],
        "on_unpaired": [StrOptions({"raise", "warn"})],
        "lazy": ["boolean"],
        "pose_rate": [Interval(Real, 0, None, closed="neither"), None],
        "with_translation": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def load_iemocap(
    root,
    *,
    sessions=None,
    sr=16000,
    frame_rate=None,
    center=None,
    duration_tolerance=0.2,
    on_unpaired="raise",
    lazy=False,
    pose_rate=None,
    with_translation=False,
):
    """Load IEMOCAP's sentences with the speaker's own head motion.

    Reads ``Session<k>/sentences/wav/<dialog>/<sentence>.wav`` with
    ``Session<k>/sentences/MOCAP_head/<dialog>/<sentence>.txt`` (:func:`read_iemocap_head`)
    under IEMOCAP's root (``IEMOCAP_full_release``), keeping only the sentences spoken
    by the actor who wore the markers in that dialog (see the module's notes): the
    other actor's sentences carry the listener's head, and a loader that kept them
    would be silently wrong. Speakers are the ten actors, ``Ses01F`` .. ``Ses05M``, the
    groups for cross-validation by speaker.

    Parameters
    ----------
    root : str or path-like
        IEMOCAP's root folder, holding ``Session1`` .. ``Session5``.
    sessions : list of int, default=None
        The sessions to read (1-5); None reads all.
    sr : int, default=16000
        The audio's sampling rate, as :func:`load_corpus`'s.
    frame_rate : float, default=None
        The motion's frame rate: 120 frames/s (the files' own) unless given, when it is
        resampled to it.
    center : {None, "utterance"}, default=None
        As :func:`load_corpus`'s.
    duration_tolerance : float, default=0.2
        As :func:`load_corpus`'s.
    on_unpaired : {"raise", "warn"}, default="raise"
        A speaking sentence without its ``MOCAP_head`` file (IEMOCAP lacks a few): an
        error naming them all, or a warning naming them and skipping them.
    lazy : bool, default=False
        As :func:`load_corpus`'s.
    pose_rate : float, default=None
        As :func:`load_corpus`'s.
    with_translation : bool, default=False
        Also return the head's translation (mm) in ``translation``, one
        (n_frames_i, 3) array per sentence at the file's own rate (not resampled, not
        centred, not trimmed). Not with ``lazy``.

    Returns
    -------
    corpus : sklearn.utils.Bunch
        :func:`load_corpus`'s fields (and ``translation`` if asked).

    Raises
    ------
    ValueError
        A dialog whose marker-wearing actor cannot be told from its name, a sentence
        whose speaker is unknown, a motion file that cannot be read or is shorter than
        its audio (named).

    Examples
    --------
    >>> from sklearn_headmotion.datasets import load_iemocap
    >>> corpus = load_iemocap(
    ...     "IEMOCAP_full_release/", sessions=[1], frame_rate=25, center="utterance"
    ... )  # doctest: +SKIP
    >>> sorted(set(corpus.speakers))  # doctest: +SKIP
    ['Ses01F', 'Ses01M']
    """
    root = Path(root)
    found = [
        u for session in _session_folders(root, sessions) for u in _speaking_sentences(session)
    ]
    missing = [wav for _, wav, motion, _ in found if motion is None]
    if missing:
        message = f"{len(missing)} speaking sentence(s) without a MOCAP_head file: " + ", ".join(
            os.fspath(p) for p in missing[:10]
        )
        if on_unpaired == "raise":
            raise CorpusError(message + ". Pass on_unpaired='warn' to skip them.", path=root)
        warnings.warn(message + ". They are skipped.", UserWarning, stacklevel=2)
    found = [u for u in found if u[2] is not None]
    if not found:
        raise CorpusError(
            f"{os.fspath(root)!r} holds no speaking sentence with head motion.", path=root
        )
    if with_translation and lazy:
        raise ValueError("with_translation=True reads every motion file now: not with lazy.")
    settings = dict(
        sr=sr,
        frame_rate=frame_rate,
        pose_format="iemocap",
        joint="Head",
        min_confidence=0.0,
        max_gap=None,
        duration_tolerance=duration_tolerance,
        center=center,
        pose_rate=pose_rate,
    )
    corpus = load_utterances(found, settings, lazy=lazy, where=os.fspath(root))
    if with_translation:
        corpus.translation = [read_iemocap_head(motion)[2] for _, _, motion, _ in found]
    return corpus
