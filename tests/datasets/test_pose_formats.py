"""The registry of pose formats: every writable format read back, the generators' own files,
templates kept, safe pickles, bad files named."""

import pickle
import warnings

import numpy as np
import pytest
import scipy.io

from sklearn_headmotion.cli import main
from sklearn_headmotion.datasets import POSE_FORMATS, read_pose, write_pose
from sklearn_headmotion.datasets._generator_formats import CONVENTIONS
from sklearn_headmotion.exceptions import PoseFileError
from tests.shared_data import SHARED_DATA

GENERATORS = SHARED_DATA / "generator_formats"
needs_generator_files = pytest.mark.skipif(
    not GENERATORS.is_dir(), reason="the generators' example files are not on this machine"
)
#: The file each format that is both written and read is written to.
WRITTEN = {n: f"take{f.suffix}" for n, f in POSE_FORMATS.items() if f.read and f.write}


def _motion(n_frames=120, seed=0):
    """Smooth head motion of a few degrees, first frame 0 (AniPortrait's is relative)."""
    rng = np.random.default_rng(seed)
    steps = rng.normal(0.0, 0.8, (n_frames, 3))
    steps[0] = 0.0
    return np.cumsum(steps, axis=0)


@pytest.mark.parametrize("name", sorted(WRITTEN))
def test_every_writable_format_reads_back_the_written_angles(tmp_path, name):
    rate = POSE_FORMATS[name].frame_rate or 25.0  # the format's own rate: no resampling
    head = _motion()
    path = write_pose(tmp_path / WRITTEN[name], head, rate, name)
    pose = read_pose(path, name)
    assert pose.format == name and pose.frame_rate == rate
    assert pose.angles.shape == head.shape
    np.testing.assert_allclose(pose.angles, head, atol=1e-4)  # degrees


def test_the_format_is_told_from_the_content_where_extensions_are_shared(tmp_path):
    head = _motion()
    for name, file in (("anitalker", "a.npy"), ("aniportrait", "b.npy")):
        write_pose(tmp_path / file, head, 25.0, name)
    for name, file in (("styletalk", "c.mat"), ("sadtalker", "d.mat")):
        write_pose(tmp_path / file, head, 25.0, name)
    found = {f: read_pose(tmp_path / f).format for f in ("a.npy", "b.npy", "c.mat", "d.mat")}
    assert found == {"a.npy": "anitalker", "b.npy": "aniportrait", "c.mat": "styletalk",
                     "d.mat": "sadtalker"}  # fmt: skip
    assert read_pose(tmp_path / "c.mat", "dreamtalk").format == "styletalk"
    with pytest.raises(ValueError, match="several formats"):
        write_pose(tmp_path / "e.npy", head, 25.0)


def test_a_writer_gives_the_speechs_length_at_the_generators_rate(tmp_path):
    head = _motion(250)  # 10 s at 25 frames/s
    pose = read_pose(write_pose(tmp_path / "p.npy", head, 25.0, "aniportrait"))
    assert pose.frame_rate == 30.0 and abs(len(pose.angles) - 299) <= 1  # 10 s at 30/s


def test_liveportraits_rotations_are_rotations(tmp_path):
    path = write_pose(tmp_path / "t.pkl", _motion() * 3, 25.0)
    with open(path, "rb") as handle:
        template = pickle.load(handle)  # the package's own file, as LivePortrait loads it
    matrices = np.concatenate([frame["R"] for frame in template["motion"]])
    assert template["n_frames"] == len(matrices) == 120 and template["output_fps"] == 25
    products = matrices @ np.transpose(matrices, (0, 2, 1))
    np.testing.assert_allclose(products, np.broadcast_to(np.eye(3), products.shape), atol=1e-5)
    np.testing.assert_allclose(np.linalg.det(matrices), 1.0, atol=1e-5)
    assert {"scale", "R", "exp", "t"} <= set(template["motion"][0])
    assert len(template["c_eyes_lst"]) == len(template["c_lip_lst"]) == 120


@needs_generator_files
def test_liveportraits_example_templates_read_and_the_shake_is_a_yaw():
    for path in sorted((GENERATORS / "liveportrait").glob("*.pkl")):
        pose = read_pose(path)
        assert pose.format == "liveportrait" and len(pose.angles) > 10, path.name
        assert np.all(np.abs(pose.angles) < 60), path.name
    pitch, yaw, roll = read_pose(GENERATORS / "liveportrait" / "shake_face.pkl").angles.std(axis=0)
    assert yaw >= 3 * max(pitch, roll)


@needs_generator_files
def test_a_template_keeps_every_field_but_the_rotation(tmp_path):
    template = GENERATORS / "liveportrait" / "d5.pkl"  # older keys: R_d, c_d_*_lst
    with open(template, "rb") as handle:
        original = pickle.load(handle)
    n = original["n_frames"]
    path = write_pose(tmp_path / "mine.pkl", _motion(n), 30.0, template=template)
    with open(path, "rb") as handle:
        written = pickle.load(handle)
    assert written["output_fps"] == original["output_fps"] and written["n_frames"] == n
    for mine, theirs in zip(written["motion"], original["motion"]):
        assert set(mine) == set(theirs)
        for key in theirs:
            if key != "R_d":
                np.testing.assert_array_equal(mine[key], theirs[key])
    for key in ("c_d_eyes_lst", "c_d_lip_lst"):
        for mine, theirs in zip(written[key], original[key]):
            np.testing.assert_array_equal(mine, theirs)
    np.testing.assert_allclose(read_pose(path).angles, _motion(n), atol=1e-4)


@needs_generator_files
def test_a_shorter_or_longer_template_is_warned_about(tmp_path):
    template = GENERATORS / "dreamtalk" / "RichardShelby_front_neutral_level1_001.mat"
    original = scipy.io.loadmat(template)
    with pytest.warns(UserWarning, match="its first 100 are used"):
        path = write_pose(tmp_path / "short.mat", _motion(100), 25.0, "dreamtalk",
                          template=template)  # fmt: skip
    written = scipy.io.loadmat(path)
    keep = np.ones(257, bool)
    keep[224:227] = False
    np.testing.assert_array_equal(written["coeff"][:, keep], original["coeff"][:100, keep])
    np.testing.assert_array_equal(written["transform_params"], original["transform_params"][:100])
    short = tmp_path / "three.mat"
    scipy.io.savemat(short, {"coeff": original["coeff"][:3],
                             "transform_params": original["transform_params"][:3]})  # fmt: skip
    with pytest.warns(UserWarning, match="forwards and backwards"):
        path = write_pose(tmp_path / "long.mat", _motion(10), 25.0, "styletalk", template=short)
    assert len(scipy.io.loadmat(path)["coeff"]) == 10


@needs_generator_files
def test_the_generators_other_examples_read():
    pose = read_pose(GENERATORS / "aniportrait" / "pose_temp.npy")
    assert (
        pose.format == "aniportrait" and pose.frame_rate == 30.0 and pose.angles.shape == (165, 3)
    )
    mat = read_pose(GENERATORS / "dreamtalk" / "RichardShelby_front_neutral_level1_001.mat")
    assert mat.format == "styletalk" and mat.angles.shape == (2077, 3)
    assert np.all(np.abs(mat.angles) < 45)


def test_a_pickle_that_would_run_code_is_refused_and_runs_nothing(tmp_path):
    victim = tmp_path / "written_by_the_payload.txt"

    class Payload:
        def __reduce__(self):
            return (open, (str(victim), "w"))

    path = tmp_path / "evil.pkl"
    path.write_bytes(pickle.dumps({"n_frames": 1, "motion": [Payload()]}))
    with pytest.raises(PoseFileError, match=r"evil\.pkl.*names (_?io|builtins)\.open") as info:
        read_pose(path)
    assert info.value.path == str(path) and not victim.exists()
    objects = tmp_path / "objects.pkl"
    objects.write_bytes(pickle.dumps({"motion": np.array([{}, {}], dtype=object)}))
    with pytest.raises(PoseFileError, match="objects"):
        read_pose(objects)


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("cut.pkl", b"\x80\x04\x95", "not a readable pickle"),
        ("notemplate.pkl", pickle.dumps({"n_frames": 2}), "not a LivePortrait template"),
        ("wide.npy", None, r"shape \(5, 4\)"),
        ("other.mat", None, "neither StyleTalk"),
    ],
)
def test_a_file_of_another_kind_is_named(tmp_path, name, content, message):
    path = tmp_path / name
    if name.endswith(".npy"):
        np.save(path, np.zeros((5, 4)))
    elif name.endswith(".mat"):
        scipy.io.savemat(path, {"something": np.zeros((5, 3))})
    else:
        path.write_bytes(content)
    with pytest.raises(PoseFileError, match=message) as info:
        read_pose(path)
    assert name in str(info.value)


def test_a_template_missing_its_rotation_is_refused_and_nothing_is_written(tmp_path):
    template = tmp_path / "bad.pkl"
    template.write_bytes(pickle.dumps({"motion": [{"exp": np.zeros((1, 21, 3))}]}))
    with pytest.raises(PoseFileError, match="frame 0 has no rotation"):
        write_pose(tmp_path / "out.pkl", _motion(), 25.0, template=template)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.pkl"]
    with pytest.raises(ValueError, match="takes no template"):
        write_pose(tmp_path / "out.npy", _motion(), 25.0, "anitalker", template=template)


def test_anitalkers_range_is_clipped_with_a_warning(tmp_path):
    head = _motion()
    head[10, 1] = 120.0
    with pytest.warns(UserWarning, match=r"beyond \+-90 degrees"):
        path = write_pose(tmp_path / "wide.npy", head, 25.0, "anitalker")
    assert np.abs(np.load(path)).max() <= 90.0


def test_every_generator_has_its_conventions_stated():
    generators = {n for n, f in POSE_FORMATS.items() if f.frame_rate is not None}
    assert generators == set(CONVENTIONS)
    for entry in CONVENTIONS.values():
        assert set(entry) == {"holds", "axes", "signs", "unit", "rate", "first_frame", "checked"}


@pytest.mark.extra("secure")
def test_predict_and_convert_write_the_generators_files(tmp_path, corpus_dir, mean_model, capsys):
    wav = str(sorted(corpus_dir.glob("*.wav"))[0])
    out = tmp_path / "take.pkl"
    assert main(["predict", str(mean_model), wav, "-o", str(out)]) == 0
    assert read_pose(out).format == "liveportrait"
    assert main(["predict", str(mean_model), wav, "-o", str(tmp_path / "p.npy")]) == 1
    assert "several formats" in capsys.readouterr().err
    folder = tmp_path / "sad"
    assert main(["predict", str(mean_model), wav, "-o", str(folder), "--format", "sadtalker"]) == 0
    (written,) = folder.glob("*.mat")
    assert read_pose(written).format == "sadtalker"
    converted = tmp_path / "take.npy"
    assert main(["convert", str(out), "-o", str(converted), "--format", "anitalker"]) == 0
    np.testing.assert_allclose(read_pose(converted).angles, read_pose(out).angles, atol=1e-4)
    assert main(["convert", str(out), "-o", str(converted), "--format", "anitalker"]) == 1
    assert "exists" in capsys.readouterr().err  # not replaced without --overwrite
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["convert", str(tmp_path / "missing.csv"), "-o", str(tmp_path / "x.csv")]) == 1
    assert "missing.csv" in capsys.readouterr().err


@pytest.mark.extra("video")
def test_convert_tracks_a_video_into_a_generators_file(tmp_path):
    from tests.comparison.test_truth_free_scoring import CLIP

    out = tmp_path / "pose.npy"
    assert main(["convert", str(CLIP), "-o", str(out), "--format", "aniportrait"]) == 0
    pose = read_pose(out)
    assert pose.format == "aniportrait" and pose.frame_rate == 30.0
    assert abs(len(pose.angles) / 30.0 - 4.0) < 0.2  # the clip's 4 s
    np.testing.assert_allclose(pose.angles[0], 0.0, atol=1e-6)  # relative to its first frame
    assert pose.angles.std(axis=0).max() > 0.1
