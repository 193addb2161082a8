"""Scoring systems without a truth: their folders, their videos, the command."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from sklearn_headmotion.cli import main
from sklearn_headmotion.comparison._system_outputs import read_system_clips
from sklearn_headmotion.datasets import write_head_csv

DATA = Path(__file__).resolve().parents[1] / "data"
CLIP = DATA / "W011_front_neutral_level1_001.mp4"  # 4 s of one face, no sound track
SPEECH = DATA / "arctic_a0007.wav"


@pytest.fixture
def pose_system(tmp_path, small_corpus):
    """A system's folder of pose files, each with its speech beside it."""
    import soundfile

    folder = tmp_path / "poses"
    folder.mkdir()
    for uid, audio, head in zip(small_corpus.utterance_ids, small_corpus.audio, small_corpus.head):
        write_head_csv(folder / f"{uid}.csv", head, small_corpus.frame_rate)
        soundfile.write(folder / f"{uid}.wav", audio, small_corpus.sr)
    return folder


def test_a_folder_of_pose_files_with_their_speech(pose_system, small_corpus):
    clips = read_system_clips(pose_system, name="poses", frame_rate=25.0)
    assert clips.ids == sorted(str(u) for u in small_corpus.utterance_ids)
    assert all(m.shape[1] == 3 for m in clips.motion)
    assert abs(len(clips.energy[0]) - len(clips.motion[0])) <= 2  # per motion frame
    assert clips.speech[0][0].endswith(".wav")  # the waveform is read again, not kept
    assert clips.n_tracked == clips.n_from_cache == 0


def test_bad_folders_are_named(pose_system, tmp_path):
    first = sorted(pose_system.glob("*.wav"))[0]
    first.unlink()
    with pytest.raises(ValueError, match=rf"{first.stem}\.csv'?: no speech file beside it"):
        read_system_clips(pose_system, name="poses", frame_rate=25.0)
    (pose_system / f"{first.stem}.bvh").write_text("not read")
    with pytest.raises(ValueError, match=rf"two outputs for 1 id.*{first.stem}"):
        read_system_clips(pose_system, name="poses", frame_rate=25.0)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ValueError, match="holds no output"):
        read_system_clips(empty, name="empty", frame_rate=25.0)
    with pytest.raises(FileNotFoundError, match="folder not found"):
        read_system_clips(tmp_path / "absent", name="absent", frame_rate=25.0)


def test_the_command_scores_pose_folders_without_a_truth(pose_system, tmp_path, capsys):
    out = tmp_path / "scores"
    argv = ["score", "--predictions", f"a={pose_system}", "--predictions", f"b={pose_system}"]
    assert main([*argv, "-o", str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "| a | pose file | 10 |" in printed and "real people: median (range)" in printed
    result = json.loads((out / "results.json").read_text())
    names = [row["system"] for row in result["rows"]]
    assert names == ["a", "b", "a as tracked", "b as tracked"]
    assert [row["measured"] for row in result["rows"]] == ["pose", "pose", *["as tracked"] * 2]
    pair = result["differences"]["a - b"]
    assert pair["amplitude"][0] == 0.0 and pair["n_clips"] == 10  # the same motion
    # Rows are paired on equal terms: a pose file as it is never with a row as tracked.
    assert sorted(result["differences"]) == ["a - b", "a as tracked - b as tracked"]
    assert (out / "truth_free.md").read_text().startswith("| system | measured from | clips |")
    # Without the rows as tracked when asked.
    plain = tmp_path / "plain"
    assert main([*argv, "-o", str(plain), "--quiet", "--no-tracker-rows"]) == 0
    rows = json.loads((plain / "results.json").read_text())["rows"]
    assert [row["system"] for row in rows] == ["a", "b"]
    # Again into the same folder: refused without --overwrite, nothing changed.
    before = (out / "results.json").read_text()
    assert main([*argv, "-o", str(out), "--quiet"]) == 1
    assert "exists" in capsys.readouterr().err
    assert (out / "results.json").read_text() == before


def test_the_command_names_bad_input(pose_system, tmp_path, capsys):
    out = str(tmp_path / "out")
    twice = ["--predictions", f"a={pose_system}", "--predictions", f"a={tmp_path}"]
    assert main(["score", *twice, "-o", out]) == 1
    assert "the name 'a' is given twice" in capsys.readouterr().err
    assert (
        main(
            [
                "score",
                "--truth",
                str(pose_system),
                "--predictions",
                f"a={pose_system}",
                "--builtin",
                "-o",
                out,
            ]
        )
        == 1
    )
    assert "--builtin is for scoring without --truth" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["score", "--predictions", f"a={pose_system}", "--crop", "1:2:3", "-o", out])
    assert "X:Y:W:H" in capsys.readouterr().err
    assert not Path(out).exists()


@pytest.fixture
def video_system(tmp_path):
    """Two videos of one face (no sound track) with speech files beside them."""
    pytest.importorskip("mediapipe")
    pytest.importorskip("av")
    folder = tmp_path / "videos"
    folder.mkdir()
    for uid in ("take_a", "take_b"):
        shutil.copy(CLIP, folder / f"{uid}.mp4")
        shutil.copy(SPEECH, folder / f"{uid}.wav")
    return folder


def test_videos_are_tracked_once_and_cropped_within_their_frames(video_system, tmp_path):
    cache = tmp_path / "cache"
    first = read_system_clips(video_system, name="v", frame_rate=25.0, cache=cache)
    # The two files are copies of one video: tracked once, the copy read from the cache.
    assert first.n_tracked == 1 and first.n_from_cache == 1
    again = read_system_clips(video_system, name="v", frame_rate=25.0, cache=cache)
    assert again.n_tracked == 0 and again.n_from_cache == 2
    for a, b in zip(first.motion, again.motion):
        np.testing.assert_array_equal(a, b)
    assert np.std(first.motion[0], axis=0).max() > 0.1  # a head that moves was tracked
    with pytest.raises(ValueError, match=r"take_a\.mp4.*crop 0:0:300:300.*256x256"):
        read_system_clips(video_system, name="v", frame_rate=25.0, crop=(0, 0, 300, 300))
    panel = read_system_clips(video_system, name="v", frame_rate=25.0, crop=(0, 0, 256, 256))
    np.testing.assert_allclose(panel.motion[0], first.motion[0], atol=1e-9)


def test_a_video_without_speech_or_face_is_named(video_system):
    from sklearn_headmotion.visualization import write_video

    (video_system / "take_b.wav").unlink()
    with pytest.raises(ValueError, match=r"take_b\.mp4' has no sound track and no speech"):
        read_system_clips(video_system, name="v", frame_rate=25.0)
    shutil.copy(SPEECH, video_system / "take_b.wav")
    black = [np.zeros((128, 128, 3), np.uint8)] * 50
    write_video(video_system / "faceless.mp4", black, 25)
    shutil.copy(SPEECH, video_system / "faceless.wav")
    with pytest.warns(
        UserWarning, match=r"1 clip\(s\) left out.*faceless\.mp4: a face in only 0%"
    ):
        clips = read_system_clips(video_system, name="v", frame_rate=25.0)
    assert clips.ids == ["take_a", "take_b"]
    assert clips.omitted[0][0].endswith("faceless.mp4")


def test_with_a_truth_the_truth_free_figures_come_too(corpus_dir, small_corpus, tmp_path, capsys):
    predictions = tmp_path / "mine"
    predictions.mkdir()
    for uid, head in zip(small_corpus.utterance_ids, small_corpus.head):
        write_head_csv(predictions / f"{uid}.csv", head[::-1].copy(), small_corpus.frame_rate)
    out = tmp_path / "scores"
    argv = ["score", "--truth", str(corpus_dir), "--predictions", f"mine={predictions}"]
    assert main([*argv, "-o", str(out), "--quiet"]) == 0
    assert "Without the truth, on each utterance's own speech" in capsys.readouterr().out
    truth_free = json.loads((out / "truth_free.json").read_text())
    assert [row["system"] for row in truth_free["rows"]] == ["truth", "mine"]
    assert "truth - mine" in truth_free["differences"]
    assert (out / "results.json").is_file() and (out / "truth_free.md").is_file()


def test_videos_are_predictions_against_a_truth_too(video_system, tmp_path):
    from sklearn.utils import Bunch

    from sklearn_headmotion.comparison import read_predictions

    truth = Bunch(
        utterance_ids=["take_a", "take_b"], head=[np.zeros((99, 3))] * 2, frame_rate=25.0
    )
    cache = tmp_path / "cache"
    motion = read_predictions(video_system, truth, name="v", cache=cache)
    assert [m.shape for m in motion] == [(99, 3)] * 2
    assert np.std(motion[0], axis=0).max() > 0.1
    assert len(list((cache / "tracked").rglob("*.entry"))) == 1  # one video, two copies


def test_a_gif_is_read_with_the_speech_beside_it(video_system):
    import av

    from sklearn_headmotion.visualization import write_video

    with av.open(str(CLIP)) as container:
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
    write_video(video_system / "take_c.gif", frames, 25)
    with pytest.raises(ValueError, match=r"take_c\.gif' has no sound track and no speech"):
        read_system_clips(video_system, name="v", frame_rate=25.0)
    shutil.copy(SPEECH, video_system / "take_c.wav")
    clips = read_system_clips(video_system, name="v", frame_rate=25.0)
    assert clips.ids == ["take_a", "take_b", "take_c"]
    assert clips.speech[2][0].endswith("take_c.wav")
    assert np.std(clips.motion[2], axis=0).max() > 0.1


def test_several_takes_of_one_speech_give_the_take_diversity(pose_system, small_corpus, capsys):
    rng = np.random.default_rng(0)
    uid, head = str(small_corpus.utterance_ids[0]), small_corpus.head[0]
    (pose_system / f"{uid}.csv").rename(pose_system / f"{uid}~1.csv")
    other = head + rng.normal(scale=2.0, size=head.shape)
    write_head_csv(pose_system / f"{uid}~2.csv", other, small_corpus.frame_rate)
    clips = read_system_clips(pose_system, name="poses", frame_rate=25.0)
    assert uid in clips.ids and len(clips.ids) == 10  # one clip for the two takes
    position = clips.ids.index(uid)
    # Two takes a and a + e: their spread |e| / 2, with e of standard deviation 2.
    assert clips.diversity[position] == pytest.approx(np.sqrt(2 / np.pi), rel=0.1)
    assert np.isnan(clips.diversity[1 - position if position else 1])
    out = pose_system.parent / "scores"
    assert main(["score", "--predictions", f"a={pose_system}", "-o", str(out), "--quiet"]) == 0
    row = json.loads((out / "results.json").read_text())["rows"][0]
    assert row["diversity"] == pytest.approx(clips.diversity[position])
    assert "take diversity" in capsys.readouterr().out


def test_score_systems_in_python_gives_the_commands_figures(pose_system, tmp_path):
    from sklearn_headmotion.comparison import score_systems, write_scores

    out = tmp_path / "scores"
    argv = ["score", "--predictions", f"a={pose_system}", "--builtin", "-o", str(out)]
    assert main([*argv, "--quiet"]) == 0
    written = json.loads((out / "results.json").read_text())
    result = score_systems({"a": str(pose_system)}, builtin=True, random_state=0)
    builtin = ["builtin-natural", "builtin-energy-timed"]
    assert [r["system"] for r in result.rows] == [
        "a", *builtin, *(f"{name} as tracked" for name in ["a", *builtin])
    ]  # fmt: skip
    # What the command wrote is what Python gets, figure for figure (JSON's null for NaN).
    from sklearn_headmotion.comparison._tables import json_ready

    python = json.loads(json.dumps(json_ready(result.rows)))
    assert python == written["rows"]
    again = tmp_path / "again"
    assert sorted(Path(p).name for p in write_scores(result, again)) == sorted(
        p.name for p in out.iterdir() if not p.name.startswith(".")
    )
    assert json.loads((again / "results.json").read_text())["rows"] == python


def test_score_systems_refuses_a_name_of_the_built_in_rows(pose_system):
    from sklearn_headmotion.comparison import score_systems

    with pytest.raises(ValueError, match="'builtin-natural' is the built-in row's"):
        score_systems({"builtin-natural": str(pose_system)}, builtin=True)
    with pytest.raises(ValueError, match="builtin=True is for scoring without a truth"):
        score_systems({"a": str(pose_system)}, builtin=True, truth=make_bunch())


def make_bunch():
    from sklearn.utils import Bunch

    return Bunch(audio=[], head=[], sr=16000, frame_rate=25.0)


@pytest.mark.parametrize(
    ("file_format", "suffix"), [("liveportrait", ".pkl"), ("sadtalker", ".mat")]
)
def test_a_folder_of_a_generators_files_is_scored(pose_system, tmp_path, file_format, suffix):
    from sklearn_headmotion.datasets import read_pose, write_pose

    folder = tmp_path / file_format
    folder.mkdir()
    for csv in sorted(pose_system.glob("*.csv")):
        pose = read_pose(csv)
        write_pose(folder / f"{csv.stem}{suffix}", pose.angles, pose.frame_rate, file_format)
        shutil.copy(csv.with_suffix(".wav"), folder / f"{csv.stem}.wav")
    theirs = read_system_clips(folder, name=file_format, frame_rate=25.0)
    ours = read_system_clips(pose_system, name="poses", frame_rate=25.0)
    assert theirs.ids == ours.ids
    for a, b in zip(theirs.motion, ours.motion):
        n = min(len(a), len(b))  # the generator's rate and back: within a frame
        assert abs(len(a) - len(b)) <= 1 and np.abs(a[:n] - b[:n]).mean() < 0.5
    out = tmp_path / "scores"
    assert main(["score", "--predictions", f"gen={folder}", "-o", str(out), "--quiet"]) == 0
    rows = json.loads((out / "results.json").read_text())["rows"]
    assert [row["system"] for row in rows] == ["gen", "gen as tracked"]


def test_a_video_at_another_rate_keeps_its_speech_in_step(tmp_path):
    """A 30-frames/s video with its sound track, scored at 25: the speech's energy has
    as many frames as the motion (the sound is cut at the video's own duration)."""
    pytest.importorskip("mediapipe")
    av = pytest.importorskip("av")
    import soundfile

    from sklearn_headmotion.visualization import write_video

    with av.open(str(CLIP)) as container:
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
    speech, sr = soundfile.read(SPEECH, dtype="float32")
    folder = tmp_path / "thirty"
    folder.mkdir()
    for uid in ("a", "b"):
        write_video(
            folder / f"{uid}.mp4", frames, 30, audio=speech[: len(frames) * sr // 30], sr=sr
        )
    from sklearn_headmotion.comparison._system_outputs import clip_speech

    clips = read_system_clips(folder, name="thirty", frame_rate=25.0)
    for motion, energy, source in zip(clips.motion, clips.energy, clips.speech):
        assert len(motion) == len(energy)
        assert abs(len(motion) - len(frames) / 30 * 25) <= 1
        seconds = len(clip_speech(source, sr=16000)) / 16000  # what the built-in rows hear
        assert abs(seconds - len(frames) / 30) < 0.05


def test_a_reference_corpus_gives_one_entry_per_speaker(pose_system, tmp_path, small_corpus):
    speakers = ["anna"] * 4 + ["ben"] * 3 + ["cleo"] * 3
    ids = sorted(str(u) for u in small_corpus.utterance_ids)
    rows = "".join(f"{uid},{who}\n" for uid, who in zip(ids, speakers))
    (pose_system / "speakers.csv").write_text("utterance_id,speaker\n" + rows)
    out = tmp_path / "scores"
    argv = ["score", "--predictions", f"a={pose_system}", "--reference", str(pose_system)]
    assert main([*argv, "-o", str(out), "--quiet"]) == 0
    reference = json.loads((out / "results.json").read_text())["reference"]
    assert reference["n_clips"] == 10 and reference["n_speakers"] == 3
    assert [s["n_clips"] for s in reference["speakers"]] == [4, 3, 3]
    assert reference["range"]["amplitude"]["kind"] == "min-max of 3 speakers"
    # The system is its own reference here: inside the range on every figure it has.
    row = json.loads((out / "results.json").read_text())["rows"][0]
    assert row["verdicts"]["amplitude"]["position"] == "inside"
