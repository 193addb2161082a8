"""Corpora: the synthetic talking-head corpus, and readers and writers for real recordings."""

from ._corpus import load_corpus
from ._io import read_bvh, read_head_csv, read_openface_csv, write_bvh, write_head_csv
from ._synthetic import make_talking_head_corpus

__all__ = [
    "load_corpus",
    "make_talking_head_corpus",
    "read_bvh",
    "read_head_csv",
    "read_openface_csv",
    "write_bvh",
    "write_head_csv",
]
