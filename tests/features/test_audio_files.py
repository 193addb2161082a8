"""Speech files are read by their content, whatever their name."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from sklearn_headmotion.features import read_audio
from sklearn_headmotion.features._audio_files import audio_length

WAV = Path(__file__).resolve().parents[1] / "data" / "arctic_a0007.wav"


def _encode(source, target, codec, container):
    """``source`` (a WAV) encoded by FFmpeg (PyAV) with ``codec`` in ``container``."""
    av = pytest.importorskip("av")
    waveform = read_audio(source, 16000)
    with av.open(str(target), "w", format=container) as output:
        stream = output.add_stream(codec, rate=16000)
        stream.layout = "mono"
        frame_size = stream.codec_context.frame_size or 1024
        pcm = (np.clip(waveform, -1, 1) * 32767).astype(np.int16)
        for start in range(0, len(pcm), frame_size):
            frame = av.AudioFrame.from_ndarray(
                pcm[None, start : start + frame_size], format="s16", layout="mono"
            )
            frame.sample_rate = 16000
            frame.pts = start
            for packet in stream.encode(frame):
                output.mux(packet)
        for packet in stream.encode(None):
            output.mux(packet)
    return waveform


@pytest.mark.parametrize("name", ["speech.m4a", "speech.aac", "speech.opus", "speech.bin"])
def test_a_wav_under_any_name_is_read_as_a_wav(tmp_path, name):
    path = tmp_path / name
    shutil.copy(WAV, path)
    np.testing.assert_array_equal(read_audio(path, 16000), read_audio(WAV, 16000))
    assert audio_length(path, 16000) == len(read_audio(WAV, 16000))


@pytest.mark.parametrize(
    ("name", "codec", "container"),
    [("speech.m4a", "aac", "mp4"), ("speech.opus", "libopus", "ogg"), ("take.dat", "aac", "mp4")],
)
def test_what_libsndfile_refuses_is_decoded_by_ffmpeg(tmp_path, name, codec, container):
    path = tmp_path / name
    try:
        original = _encode(WAV, path, codec, container)
    except Exception as err:  # this FFmpeg build lacks the encoder
        if "av" not in type(err).__module__:
            raise
        pytest.skip(f"no {codec} encoder: {err}")
    decoded = read_audio(path, 16000)
    # A lossy codec, with its encoder's delay: the same speech, not the same samples;
    # their loudness envelopes (20 ms frames) match at some lag under 0.1 s.
    assert abs(len(decoded) - len(original)) < 0.1 * 16000
    decoded_envelope, original_envelope = _envelope(decoded), _envelope(original)
    n = min(len(decoded_envelope), len(original_envelope)) - 5
    best = max(
        np.corrcoef(decoded_envelope[lag : lag + n], original_envelope[:n])[0, 1]
        for lag in range(5)
    )
    assert best > 0.9
    assert audio_length(path, 16000) == len(decoded)


def _envelope(waveform, frame=320):
    frames = waveform[: len(waveform) // frame * frame].reshape(-1, frame)
    return np.sqrt((frames.astype(np.float64) ** 2).mean(axis=1))


def test_what_nothing_decodes_is_an_error_naming_the_file(tmp_path):
    path = tmp_path / "speech.m4a"
    path.write_bytes(b"this is not audio at all\n" * 100)
    with pytest.raises(ValueError, match=r"speech\.m4a"):
        read_audio(path, 16000)


def test_without_pyav_the_message_names_the_extra(tmp_path, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def without_av(name, *args, **kwargs):
        if name == "av":
            raise ImportError("No module named 'av'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", without_av)
    path = tmp_path / "speech.m4a"
    path.write_bytes(b"\x00\x00\x00\x20ftypM4A " + b"\x00" * 200)
    with pytest.raises(ValueError, match=r"speech\.m4a.*needs PyAV.*\[render\]"):
        read_audio(path, 16000)
