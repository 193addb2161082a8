"""The ``headmotion`` command: compare the systems, train a model, predict head motion.

One module per group of sub-commands, each with its parser and what it does over the
package's public functions: ``_corpus_commands`` (compare, score, train, adapt),
``_predict_command``, ``_stream_command``, ``_video_command`` (extract) and
``_rating_commands`` (render, rating-kit, rating-results); ``_common`` and ``_options``
hold what they share, and ``_main`` the parser and the entry point.
"""

from .._lazy import attach
from ._main import build_parser, main

# CommandError is imported when asked for: the entry point (main) imports nothing
# heavy before it guards against Ctrl-C.
__getattr__, __dir__, _lazy_names = attach(__name__, {"._common": ["CommandError"]})
__all__ = ["CommandError", "build_parser", "main"]
