"""Named systems and trained systems.

- The registry (:data:`SYSTEMS`, :func:`make_system`, :func:`make_features`): every
  configuration of the comparison, defined once, built by name.
- The trained system (:class:`TrainedSystem`, :func:`train_system`): a fitted pipeline
  from speech to head motion with its sample rate and frame rate, saved to and loaded
  from model files with the trust rules of ``_model_files``; :func:`load_model` (in
  ``_load``) reads a model file or a built-in model by name. The command line, the
  comparison and the rating kit use them.
- The feature cache (:func:`cache_corpus`): a corpus's features, motion and onsets
  computed once per utterance into ``.npy`` files, read memory-mapped.
- The built-in models of real speech (:data:`PRETRAINED`, :func:`load_pretrained`):
  small fitted systems shipped as JSON (``_pretrained``).
"""

from ._corpus_cache import cache_corpus
from ._load import load_model
from ._pretrained import PRETRAINED, load_pretrained
from ._registry import (
    FRAME_RATE,
    GLOBAL_VARIANCE_TWINS,
    PAPER_MOS,
    PAPER_TABLE2_SYSTEMS,
    REGISTRY,
    SYSTEMS,
    SystemSpec,
    make_features,
    make_system,
    paper_stream_weights,
    paper_voicing_columns,
)
from ._trained import MODEL_FORMAT, TrainedSystem, train_system, train_systems

__all__ = [
    "cache_corpus",
    "MODEL_FORMAT",
    "PRETRAINED",
    "load_pretrained",
    "TrainedSystem",
    "load_model",
    "train_system",
    "train_systems",
    "FRAME_RATE",
    "GLOBAL_VARIANCE_TWINS",
    "PAPER_MOS",
    "PAPER_TABLE2_SYSTEMS",
    "REGISTRY",
    "SYSTEMS",
    "SystemSpec",
    "make_features",
    "make_system",
    "paper_stream_weights",
    "paper_voicing_columns",
]
