"""The real development recordings that the built-in models and the reference are made of.

Two kinds of real recording: clips whose head pose was tracked from their video
(``real_dev``: ``hdtf_clips/`` and ``cnn_anchor/``, each a corpus folder), and real
talking videos (``real_dev_videos``), tracked here by the package's own tracker
(:func:`extract_corpus`, cut at pauses) except those whose pose is already among the
clips. Neither is shipped with the package; ``scripts/build_pretrained.py`` and
``scripts/build_reference_population.py`` read them from where they are.
"""

import os
import tempfile
from pathlib import Path

from sklearn.utils import Bunch

__all__ = ["CLIP_FOLDERS", "VIDEOS_AMONG_THE_CLIPS", "load_development_recordings"]

#: The corpus folders of the clips with pose.
CLIP_FOLDERS = ("hdtf_clips", "cnn_anchor")
#: The development videos whose pose is among the clips already (their folder's README
#: says which): read once, as clips.
VIDEOS_AMONG_THE_CLIPS = frozenset(
    {
        "videoretalking_face_1",
        "videoretalking_face_2",
        "videoretalking_face_4",
        "videoretalking_face_5",
        "cnn_anchor_cnn2_25fps",
    }
)


def _tracked_videos(videos, frame_rate):
    """The development videos not among the clips, tracked and cut at pauses, as a corpus."""
    from ._corpus import load_corpus
    from ._video_corpus import extract_corpus

    paths = [p for p in sorted(Path(videos).glob("*.mp4")) if p.stem not in VIDEOS_AMONG_THE_CLIPS]
    if not paths:
        raise FileNotFoundError(f"No development video (*.mp4) in {os.fspath(videos)!r}.")
    with tempfile.TemporaryDirectory(prefix="headmotion-development-") as folder:
        extract_corpus(paths, folder, split_at_pauses=True)
        return load_corpus(folder, frame_rate=frame_rate, center="utterance"), len(paths)


def load_development_recordings(real_dev, videos=None, *, frame_rate=25.0):
    """Every real development recording, one corpus, each speaker named by its source.

    Parameters
    ----------
    real_dev : str or path-like
        The folder holding :data:`CLIP_FOLDERS`.
    videos : str or path-like, default=None
        The folder of the development videos, to track (needs the ``video`` extra);
        None: the clips alone.
    frame_rate : float, default=25.0
        Frames per second of the motion (every recording is resampled to it).

    Returns
    -------
    Bunch
        ``audio``, ``head`` (each clip centred on its mean pose), ``speakers``
        (``<folder>/<speaker>``, ``videos/<video>`` for the tracked videos),
        ``utterance_ids``, ``sr``, ``frame_rate`` and ``data``: what they are
        (folders and their clips, clips, speakers, seconds), for model cards.
    """
    from ._corpus import load_corpus

    parts = {
        folder: load_corpus(
            os.path.join(real_dev, folder), frame_rate=frame_rate, center="utterance"
        )
        for folder in CLIP_FOLDERS
    }
    n_videos = 0
    if videos is not None:
        parts["videos"], n_videos = _tracked_videos(videos, frame_rate)
    corpus = Bunch(
        audio=[a for part in parts.values() for a in part.audio],
        head=[h for part in parts.values() for h in part.head],
        speakers=[f"{folder}/{s}" for folder, part in parts.items() for s in part.speakers],
        utterance_ids=[str(u) for part in parts.values() for u in part.utterance_ids],
        sr=16000,
        frame_rate=float(frame_rate),
    )
    corpus.data = {
        "folders": {folder: len(part.audio) for folder, part in parts.items()},
        "clips": len(corpus.audio),
        "speakers": len(set(corpus.speakers)),
        "seconds": round(sum(len(a) for a in corpus.audio) / corpus.sr, 1),
        "frame_rate": corpus.frame_rate,
        "center": "utterance",
    }
    if videos is not None:
        corpus.data["videos_tracked"] = n_videos
    return corpus
