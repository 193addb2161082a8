"""VMC output end to end: a UDP server on 127.0.0.1 receives, decodes and checks the poses."""

import socket
import struct
import threading
import time

import numpy as np
import pytest

from sklearn_headmotion.datasets import vmc_quaternions
from sklearn_headmotion.datasets._avatar import pitch_yaw_roll_from_vmc
from sklearn_headmotion.streaming._vmc import parse_address

pytest.importorskip("pythonosc")

from sklearn_headmotion.streaming import VMCSender  # noqa: E402


def _string(data, at):
    end = data.index(b"\0", at)
    return data[at:end].decode(), (end + 4) & ~3


def decode_osc(packet):
    """An OSC packet as a list of (address, arguments): bundles unpacked, by the spec."""
    if packet.startswith(b"#bundle\0"):
        messages, at = [], 16  # the tag and the 8-byte time tag
        while at < len(packet):
            (size,) = struct.unpack(">i", packet[at : at + 4])
            messages += decode_osc(packet[at + 4 : at + 4 + size])
            at += 4 + size
        return messages
    address, at = _string(packet, 0)
    tags, at = _string(packet, at)
    arguments = []
    for tag in tags[1:]:
        if tag == "s":
            value, at = _string(packet, at)
        elif tag in "fi":
            (value,) = struct.unpack(">f" if tag == "f" else ">i", packet[at : at + 4])
            at += 4
        else:
            raise AssertionError(f"unexpected OSC type tag {tag!r}")
        arguments.append(value)
    return [(address, arguments)]


def test_the_angles_of_a_known_track_survive_the_round_trip():
    rng = np.random.default_rng(0)
    track = np.column_stack(
        [rng.uniform(-40, 40, 200), rng.uniform(-80, 80, 200), rng.uniform(-30, 30, 200)]
    )
    packets = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as server:
        server.bind(("127.0.0.1", 0))
        server.settimeout(10)
        # The server reads while the poses are sent, as a receiver does: a burst of
        # datagrams left unread would overflow the socket's buffer.
        receiver = threading.Thread(
            target=lambda: packets.extend(server.recv(65536) for _ in range(len(track)))
        )
        receiver.start()
        sender = VMCSender("127.0.0.1", server.getsockname()[1])
        for start in range(0, len(track), 2):  # 20 ms chunks of 10 ms poses, as a stream
            sender.send(track[start : start + 2], first_time=1.0 + start / 100, frame_rate=100.0)
            time.sleep(0.001)
        receiver.join()
    assert len(packets) == len(track)
    assert sender.n_sent == len(track)
    rotations, times = [], []
    for packet in packets:
        messages = dict(decode_osc(packet))
        assert messages["/VMC/Ext/OK"] == [1]
        assert messages["/VMC/Ext/Root/Pos"][0] == "root"
        bone, *position_and_rotation = messages["/VMC/Ext/Bone/Pos"]
        assert bone == "Head" and position_and_rotation[:3] == [0.0, 0.0, 0.0]
        rotations.append(position_and_rotation[3:])
        times.append(messages["/VMC/Ext/T"][0])
    np.testing.assert_allclose(times, 1.0 + np.arange(len(track)) / 100.0, atol=1e-5)
    received = pitch_yaw_roll_from_vmc(np.array(rotations))
    np.testing.assert_allclose(received, track, atol=1e-4, rtol=0)


def test_unity_axes_of_the_package_convention():
    # In Unity (left-handed, X right, Y up, Z forward) a nod down is a positive rotation
    # about X, a turn to the subject's left a negative one about Y, a tilt of the top of
    # the head to the subject's right a negative one about Z.
    half = np.sin(np.radians(10.0))
    np.testing.assert_allclose(vmc_quaternions([[20.0, 0, 0]])[0, :3], [half, 0, 0], atol=1e-12)
    np.testing.assert_allclose(vmc_quaternions([[0, 20.0, 0]])[0, :3], [0, -half, 0], atol=1e-12)
    np.testing.assert_allclose(vmc_quaternions([[0, 0, 20.0]])[0, :3], [0, 0, -half], atol=1e-12)


def test_addresses_are_parsed_and_checked():
    assert parse_address("192.168.1.5:39540") == ("192.168.1.5", 39540)
    assert parse_address("39541") == ("127.0.0.1", 39541)
    assert parse_address("localhost") == ("localhost", 39539)
    with pytest.raises(ValueError, match="1..65535"):
        parse_address("127.0.0.1:70000")
