"""Corpora: the synthetic talking-head corpus, and readers and writers for real recordings."""

from .._sequences import LazyRecordings
from ._avatar import head_quaternions, vmc_quaternions, write_gltf, write_live_link_csv
from ._bvh import read_bvh, write_bvh
from ._corpus import load_corpus
from ._iemocap import load_iemocap, read_iemocap_head
from ._io import read_head_csv, read_openface_csv, write_head_csv
from ._layouts import CORPUS_PRESETS
from ._synthetic import make_talking_head_corpus
from ._video import read_video
from ._video_corpus import extract_corpus

__all__ = [
    "CORPUS_PRESETS",
    "LazyRecordings",
    "extract_corpus",
    "head_quaternions",
    "load_corpus",
    "load_iemocap",
    "make_talking_head_corpus",
    "read_bvh",
    "read_head_csv",
    "read_iemocap_head",
    "read_video",
    "read_openface_csv",
    "vmc_quaternions",
    "write_bvh",
    "write_gltf",
    "write_head_csv",
    "write_live_link_csv",
]
