"""The ``headmotion`` command: compare the systems, train a model, predict head motion.

One module per group of sub-commands, each with its parser and what it does over the
package's public functions: ``_corpus_commands`` (compare, score, train, adapt),
``_predict_command``, ``_stream_command``, ``_video_command`` (extract) and
``_rating_commands`` (render, rating-kit, rating-results); ``_common`` and ``_options``
hold what they share, and ``_main`` the parser and the entry point.
"""

from ._common import CommandError
from ._main import build_parser, main

__all__ = ["CommandError", "build_parser", "main"]
