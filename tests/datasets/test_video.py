"""Videos to head angles and speech, and to a corpus (needs the ``video`` extra)."""

import sys
from pathlib import Path

import numpy as np
import pytest
import soundfile

from sklearn_headmotion.cli import main
from sklearn_headmotion.datasets import extract_corpus, load_corpus, read_head_csv, read_video

av = pytest.importorskip("av")
pytest.importorskip("mediapipe")

from sklearn_headmotion.visualization import write_video  # noqa: E402

DATA = Path(__file__).parents[1] / "data"
CLIP = DATA / "W011_front_neutral_level1_001.mp4"
SPEECH = [DATA / "arctic_a0007.wav", DATA / "arctic_a0009.wav"]
RATE = 25


def _frames(path=CLIP):
    with av.open(str(path)) as container:
        return [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]


@pytest.fixture(scope="module")
def talking_video(tmp_path_factory):
    """12 s with speech, then 1 s without a face, then 8 s more with speech."""
    clip = _frames()
    clip = clip + clip[::-1]  # back and forth: no jump in the motion
    frames = clip * 2 + [np.zeros_like(clip[0])] * RATE + clip
    a, sr = soundfile.read(SPEECH[0], dtype="float32")
    b, _ = soundfile.read(SPEECH[1], dtype="float32")
    audio = np.zeros(round(len(frames) / RATE * sr), np.float32)
    for start, speech in ((0.3, a), (4.6, b), (9.4, a), (17.0, b)):
        audio[round(start * sr) : round(start * sr) + len(speech)] = speech
    path = tmp_path_factory.mktemp("video") / "talk.mp4"
    write_video(path, frames, RATE, audio=audio, sr=sr)
    return path, audio, sr, len(frames)


def test_read_video_angles_follow_the_reference_fit():
    clip = read_video(CLIP, with_audio=False)
    reference = np.loadtxt(CLIP.with_suffix(".csv"), delimiter=",", skiprows=1)[:, 1:]
    assert clip.head.shape == reference.shape and clip.frame_rate == RATE
    assert clip.audio is None and clip.tracked.all() and np.all(clip.confidence > 0.9)
    ours, theirs = clip.head - clip.head.mean(0), reference - reference.mean(0)
    # Same signs as the 3D morphable-model fit, for every angle.
    r = [np.corrcoef(ours[:, d], theirs[:, d])[0, 1] for d in range(3)]
    assert min(r) > 0.6, r


def test_rotating_the_picture_rolls_the_head(tmp_path):
    from scipy.ndimage import rotate

    frames = _frames()[:20]
    # Counter-clockwise on screen: the top of the head goes to the viewer's left, the
    # subject's right, which is positive roll.
    turned = [rotate(f, 10, reshape=False, mode="nearest") for f in frames]
    path = tmp_path / "turned.mp4"
    write_video(path, turned, RATE)
    straight = read_video(CLIP, with_audio=False).head[:20]
    rolled = read_video(path, with_audio=False).head
    assert np.allclose((rolled - straight).mean(0), [0, 0, 10], atol=2.0)


def test_read_video_audio_is_in_step_with_the_frames(talking_video):
    path, audio, sr, n_frames = talking_video
    with pytest.raises(ValueError, match=r"talk.mp4.*without a usable face.*16\.\d\d"):
        read_video(path)
    clip = read_video(path, max_gap=None)
    assert len(clip.head) == n_frames and len(clip.audio) == len(audio)
    assert np.corrcoef(clip.audio, audio)[0, 1] > 0.99
    blank = 4 * 99  # the clip is 99 frames long
    assert not clip.tracked[blank : blank + RATE].any() and clip.tracked[:blank].all()
    assert clip.gaps == [(blank / RATE, (blank + RATE - 1) / RATE)]


def test_extract_corpus_splits_at_pauses_and_skips_the_faceless_stretch(talking_video, tmp_path):
    path, _, sr, n_frames = talking_video
    out = tmp_path / "corpus"
    (report,) = extract_corpus([path], out, split_at_pauses=True)
    assert report.n_frames == n_frames and report.n_lost == RATE == report.n_unusable
    assert len(report.utterance_ids) == 4
    corpus = load_corpus(out)
    assert list(corpus.utterance_ids) == report.utterance_ids
    assert set(corpus.speakers) == {"talk"}
    assert sum(len(h) for h in corpus.head) == report.n_used <= n_frames - RATE
    for uid, head in zip(corpus.utterance_ids, corpus.head):
        info = soundfile.info(out / f"{uid}.wav")
        assert info.samplerate == 16000 and abs(info.duration * RATE - len(head)) < 1
        assert 2.0 <= len(head) / RATE <= 10.0


def test_extract_keeps_whole_videos_and_refuses_faceless_stretches(talking_video, tmp_path):
    path, _, _, _ = talking_video
    with pytest.raises(ValueError, match="talk.mp4.*split_at_pauses"):
        extract_corpus([path], tmp_path)
    assert list(tmp_path.iterdir()) == []


def _faceless_video(path):
    noise = np.random.default_rng(0).normal(scale=0.1, size=16000).astype(np.float32)
    write_video(path, [np.zeros((64, 64, 3), np.uint8)] * RATE, RATE, audio=noise, sr=16000)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda p: p.write_bytes(b"\x00\x01 not a video" * 100), "not a readable video"),
        (lambda p: _faceless_video(p), "no face"),
        (lambda p: p.write_bytes(CLIP.read_bytes()), "no audio track"),
    ],
    ids=["corrupt", "no-face", "no-audio"],
)
def test_bad_videos_are_named_and_leave_nothing(tmp_path, make, message):
    video = tmp_path / "bad.mp4"
    make(video)
    out = tmp_path / "out"
    with pytest.raises(ValueError, match=rf"bad\.mp4.*{message}|{message}.*bad\.mp4"):
        extract_corpus([video], out)
    assert not out.exists() or list(out.iterdir()) == []


def test_truncated_video_is_an_error_naming_it(tmp_path):
    video = tmp_path / "cut.mp4"
    video.write_bytes(CLIP.read_bytes()[:4000])
    with pytest.raises(ValueError, match="cut.mp4"):
        read_video(video, with_audio=False)


def test_missing_video_and_model_files_are_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.mp4"):
        read_video(tmp_path / "nope.mp4")
    with pytest.raises(FileNotFoundError, match="nope.task"):
        read_video(CLIP, with_audio=False, landmarker_model=tmp_path / "nope.task")
    bad_model = tmp_path / "bad.task"
    bad_model.write_bytes(b"not a model")
    with pytest.raises(ValueError, match="bad.task"):
        read_video(CLIP, with_audio=False, landmarker_model=bad_model)


def test_without_the_extra_the_error_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "mediapipe", None)
    with pytest.raises(ImportError, match=r"sklearn-headmotion\[video\]"):
        read_video(CLIP, with_audio=False)


def test_cli_extract_reports_lost_frames(talking_video, tmp_path, capsys):
    path, _, _, _ = talking_video
    assert main(["extract", str(path), "-o", str(tmp_path), "--split-at-pauses"]) == 0
    out = capsys.readouterr()
    assert "4 utterance(s)" in out.out and f"{RATE} frames (" in out.out
    assert "frames" in out.err  # the progress bar
    assert main(["extract", str(tmp_path / "none.mp4"), "-o", str(tmp_path)]) == 1
    assert "none.mp4" in capsys.readouterr().err


def test_variable_frame_rate_video_comes_back_on_a_constant_grid(tmp_path):
    from fractions import Fraction

    frames = _frames()
    kept = [i for i in range(len(frames)) if i % 4 != 3]  # a phone dropping frames
    path = tmp_path / "vfr.mp4"
    with av.open(str(path), "w") as container:
        stream = container.add_stream("libx264", rate=RATE)
        stream.height, stream.width = frames[0].shape[:2]
        stream.pix_fmt = "yuv420p"
        stream.codec_context.time_base = Fraction(1, 1000)
        for i in kept:
            frame = av.VideoFrame.from_ndarray(frames[i], format="rgb24")
            frame.pts, frame.time_base = i * 1000 // RATE, Fraction(1, 1000)
            container.mux(stream.encode(frame))
        container.mux(stream.encode(None))
    clip = read_video(path, with_audio=False)
    assert clip.frame_rate == RATE and len(clip.head) == len(frames)
    reference = np.loadtxt(CLIP.with_suffix(".csv"), delimiter=",", skiprows=1)[:, 1:]
    ours, theirs = clip.head - clip.head.mean(0), reference - reference.mean(0)
    assert min(np.corrcoef(ours[:, d], theirs[:, d])[0, 1] for d in range(3)) > 0.6


def test_extract_never_replaces_a_recording_without_overwrite(talking_video, tmp_path, capsys):
    path, _, _, _ = talking_video
    out = tmp_path / "corpus"
    argv = ["extract", str(path), "-o", str(out), "--split-at-pauses", "--quiet"]
    assert main(argv) == 0
    written = out / f"{path.stem}_000.csv"
    before = written.read_bytes()
    (out / "notes.txt").write_text("mine\n")
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert f"{written.with_suffix('.wav')} exists" in err and "--overwrite" in err
    assert "Traceback" not in err
    assert main([*argv, "--overwrite"]) == 0
    assert written.read_bytes() == before  # the same video, the same pose
    assert (out / "notes.txt").read_text() == "mine\n"


def test_extract_never_takes_over_a_users_folder(talking_video, tmp_path, capsys):
    path, _, _, _ = talking_video
    out = tmp_path / "corpus"
    out.mkdir()
    existing = out / f"{path.stem}_000.csv"
    existing.write_text("my own pose\n")
    for extra in ([], ["--overwrite"]):
        assert main(["extract", str(path), "-o", str(out), "--split-at-pauses", *extra]) == 1
        err = capsys.readouterr().err
        assert str(out) in err and "did not write" in err and "Traceback" not in err
        assert existing.read_text() == "my own pose\n"
        assert sorted(p.name for p in out.iterdir()) == [existing.name]


def _silent_copy(path, n_frames=40):
    """The first frames of the test clip as a video without a sound track."""
    frames = _frames()[:n_frames]
    with av.open(str(path), "w") as container:
        stream = container.add_stream("libx264", rate=RATE)
        stream.height, stream.width = frames[0].shape[:2]
        stream.pix_fmt = "yuv420p"
        for frame in frames:
            container.mux(stream.encode(av.VideoFrame.from_ndarray(frame, format="rgb24")))
        container.mux(stream.encode(None))
    return path


def test_cli_extract_writes_the_pose_of_a_video_without_sound(tmp_path, capsys):
    silent = _silent_copy(tmp_path / "silent.mp4")
    out = tmp_path / "poses"
    assert main(["extract", str(silent), "-o", str(out)]) == 1  # speech asked for
    assert "Traceback" not in capsys.readouterr().err
    assert main(["extract", str(silent), "-o", str(out), "--no-audio"]) == 0
    assert "head pose written" in capsys.readouterr().out
    angles, rate = read_head_csv(out / "silent.csv")
    assert rate == RATE and len(angles) == 40 and not (out / "silent.wav").exists()
    argv = ["extract", str(silent), "-o", str(tmp_path / "x"), "--no-audio", "--split-at-pauses"]
    assert main(argv) == 1
    assert "not with --no-audio" in capsys.readouterr().err
