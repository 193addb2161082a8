"""Poses to avatar software over the VMC protocol: Open Sound Control over UDP.

VMC (Virtual Motion Capture) is what VSeeFace, VMagicMirror, Warudo, VNyan and the
EVMC4U Unity receiver read: each frame is an OSC bundle with the bones' local rotations
in Unity's axes. The head pose goes to the humanoid ``Head`` bone as a quaternion
(:func:`~sklearn_headmotion.datasets.vmc_quaternions` converts the package's pitch, yaw
and roll to Unity's left-handed axes).
"""

import numpy as np

from ..datasets._avatar import vmc_quaternions

__all__ = ["DEFAULT_VMC_ADDRESS", "VMCSender", "parse_address"]

#: Host and port VMC receivers listen on by default (the "Marionette" port).
DEFAULT_VMC_ADDRESS = ("127.0.0.1", 39539)


def parse_address(text):
    """``HOST:PORT`` (or ``PORT``, or ``HOST``) as a (host, port) pair, checked."""
    host, _, port = text.rpartition(":") if ":" in text else ("", "", text)
    if not port.isdigit():
        host, port = text, str(DEFAULT_VMC_ADDRESS[1])
    if not 0 < int(port) < 65536:
        raise ValueError(f"the VMC port must be in 1..65535, got {port} in {text!r}")
    return host or DEFAULT_VMC_ADDRESS[0], int(port)


class VMCSender:
    """Send head poses to a VMC receiver, one OSC bundle per pose.

    Each bundle holds ``/VMC/Ext/Root/Pos`` (the root at rest), ``/VMC/Ext/Bone/Pos``
    with the bone name, a zero local position and the rotation quaternion ``(x, y, z,
    w)`` in Unity's axes, ``/VMC/Ext/OK 1`` (a model is loaded) and ``/VMC/Ext/T``, the
    pose's time in seconds. Needs the ``avatar`` extra (``python-osc``).

    Parameters
    ----------
    host : str, default="127.0.0.1"
        The receiver's address.
    port : int, default=39539
        Its UDP port.
    bone : str, default="Head"
        The humanoid bone the rotation drives.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion.streaming import VMCSender
    >>> sender = VMCSender("127.0.0.1", 39539)  # doctest: +SKIP
    >>> poses = np.array([[5.0, -10.0, 2.0]])
    >>> sender.send(poses, first_time=0.0, frame_rate=100.0)  # doctest: +SKIP
    """

    def __init__(self, host=DEFAULT_VMC_ADDRESS[0], port=DEFAULT_VMC_ADDRESS[1], *, bone="Head"):
        try:
            from pythonosc.osc_bundle_builder import IMMEDIATELY, OscBundleBuilder
            from pythonosc.osc_message_builder import OscMessageBuilder
            from pythonosc.udp_client import UDPClient
        except ImportError as err:
            raise ImportError(
                "sending poses over VMC needs python-osc: pip install 'sklearn-headmotion[avatar]'"
            ) from err
        self._bundle, self._message, self._now = OscBundleBuilder, OscMessageBuilder, IMMEDIATELY
        self._client = UDPClient(host, int(port))
        self.host, self.port, self.bone = host, int(port), bone
        self.n_sent = 0

    def _build(self, address, values):
        message = self._message(address=address)
        for value in values:
            message.add_arg(value)
        return message.build()

    def send(self, poses, *, first_time, frame_rate):
        """Send poses (pitch, yaw, roll in degrees), pose ``i`` at ``first_time + i / frame_rate``.

        Parameters
        ----------
        poses : ndarray of shape (n_poses, 3)
            Pitch, yaw, roll in degrees.
        first_time : float
            Time (s) of the first pose.
        frame_rate : float
            Poses per second.
        """
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        for i, (x, y, z, w) in enumerate(vmc_quaternions(poses) if len(poses) else []):
            bundle = self._bundle(self._now)
            bundle.add_content(self._build("/VMC/Ext/Root/Pos", ["root", *[0.0] * 6, 1.0]))
            position = [0.0, 0.0, 0.0]
            rotation = [float(x), float(y), float(z), float(w)]
            bundle.add_content(self._build("/VMC/Ext/Bone/Pos", [self.bone, *position, *rotation]))
            bundle.add_content(self._build("/VMC/Ext/OK", [1]))
            bundle.add_content(self._build("/VMC/Ext/T", [float(first_time + i / frame_rate)]))
            self._client.send(bundle.build())
            self.n_sent += 1
