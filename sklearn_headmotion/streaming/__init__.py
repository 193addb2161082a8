"""Head motion streamed from speech as it is spoken, and sent to avatar software.

:class:`HeadMotionStream` turns speech pushed in chunks into poses with a fixed
look-ahead; :class:`VMCSender` sends them to VMC receivers (VSeeFace, Warudo, ...);
the chunks of speech come from a file, raw PCM or a microphone (``_sources``).
"""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._stream": [
            "DEFAULT_LOOKAHEAD",
            "HeadMotionStream",
        ],
        "._vmc": [
            "DEFAULT_VMC_ADDRESS",
            "VMCSender",
        ],
    },
)
