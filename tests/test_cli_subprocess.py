"""The command line as a new user meets it, through a real process each time."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import soundfile

from sklearn_headmotion.datasets import write_head_csv

DATA = Path(__file__).resolve().parent / "data"
SPEECH = DATA / "arctic_a0007.wav"


def headmotion(*argv, cwd, stdin=None):
    """``headmotion ARGV`` in a new process: its exit status, stdout and stderr."""
    done = subprocess.run(
        [sys.executable, "-m", "sklearn_headmotion.cli", *map(str, argv)],
        cwd=cwd,
        input=stdin,
        capture_output=True,
        timeout=300,
    )
    return done.returncode, done.stdout.decode(), done.stderr.decode()


def _pose_csv(path):
    return np.loadtxt(path, delimiter=",", skiprows=1)[:, 1:]


def _mp4_with_speech(path, wave, sr):
    """An MP4 holding ``wave`` as its AAC audio track (written with PyAV)."""
    av = pytest.importorskip("av")
    with av.open(str(path), "w") as container:
        stream = container.add_stream("aac", rate=sr)
        stream.layout = "mono"
        for start in range(0, len(wave), 1024):
            chunk = wave[start : start + 1024].astype(np.float32)[None, :]
            frame = av.AudioFrame.from_ndarray(chunk, format="flt", layout="mono")
            frame.sample_rate = sr
            for packet in stream.encode(frame):
                container.mux(packet)
        for packet in stream.encode(None):
            container.mux(packet)


def test_the_same_speech_gives_the_same_take_in_any_encoding(tmp_path):
    wave, sr = soundfile.read(SPEECH, dtype="float32")
    stereo = np.column_stack([wave, wave])
    from sklearn_headmotion.features._spectral import resample

    stereo = np.column_stack([resample(channel, sr, 44100) for channel in stereo.T])
    soundfile.write(tmp_path / "b.flac", stereo, 44100)
    _mp4_with_speech(tmp_path / "c.mp4", wave, sr)
    files = [SPEECH, tmp_path / "b.flac", tmp_path / "c.mp4"]
    status, _, err = headmotion("predict", "natural", *files, "-o", "out", cwd=tmp_path)
    assert status == 0, err
    takes = [_pose_csv(tmp_path / "out" / f"{Path(f).stem}.csv") for f in files]
    n = min(map(len, takes))
    spreads = [t[:n, 0].std() for t in takes]
    # One take (seed 0) whatever the encoding: only what resampling and AAC change.
    assert max(spreads) / min(spreads) < 1.15, spreads
    for other in takes[1:]:
        assert np.corrcoef(takes[0][:n, 0], other[:n, 0])[0, 1] > 0.9
    # The same file twice: the same take; --seed draws another.
    headmotion("predict", "natural", SPEECH, "-o", "again", cwd=tmp_path)
    np.testing.assert_array_equal(_pose_csv(tmp_path / "again" / f"{SPEECH.stem}.csv"), takes[0])
    headmotion("predict", "natural", SPEECH, "-o", "seed1", "--seed", "1", cwd=tmp_path)
    other_seed = _pose_csv(tmp_path / "seed1" / f"{SPEECH.stem}.csv")
    assert np.abs(other_seed - takes[0]).max() > 0.5


def test_predict_and_stream_draw_the_same_take(tmp_path):
    status, _, err = headmotion(
        "predict", "natural", SPEECH, "-o", "out", "--frame-rate", "100", cwd=tmp_path
    )
    assert status == 0, err
    predicted = _pose_csv(tmp_path / "out" / f"{SPEECH.stem}.csv")
    status, out, err = headmotion(
        "stream", "natural", SPEECH, "--output-format", "csv", "--lookahead", "60", "--quiet",
        cwd=tmp_path,
    )  # fmt: skip
    assert status == 0, err
    streamed = np.array([[float(v) for v in line.split(",")[1:]] for line in out.splitlines()[1:]])
    n = min(len(streamed), len(predicted))
    np.testing.assert_allclose(streamed[:n], predicted[:n], atol=2e-3)  # CSV rounding


def test_video_speech_needs_pyav_or_names_the_extra(tmp_path):
    code = (
        "import sys; sys.modules['av'] = None; "
        "from sklearn_headmotion.cli import main; sys.exit(main(sys.argv[1:]))"
    )
    (tmp_path / "talk.mp4").write_bytes(b"\x00\x00\x00\x18ftypmp42")
    done = subprocess.run(
        [sys.executable, "-c", code, "predict", "natural", "talk.mp4", "-o", "out"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 1
    assert "sklearn-headmotion[render]" in done.stderr and "Traceback" not in done.stderr


def test_output_names_that_would_mislead_are_refused(tmp_path):
    status, _, err = headmotion("predict", "natural", SPEECH, "-o", "result.wav", cwd=tmp_path)
    assert status == 1 and "named like a .wav file" in err
    assert not (tmp_path / "result.wav").exists()

    corpus = tmp_path / "me"
    corpus.mkdir()
    (corpus / "a.wav").write_bytes(SPEECH.read_bytes())
    n_frames = int(soundfile.info(SPEECH).duration * 25)
    write_head_csv(corpus / "a.csv", np.zeros((n_frames, 3)), 25)
    status, _, err = headmotion(
        "adapt", "natural", "--corpus", corpus, "-o", "me.pkl", cwd=tmp_path
    )
    assert status == 1 and "Name it me.skops" in err and not (tmp_path / "me.pkl").exists()


def test_raw_pcm_on_standard_input_needs_its_rate(tmp_path):
    pcm = (soundfile.read(SPEECH, dtype="int16")[0]).tobytes()
    status, _, err = headmotion("stream", "natural", "-", cwd=tmp_path, stdin=pcm)
    assert status == 1 and "--sr" in err and "Traceback" not in err
    status, out, err = headmotion(
        "stream", "natural", "-", "--sr", "16000", "--output-format", "csv", cwd=tmp_path,
        stdin=pcm,
    )  # fmt: skip
    assert status == 0, err
    assert abs(len(out.splitlines()) - 1 - len(pcm) / 2 / 160) <= 2  # 100 poses per second


@pytest.mark.extra("secure")
def test_messages_name_flags_not_keywords(tmp_path):
    for _ in range(2):
        status, _, err = headmotion("predict", "natural", SPEECH, "-o", "p.csv", cwd=tmp_path)
    assert status == 1 and "without --overwrite" in err and "overwrite=True" not in err
    corpus = tmp_path / "me"
    corpus.mkdir()
    for name in ("a", "b"):
        (corpus / f"{name}.wav").write_bytes(SPEECH.read_bytes())
    write_head_csv(corpus / "a.csv", np.zeros((int(soundfile.info(SPEECH).duration * 25), 3)), 25)
    argv = ["train", "--corpus", corpus, "--model", "mean-pose", "-o", "m.skops", "--quiet"]
    status, _, err = headmotion(*argv, cwd=tmp_path)
    assert status == 1 and "Pass --skip-unpaired to skip them." in err
    status, _, err = headmotion(*argv, "--skip-unpaired", cwd=tmp_path)
    assert status == 0 and err.startswith("headmotion: warning: Unpaired files")
    assert err.count("\n") == 1  # one line


def test_render_draws_the_models_next_take_beside_its_own_output(tmp_path):
    pytest.importorskip("av")
    status, _, err = headmotion("predict", "natural", SPEECH, "-o", "take.csv", cwd=tmp_path)
    assert status == 0, err
    argv = ["render", "--model", "natural", "--motion", "take.csv", "--audio", SPEECH]
    status, _, err = headmotion(*argv, "-o", "both.mp4", "--size", "48", cwd=tmp_path)
    assert status == 0, err
    assert "take is natural's take of seed 0: drawing seed 1 beside it" in err
