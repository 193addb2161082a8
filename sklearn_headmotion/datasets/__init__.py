"""Corpora: the synthetic talking-head corpus, and readers and writers for real recordings."""

from .._sequences import LazyRecordings
from ._corpus import load_corpus
from ._io import read_bvh, read_head_csv, read_openface_csv, write_bvh, write_head_csv
from ._synthetic import make_talking_head_corpus
from ._video import read_video
from ._video_corpus import extract_corpus

__all__ = [
    "LazyRecordings",
    "extract_corpus",
    "load_corpus",
    "make_talking_head_corpus",
    "read_bvh",
    "read_head_csv",
    "read_video",
    "read_openface_csv",
    "write_bvh",
    "write_head_csv",
]
