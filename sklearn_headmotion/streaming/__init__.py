"""Head motion streamed from speech as it is spoken, and sent to avatar software.

:class:`HeadMotionStream` turns speech pushed in chunks into poses with a fixed
look-ahead; :class:`VMCSender` sends them to VMC receivers (VSeeFace, Warudo, ...).
"""

from ._stream import DEFAULT_LOOKAHEAD, HeadMotionStream
from ._vmc import DEFAULT_VMC_ADDRESS, VMCSender

__all__ = ["DEFAULT_LOOKAHEAD", "DEFAULT_VMC_ADDRESS", "HeadMotionStream", "VMCSender"]
