"""``headmotion stream``: file, raw PCM on standard input, VMC; and ``predict`` to files."""

import io
import json
import os
import signal
import socket
import sys
import threading
from types import SimpleNamespace

import numpy as np
import pytest
import soundfile

from sklearn_headmotion import HeadMotionStream, make_talking_head_corpus
from sklearn_headmotion.cli import main
from sklearn_headmotion.systems import train_system


@pytest.fixture(scope="module")
def model_and_speech(tmp_path_factory):
    folder = tmp_path_factory.mktemp("stream")
    corpus = make_talking_head_corpus(n_utterances=5, duration=(3, 4), random_state=6)
    system = train_system("natural", corpus, quick=True)
    model = folder / "natural.pkl"
    system.save(model)
    speech = folder / "speech.wav"
    soundfile.write(speech, corpus.audio[0], corpus.sr, subtype="PCM_16")
    return system, model, speech


def expected_poses(system, speech, seed):
    stream = HeadMotionStream(system, random_state=seed)
    samples = soundfile.read(speech, dtype="float32")[0]
    chunks = [stream.push(samples[i : i + 320]) for i in range(0, len(samples), 320)]
    return np.vstack([*chunks, stream.flush()])


def test_a_file_streams_as_json_lines(model_and_speech, capsys):
    system, model, speech = model_and_speech
    argv = ["stream", str(model), str(speech), "--trust-pickle", "--seed", "4", "--quiet"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    records = [json.loads(line) for line in captured.out.splitlines()]
    assert captured.err == ""
    poses = np.array([[r["pitch"], r["yaw"], r["roll"]] for r in records])
    np.testing.assert_allclose(poses, expected_poses(system, speech, 4), atol=1e-6)
    assert records[1]["time"] == pytest.approx(0.01)


def test_raw_pcm_on_standard_input_streams_as_csv(model_and_speech, capsys, monkeypatch):
    system, model, speech = model_and_speech
    pcm = soundfile.read(speech, dtype="int16")[0].tobytes()
    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(pcm + b"\x01")))  # odd byte
    argv = ["stream", str(model), "-", "--trust-pickle", "--seed", "4", "--output-format", "csv"]
    assert main(argv) == 1  # raw PCM has no header: its rate must be given
    assert "give it with --sr" in capsys.readouterr().err
    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(pcm + b"\x01")))
    assert main([*argv, "--sr", str(system.sr)]) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert lines[0] == "time_s,pitch_deg,yaw_deg,roll_deg"
    poses = np.array([[float(v) for v in line.split(",")[1:]] for line in lines[1:]])
    np.testing.assert_allclose(poses, expected_poses(system, speech, 4), atol=1e-5)
    assert "streamed 3." in captured.err and "latency 310 ms" in captured.err


def test_raw_pcm_at_another_rate_is_resampled(model_and_speech, capsys, monkeypatch):
    from sklearn_headmotion.features._spectral import resample

    system, model, speech = model_and_speech
    wave = soundfile.read(speech, dtype="float32")[0]
    slow = (resample(wave, system.sr, 8000) * 32767).astype("<i2").tobytes()
    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(slow)))
    argv = ["stream", str(model), "-", "--sr", "8000", "--trust-pickle", "--quiet"]
    assert main([*argv, "--output-format", "csv"]) == 0
    n_poses = len(capsys.readouterr().out.splitlines()) - 1
    seconds = len(wave) / system.sr
    assert abs(n_poses / system.frame_rate - seconds) < 0.05  # not played at twice the speed


def test_vmc_output_reaches_a_receiver(model_and_speech, capsys):
    pytest.importorskip("pythonosc")
    _, model, speech = model_and_speech
    packets = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as server:
        server.bind(("127.0.0.1", 0))
        server.settimeout(0.5)

        def receive():
            while True:
                try:
                    packets.append(server.recv(65536))
                except TimeoutError:
                    return

        receiver = threading.Thread(target=receive)
        receiver.start()
        port = server.getsockname()[1]
        argv = ["stream", str(model), str(speech), "--trust-pickle", "--realtime"]
        argv += ["--vmc", f"127.0.0.1:{port}", "--output-format", "none"]
        assert main(argv) == 0
        receiver.join()
    n_poses = len(soundfile.read(speech)[0]) // 160 + 1
    assert len(packets) == n_poses
    assert all(b"/VMC/Ext/Bone/Pos" in p and b"Head" in p for p in packets)
    assert f"sent {n_poses} poses to VMC at 127.0.0.1:{port}" in capsys.readouterr().err


def test_stream_errors_are_one_line(model_and_speech, capsys, tmp_path):
    _, model, speech = model_and_speech
    assert main(["stream", str(model), "--trust-pickle"]) == 1
    assert "give one source" in capsys.readouterr().err
    assert main(["stream", str(model), str(tmp_path / "missing.wav"), "--trust-pickle"]) == 1
    assert "missing.wav" in capsys.readouterr().err
    assert main(["stream", str(model), str(speech), "--trust-pickle", "--lookahead", "-1"]) == 1
    assert "lookahead must be >= 0" in capsys.readouterr().err
    assert main(["stream", str(model), str(speech)]) == 1  # a pickle without --trust-pickle
    assert "--trust-pickle" in capsys.readouterr().err


def test_predict_writes_one_file_in_the_format_of_its_extension(model_and_speech, tmp_path):
    _, model, speech = model_and_speech
    glb = tmp_path / "take.glb"
    assert main(["predict", str(model), str(speech), "-o", str(glb), "--trust-pickle"]) == 0
    assert glb.read_bytes()[:4] == b"glTF"
    live = tmp_path / "live.csv"
    argv = ["predict", str(model), str(speech), "-o", str(live), "--format", "livelink"]
    assert main([*argv, "--trust-pickle"]) == 0
    assert live.read_text().startswith("Timecode,BlendshapeCount,")
    folder = tmp_path / "out"
    argv = ["predict", str(model), str(speech), "-o", str(folder), "--format", "glb"]
    assert main([*argv, "--trust-pickle"]) == 0
    assert (folder / "speech.glb").exists()


def test_predict_to_a_file_refuses_what_does_not_fit(model_and_speech, tmp_path, capsys):
    _, model, speech = model_and_speech
    two = ["predict", str(model), str(speech), str(speech), "-o", str(tmp_path / "x.glb")]
    assert main([*two, "--trust-pickle"]) == 1
    assert "names one file but 2 recordings" in capsys.readouterr().err
    wrong = ["predict", str(model), str(speech), "-o", str(tmp_path / "x.bvh")]
    assert main([*wrong, "--format", "livelink", "--trust-pickle"]) == 1
    assert "the livelink format's files are .csv, not" in capsys.readouterr().err
    assert not list(tmp_path.glob("x.*"))


class FakeMicrophone:
    """sounddevice's InputStream, playing a recording into the callback, then Ctrl-C."""

    speech = None

    def __init__(self, *, samplerate, channels, dtype, blocksize, callback):
        assert channels == 1 and dtype == "float32"
        self.blocksize, self.callback = blocksize, callback

    def _play(self):
        for k, start in enumerate(range(0, len(self.speech), self.blocksize)):
            block = self.speech[start : start + self.blocksize, None]
            status = SimpleNamespace(input_overflow=(k == 3))  # one block dropped
            self.callback(block, len(block), None, status)
        # The user presses Ctrl-C at once, long before the stream has caught up: what was
        # captured before still gets its poses.
        os.kill(os.getpid(), signal.SIGINT)

    def __enter__(self):
        self.thread = threading.Thread(target=self._play)
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.thread.join()


def test_the_microphone_streams_until_ctrl_c(model_and_speech, capsys, monkeypatch, request):
    system, model, speech = model_and_speech
    FakeMicrophone.speech = soundfile.read(speech, dtype="float32")[0]
    monkeypatch.setitem(sys.modules, "sounddevice", SimpleNamespace(InputStream=FakeMicrophone))
    # The stream honours Ctrl-C unless SIGINT is ignored, as where a shell started the
    # tests as a background job; the test wants it honoured.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    request.addfinalizer(lambda: signal.signal(signal.SIGINT, previous))
    argv = ["stream", str(model), "--microphone", "--trust-pickle", "--seed", "4"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    poses = np.array(
        [[r["pitch"], r["yaw"], r["roll"]] for r in map(json.loads, captured.out.splitlines())]
    )
    np.testing.assert_allclose(poses, expected_poses(system, speech, 4), atol=1e-5)
    assert "listening" in captured.err and "1 audio blocks dropped" in captured.err
