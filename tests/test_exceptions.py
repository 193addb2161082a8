"""The package's errors: one hierarchy, each a ValueError that names its file."""

import numpy as np
import pytest

from sklearn_headmotion.datasets import load_corpus, read_bvh, read_head_csv
from sklearn_headmotion.exceptions import (
    CorpusError,
    HeadMotionError,
    ModelFileError,
    PoseFileError,
    VideoError,
)


@pytest.mark.parametrize("error", [CorpusError, PoseFileError, ModelFileError, VideoError])
def test_every_error_is_the_packages_and_a_value_error(error):
    assert issubclass(error, HeadMotionError) and issubclass(error, ValueError)
    err = error("x is wrong", path="x", utterance="u1", line=3)
    assert (err.path, err.utterance, err.line, str(err)) == ("x", "u1", 3, "x is wrong")


@pytest.mark.parametrize(
    ("name", "text", "read", "message", "line"),
    [
        ("take.csv", "time_s,pitch_deg,yaw_deg,roll_deg\n0,0,0,0\n0.04,0,x,0\n", read_head_csv,
         "data row 2: column 'yaw_deg'", 3),
        ("cut.bvh", "HIERARCHY\nROOT Hips\n{\n  CHANNELS x\n}\nMOTION\n", read_bvh, "line 4", 4),
    ],
)  # fmt: skip
def test_a_bad_line_of_a_pose_file_names_the_file_and_the_line(
    tmp_path, name, text, read, message, line
):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(PoseFileError, match=message) as info:
        read(path)
    assert info.value.path == str(path) and info.value.line == line


def test_an_unpaired_corpus_names_its_folder(tmp_path):
    import soundfile

    soundfile.write(tmp_path / "a.wav", np.zeros(1600, dtype=np.float32), 16000)
    with pytest.raises(CorpusError, match="Unpaired files") as info:
        load_corpus(tmp_path)
    assert info.value.path == str(tmp_path)


def test_a_file_that_is_not_a_model_file_names_it(tmp_path):
    from sklearn_headmotion import load_model

    path = tmp_path / "junk.joblib"
    path.write_bytes(b"not a pickle")
    with pytest.raises(ModelFileError, match="not a sklearn_headmotion model file") as info:
        load_model(path, trust_pickle=True)
    assert info.value.path == str(path)
