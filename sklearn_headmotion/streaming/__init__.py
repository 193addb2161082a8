"""Head motion streamed from speech as it is spoken: :class:`HeadMotionStream`."""

from ._stream import DEFAULT_LOOKAHEAD, HeadMotionStream

__all__ = ["DEFAULT_LOOKAHEAD", "HeadMotionStream"]
