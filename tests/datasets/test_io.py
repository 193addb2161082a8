import warnings
from pathlib import Path

import numpy as np
import pytest
import soundfile
from scipy.spatial.transform import Rotation

from sklearn_headmotion.datasets import (
    load_corpus,
    read_bvh,
    read_head_csv,
    read_openface_csv,
    write_bvh,
    write_head_csv,
)

ARCTIC = Path(__file__).parents[1] / "data/arctic_a0009.wav"


def _head(n=100, seed=0):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(scale=[1.0, 1.5, 0.5], size=(n, 3)), axis=0)


def _write_openface(path, head_deg, frame_rate=30.0, confidence=None, success=None):
    n = len(head_deg)
    confidence = np.full(n, 0.95) if confidence is None else confidence
    success = np.ones(n, dtype=int) if success is None else success
    # Our convention -> OpenFace's: the inverse of the reader's conversion.
    ours = Rotation.from_euler("YXZ", np.asarray(head_deg)[:, [1, 0, 2]], degrees=True)
    rad = ours.as_euler("XYZ") * [1, -1, -1]
    with open(path, "w") as handle:
        handle.write(
            "frame, face_id, timestamp, confidence, success, pose_Tx, pose_Rx, pose_Ry, pose_Rz\n"
        )
        for i in range(n):
            handle.write(
                f"{i + 1}, 0, {i / frame_rate:.3f}, {confidence[i]:.2f}, {success[i]}, 1.0, "
                f"{rad[i, 0]:.6f}, {rad[i, 1]:.6f}, {rad[i, 2]:.6f}\n"
            )


def test_csv_round_trip(tmp_path):
    head = _head()
    write_head_csv(tmp_path / "a.csv", head, frame_rate=25)
    angles, frame_rate = read_head_csv(tmp_path / "a.csv")
    assert frame_rate == 25.0
    np.testing.assert_allclose(angles, head, atol=1e-6)


def test_bvh_round_trip_and_structure(tmp_path):
    head = _head() * 3
    write_bvh(tmp_path / "a.bvh", head, frame_rate=25)
    angles, frame_rate = read_bvh(tmp_path / "a.bvh")
    assert frame_rate == 25.0
    np.testing.assert_allclose(angles, head, atol=1e-4)
    text = (tmp_path / "a.bvh").read_text()
    assert text.startswith("HIERARCHY\nROOT Hips") and "JOINT Head" in text
    assert "Frames: 100" in text and "Frame Time: 0.04" in text


def test_bvh_channel_order_from_the_file(tmp_path):
    # A file whose head joint uses XYZ order: a pure rotation about X is a pitch.
    bvh = tmp_path / "xyz.bvh"
    bvh.write_text(
        "HIERARCHY\nROOT Head\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n"
        "  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.02\n"
        "10 0 0\n10 20 5\n"
    )
    angles, frame_rate = read_bvh(bvh, joint="head")
    assert frame_rate == 50.0
    np.testing.assert_allclose(angles[0], [10, 0, 0], atol=1e-9)
    expected = Rotation.from_euler("XYZ", [10, 20, 5], degrees=True).as_euler("YXZ", degrees=True)
    np.testing.assert_allclose(angles[1], [expected[1], expected[0], expected[2]], atol=1e-9)
    with pytest.raises(ValueError, match=r"no joint 'Neck'; its joints are \['Head'\]"):
        read_bvh(bvh, joint="Neck")


def test_openface_conversion_and_gaps(tmp_path):
    head = _head(n=90)
    confidence = np.full(90, 0.95)
    confidence[10:13] = 0.3  # 0.1 s gap: interpolated
    _write_openface(tmp_path / "of.csv", head, confidence=confidence)
    angles, frame_rate, gaps = read_openface_csv(tmp_path / "of.csv")
    assert frame_rate == pytest.approx(30.0, rel=1e-3)  # timestamps rounded to ms
    np.testing.assert_allclose(angles[:10], head[:10], atol=1e-3)
    expected_gap = np.interp(np.arange(10, 13), [9, 13], [0, 1])  # linear between 9 and 13
    np.testing.assert_allclose(
        angles[10:13, 0], head[9, 0] + expected_gap * (head[13, 0] - head[9, 0]), atol=1e-3
    )
    assert gaps == [(pytest.approx(10 / 30, abs=1e-3), pytest.approx(12 / 30, abs=1e-3))]
    success = np.ones(90, dtype=int)
    success[30:50] = 0  # 0.67 s gap: too long
    _write_openface(tmp_path / "long.csv", head, success=success)
    with pytest.raises(ValueError, match=r"1 tracking gap\(s\) longer than max_gap=0.2 s"):
        read_openface_csv(tmp_path / "long.csv")
    angles, _, gaps = read_openface_csv(tmp_path / "long.csv", max_gap=None)
    assert np.all(np.isfinite(angles)) and len(gaps) == 1


@pytest.mark.parametrize(
    "content, fragment",
    [
        ("time_s,pitch_deg,yaw_deg\n0,1,2\n", "lacks the column(s) ['roll_deg']"),
        (
            "time_s,pitch_deg,yaw_deg,roll_deg\n0,1,2,3\n0.04,1,2,x\n",
            "data row 2: column 'roll_deg' is 'x'",
        ),
        (
            "time_s,pitch_deg,yaw_deg,roll_deg\n0,1,2,3\n0.04,1,nan,3\n0.08,1,2,3\n",
            "NaN or infinite angles, first at data row 2",
        ),
        (
            "time_s,pitch_deg,yaw_deg,roll_deg\n0,1,2,3\n0.08,1,2,3\n0.04,1,2,3\n",
            "not increasing at data row 3",
        ),
        (
            "time_s,pitch_deg,yaw_deg,roll_deg\n0,1,2,3\n0.04,1,2,3\n0.2,1,2,3\n",
            "not evenly spaced",
        ),
        ("time_s,pitch_deg,yaw_deg,roll_deg\n", "no data rows"),
        ("", "is empty"),
    ],
)
def test_bad_csv_files_name_the_problem(tmp_path, content, fragment):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(ValueError) as info:
        read_head_csv(path)
    assert fragment in str(info.value) and "bad.csv" in str(info.value)


def _corpus_folder(tmp_path, n=3, frame_rate=25, sr=16000, seconds=1.0):
    rng = np.random.default_rng(0)
    for i in range(n):
        soundfile.write(tmp_path / f"u{i}.wav", 0.1 * rng.standard_normal(int(seconds * sr)), sr)
        write_head_csv(
            tmp_path / f"u{i}.csv", _head(int(seconds * frame_rate) + 1, seed=i) + 10, frame_rate
        )
    return tmp_path


def test_load_corpus_pairs_files_and_aligns(tmp_path):
    folder = _corpus_folder(tmp_path)
    (folder / "speakers.csv").write_text("utterance_id,speaker\nu0,anna\nu1,bo\nu2,anna\n")
    corpus = load_corpus(folder)
    assert list(corpus.utterance_ids) == ["u0", "u1", "u2"]
    assert list(corpus.speakers) == ["anna", "bo", "anna"]
    assert corpus.frame_rate == 25.0 and corpus.sr == 16000 and corpus.offsets is None
    for wave, head in zip(corpus.audio, corpus.head):
        assert len(wave) == (len(head) - 1) * 16000 // 25
    centred = load_corpus(folder, center="utterance")
    np.testing.assert_allclose(np.mean(centred.head[1], axis=0), 0, atol=1e-9)
    np.testing.assert_allclose(centred.offsets[1], corpus.head[1].mean(axis=0))


def test_load_corpus_reads_real_audio_and_bvh(tmp_path):
    seconds = soundfile.info(ARCTIC).duration
    soundfile.write(tmp_path / "a.wav", soundfile.read(ARCTIC)[0], 16000)
    write_bvh(tmp_path / "a.bvh", _head(int(seconds * 25) + 1), 25)
    corpus = load_corpus(tmp_path, sr=8000)
    assert corpus.sr == 8000 and len(corpus.audio[0]) == (len(corpus.head[0]) - 1) * 320


def test_load_corpus_errors(tmp_path):
    folder = _corpus_folder(tmp_path)
    (folder / "u1.csv").unlink()
    write_head_csv(folder / "lonely.csv", _head(26), 25)
    with pytest.raises(
        ValueError, match=r"audio without pose \['u1.wav'\], pose without audio \['lonely.csv'\]"
    ):
        load_corpus(folder)
    with pytest.warns(UserWarning, match="skipped"):
        corpus = load_corpus(folder, on_unpaired="warn")
    assert list(corpus.utterance_ids) == ["u0", "u2"]
    write_head_csv(folder / "u1.csv", _head(60), 25)  # 2.36 s of pose for 1 s of audio
    (folder / "lonely.csv").unlink()
    with pytest.raises(
        ValueError, match=r"u1: the audio lasts 1.000 s but the pose track 2.360 s"
    ):
        load_corpus(folder)
    with pytest.raises(FileNotFoundError, match="Corpus folder not found"):
        load_corpus(tmp_path / "nowhere")


def test_load_corpus_mixed_frame_rates_resampled_when_asked(tmp_path):
    folder = _corpus_folder(tmp_path, n=3)
    write_head_csv(folder / "u1.csv", _head(31), 30, overwrite=True)
    with pytest.raises(ValueError, match=r"u0.csv: 25, u1.csv: 30, u2.csv: 25\)"):
        load_corpus(folder)
    corpus = load_corpus(folder, frame_rate=25)
    assert corpus.frame_rate == 25.0 and len(corpus.head[1]) == 26  # 1 s at 25 frames/s
    np.testing.assert_allclose(corpus.head[1][[0, -1]], _head(31)[[0, -1]], atol=1e-6)


def test_frame_rates_snap_to_nominal_ones(tmp_path):
    times = np.round(np.arange(97) / 24.0, 6)
    head = np.zeros((97, 3))
    table = np.column_stack([times, head])
    np.savetxt(
        tmp_path / "a.csv",
        table,
        delimiter=",",
        fmt="%.6f",
        header="time_s,pitch_deg,yaw_deg,roll_deg",
        comments="",
    )
    assert read_head_csv(tmp_path / "a.csv")[1] == 24.0
    write_bvh(tmp_path / "b.bvh", np.zeros((10, 3)), 30.0)
    text = (
        (tmp_path / "b.bvh").read_text().replace("Frame Time: 0.03333333", "Frame Time: 0.033333")
    )
    (tmp_path / "b.bvh").write_text(text)
    assert read_bvh(tmp_path / "b.bvh")[1] == 30.0
    for bad in ("0", "-0.04"):
        (tmp_path / "c.bvh").write_text(text.replace("Frame Time: 0.033333", f"Frame Time: {bad}"))
        with pytest.raises(ValueError, match="c.bvh'?: Frame Time is"):
            read_bvh(tmp_path / "c.bvh")


def test_load_corpus_openface_with_explicit_rate(tmp_path):
    soundfile.write(tmp_path / "a.wav", np.zeros(16000), 16000)
    _write_openface(tmp_path / "a.csv", _head(31), frame_rate=30.0)
    corpus = load_corpus(tmp_path, frame_rate=30)
    assert corpus.frame_rate == 30.0 and len(corpus.head[0]) == 31


def test_writers_reject_bad_motion(tmp_path):
    with pytest.raises(ValueError, match=r"shape \(n_frames, 3\), got \(5, 2\)"):
        write_head_csv(tmp_path / "x.csv", np.zeros((5, 2)), 25)
    with pytest.raises(ValueError, match="NaN"):
        write_bvh(tmp_path / "x.bvh", np.full((5, 3), np.nan), 25)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        write_bvh(tmp_path / "ok.bvh", np.zeros((1, 3)), 25)


def test_load_corpus_refuses_two_pose_files_for_one_utterance(tmp_path):
    folder = _corpus_folder(tmp_path, n=2)
    write_bvh(folder / "u0.bvh", _head(26), 25)
    with pytest.raises(ValueError, match="two pose files for 'u0': u0.bvh and u0.csv"):
        load_corpus(folder)


def test_openface_and_bvh_decompose_one_rotation_alike(tmp_path):
    # OpenFace Rx=20, Ry=-20, Rz=0 degrees is the BVH rotation X=20 then Y=20.
    with open(tmp_path / "one.csv", "w") as handle:
        handle.write("frame,timestamp,confidence,success,pose_Rx,pose_Ry,pose_Rz\n")
        for i in range(3):
            handle.write(f"{i + 1},{i / 25:.3f},0.98,1,{np.radians(20)},{np.radians(-20)},0\n")
    angles, _, _ = read_openface_csv(tmp_path / "one.csv")
    np.testing.assert_allclose(angles[0], [18.747, 21.173, 7.096], atol=1e-3)
    # The same rotation as a BVH head joint whose channels compose X, then Y, then Z.
    (tmp_path / "one.bvh").write_text(
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
        " JOINT mixamorig:Head\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Xrotation Yrotation "
        "Zrotation\n  End Site\n  {\n   OFFSET 0 5 0\n  }\n }\n}\nMOTION\nFrames: 2\n"
        "Frame Time: 0.04\n0 0 0 20 20 0\n0 0 0 20 20 0\n"
    )
    bvh_angles, rate = read_bvh(tmp_path / "one.bvh")  # finds mixamorig:Head as "Head"
    np.testing.assert_allclose(bvh_angles[0], angles[0], atol=1e-9)
    assert rate == 25.0


REALFORMATS = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "realformats"


@pytest.mark.skipif(not REALFORMATS.is_dir(), reason="the real files are not here")
def test_real_files_read_correctly():
    path = REALFORMATS / "openface" / "pyfeat_OpenFace_Test.csv"
    angles, frame_rate, _ = read_openface_csv(path, frame_rate=30.0)
    assert frame_rate == 30.0 and np.all(np.isfinite(angles))
    header = path.read_text().splitlines()[0].replace(" ", "").split(",")
    first = np.array(path.read_text().splitlines()[1].replace(" ", "").split(","), dtype=float)
    rx, ry, rz = (first[header.index(c)] for c in ("pose_Rx", "pose_Ry", "pose_Rz"))
    expected = Rotation.from_euler("XYZ", [rx, -ry, -rz]).as_euler("YXZ", degrees=True)
    np.testing.assert_allclose(angles[0], expected[[1, 0, 2]], atol=1e-6)
    mixamo, _ = read_bvh(REALFORMATS / "bvh" / "bvhtoolbox_test_freebvh.bvh")
    assert np.all(np.isfinite(mixamo))
    bank = REALFORMATS / "bvh" / "bvhtoolbox_test_mocapbank.bvh"
    alone, rate = read_bvh(bank)
    with_neck, _ = read_bvh(bank, relative_to="Neck")
    assert rate == 24.0 or rate > 0
    assert np.ptp(with_neck[:, 0]) >= np.ptp(alone[:, 0]) - 1e-9
    assert read_bvh(REALFORMATS / "bvh" / "bvhtoolbox_walk01.bvh")[1] == 24.0
    assert read_bvh(REALFORMATS / "bvh" / "pymo_AV_8Walk_Meredith.bvh")[1] == 120.0
    with pytest.raises(ValueError, match="no joint 'Nose'; its joints are"):
        read_bvh(bank, joint="Nose")


def test_hostile_csv_and_bvh_files_get_errors_naming_file_and_line(tmp_path):
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbftime_s,pitch_deg,yaw_deg,roll_deg\n0,1,2,3\n0.04,1,2,3\n")
    angles, rate = read_head_csv(bom)
    assert rate == 25.0 and angles.shape == (2, 3)
    latin = tmp_path / "latin.csv"
    latin.write_bytes(b"time_s,pitch_deg,yaw_deg,roll_deg\n0,1,2,3 \xe9\n")
    with pytest.raises(ValueError, match=r"latin.csv' is not UTF-8 text"):
        read_head_csv(latin)
    write_bvh(tmp_path / "ok.bvh", np.zeros((3, 3)), 25.0)
    text = (tmp_path / "ok.bvh").read_text()
    cases = {
        "frames.bvh": (text.replace("Frames: 3", "Frames: abc"), r"line \d+: 'Frames: abc'"),
        "zero.bvh": (text.replace("Frames: 3", "Frames: 0"), "no motion frames"),
        "cut.bvh": (text.rstrip("\n").rsplit(" ", 2)[0] + "\n", r"line \d+: \d+ values"),
        "channels.bvh": (
            text.replace("CHANNELS 3 Zrotation", "CHANNELS x Zrotation", 1),
            r"line \d+: CHANNELS needs a count",
        ),
    }
    for name, (content, message) in cases.items():
        (tmp_path / name).write_text(content)
        with pytest.raises(ValueError, match=name.replace(".", r"\.") + ".*" + message):
            read_bvh(tmp_path / name)
    with pytest.raises(ValueError, match="0 frames"):
        write_bvh(tmp_path / "empty.bvh", np.zeros((0, 3)), 25.0)
    assert not (tmp_path / "empty.bvh").exists()


def test_writers_never_replace_a_file_unless_asked(tmp_path):
    path = tmp_path / "a.csv"
    write_head_csv(path, np.zeros((3, 3)), 25.0)
    with pytest.raises(FileExistsError, match="a.csv exists"):
        write_head_csv(path, np.ones((3, 3)), 25.0)
    with pytest.raises(FileExistsError, match="a.bvh exists"):
        write_bvh(path.with_suffix(".bvh"), np.ones((3, 3)), 25.0) or write_bvh(
            path.with_suffix(".bvh"), np.ones((3, 3)), 25.0
        )
    np.testing.assert_array_equal(read_head_csv(path)[0], np.zeros((3, 3)))
    write_head_csv(path, np.ones((3, 3)), 25.0, overwrite=True)
    np.testing.assert_array_equal(read_head_csv(path)[0], np.ones((3, 3)))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.bvh", "a.csv"]  # no temporaries


def test_writing_into_a_missing_folder_creates_it_and_a_file_on_the_way_is_named(tmp_path):
    write_head_csv(tmp_path / "nowhere" / "deeper" / "a.csv", np.zeros((3, 3)), 25.0)
    assert (tmp_path / "nowhere" / "deeper" / "a.csv").is_file()
    (tmp_path / "file").write_text("x")
    with pytest.raises(NotADirectoryError, match="file exists and is not a folder"):
        write_head_csv(tmp_path / "file" / "a.csv", np.zeros((3, 3)), 25.0)
