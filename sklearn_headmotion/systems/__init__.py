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

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._corpus_cache": [
            "cache_corpus",
        ],
        "._load": [
            "load_model",
        ],
        "._pretrained": [
            "PRETRAINED",
            "load_pretrained",
        ],
        "._names": [
            "GLOBAL_VARIANCE_TWINS",
            "PAPER_MOS",
            "PAPER_TABLE2_SYSTEMS",
            "SYSTEMS",
        ],
        "._registry": [
            "FRAME_RATE",
            "REGISTRY",
            "SystemSpec",
            "make_features",
            "make_system",
            "paper_stream_weights",
            "paper_voicing_columns",
        ],
        "._trained": [
            "MODEL_FORMAT",
            "TrainedSystem",
            "train_system",
            "train_systems",
        ],
    },
)
