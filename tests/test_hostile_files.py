"""Regression cases of hostile files and commands: each once plainly wrong, now refused.

Model files that run code are in ``tests/systems/test_model_files.py``; this file holds
the rest: commands that wrote over the user's files, temporaries that collided, stale
caches, answers files counted twice, and inputs that crashed inside a dependency.
"""

import os
import threading
import warnings

import numpy as np
import pytest
import soundfile
from sklearn.preprocessing import StandardScaler

from sklearn_headmotion import ContextWindow, FrameWise, Resampler
from sklearn_headmotion.cli import main
from sklearn_headmotion.datasets import load_corpus, read_bvh, read_head_csv, write_head_csv
from sklearn_headmotion.features import cached_features
from tests.cache_files import entry_files
from tests.test_output_folders import _assert_user_files_kept, _user_files
from tests.threads import run_at_once


# --------------------------------------------------------------- the user's files
def test_train_never_writes_over_a_recording(corpus_copy, capsys):
    wav = sorted(corpus_copy.glob("*.wav"))[0]
    before = wav.read_bytes()
    for extra in ([], ["--overwrite"]):
        argv = ["train", "--corpus", str(corpus_copy), "--model", "mean-pose", "-o", str(wav)]
        assert main(argv + extra) == 1
        err = capsys.readouterr().err
        # The reason that holds with --overwrite too comes first: an input, not "exists".
        assert f"{wav} is also an input" in err and "exists" not in err
        assert "Traceback" not in err
    assert wav.read_bytes() == before


def test_only_answers_files_without_answers_are_an_error(tmp_path):
    from sklearn_headmotion.visualization import mean_opinion_scores

    key = _kit_key(tmp_path)
    empty = _answers(tmp_path / "empty.csv", [])
    with pytest.warns(UserWarning), pytest.raises(ValueError, match="No answers in .*empty.csv"):
        mean_opinion_scores(key, [empty])


def test_rating_kit_overwrite_keeps_the_users_files_and_inputs(
    corpus_dir, mean_model, tmp_path, capsys
):
    pytest.importorskip("av")
    wav = sorted(corpus_dir.glob("*.wav"))[0]
    kit = tmp_path / "kit"
    argv = ["rating-kit", str(wav), "--system", f"m={mean_model}", "--size", "32", "--quiet"]
    assert main([*argv, "-o", str(kit)]) == 0
    _user_files(kit)
    assert main([*argv, "-o", str(kit)]) == 1
    assert "not replaced without --overwrite" in capsys.readouterr().err
    assert main([*argv, "-o", str(kit), "--overwrite"]) == 0
    _assert_user_files_kept(kit)
    assert (kit / "key.csv").is_file() and (kit / "rating" / "index.html").is_file()
    # The kit's speech inside the kit folder is an input: kept when the kit is replaced.
    inside = kit / wav.name
    inside.write_bytes(wav.read_bytes())
    argv[1] = str(inside)
    assert main([*argv, "-o", str(kit), "--overwrite"]) == 0
    assert inside.read_bytes() == wav.read_bytes()


def test_rating_kit_into_the_users_corpus_deletes_nothing(corpus_copy, mean_model, capsys):
    pytest.importorskip("av")
    before = {p.name: p.read_bytes() for p in corpus_copy.iterdir()}
    wav = sorted(corpus_copy.glob("*.wav"))[0]
    argv = ["rating-kit", str(wav), "--system", f"m={mean_model}", "--system"]
    argv += [f"rec={corpus_copy}", "--size", "32", "-o", str(corpus_copy), "--overwrite"]
    assert main(argv) == 1
    err = capsys.readouterr().err
    # The corpus is one of the kit's inputs (its recorded motion): never written into.
    assert f"'{corpus_copy}' is inside" in err and "an input of this command" in err
    assert "Traceback" not in err
    assert {p.name: p.read_bytes() for p in corpus_copy.iterdir()} == before


@pytest.mark.extra("secure")
def test_predict_into_the_corpus_folder_keeps_the_recorded_pose(corpus_copy, tmp_path, capsys):
    model = tmp_path / "m.skops"
    assert (
        main(["train", "--corpus", str(corpus_copy), "--model", "mean-pose", "-o", str(model)])
        == 0
    )
    wav = sorted(corpus_copy.glob("*.wav"))[0]
    pose = wav.with_suffix(".csv")
    before = pose.read_bytes()
    for extra in ([], ["--overwrite"]):
        assert main(["predict", str(model), str(wav), "-o", str(corpus_copy), *extra]) == 1
        err = capsys.readouterr().err
        assert f"'{corpus_copy}' holds files" in err and "did not write" in err
        assert pose.read_bytes() == before


def test_a_users_partial_files_are_never_removed(corpus_dir, tmp_path):
    model = tmp_path / "m.joblib"
    users = tmp_path / "m.joblib.partial"
    users.write_text("mine")
    argv = ["train", "--corpus", str(corpus_dir), "--model", "mean-pose", "-o", str(model)]
    assert main([*argv, "--trust-pickle"]) == 0
    assert users.read_text() == "mine" and model.is_file()


def test_a_users_kit_partial_folder_is_never_removed(corpus_dir, tmp_path):
    pytest.importorskip("av")
    from sklearn_headmotion.visualization import make_rating_kit

    users = tmp_path / "kit.partial"
    users.mkdir()
    (users / "notes.txt").write_text("mine")
    wav = sorted(corpus_dir.glob("*.wav"))[0]
    head, rate = read_head_csv(wav.with_suffix(".csv"))
    make_rating_kit({"rec": [head]}, [wav], tmp_path / "kit", frame_rate=rate, size=32)
    assert (users / "notes.txt").read_text() == "mine"
    with pytest.raises(FileExistsError, match="not replaced without overwrite=True"):
        make_rating_kit({"rec": [head]}, [wav], tmp_path / "kit", frame_rate=rate, size=32)


def test_concurrent_cache_writers_do_not_collide(tmp_path):
    rng = np.random.default_rng(0)
    X = [rng.normal(size=(50, 3)) for _ in range(4)]
    _, errors = run_at_once(
        lambda: cached_features(ContextWindow(width=2, step=1), X, tmp_path / "cache"), 4
    )
    assert not errors
    files = [p.name for p in (tmp_path / "cache").rglob("*") if p.is_file()]
    # Four entries and one pack of them (its entry and its rows); no temporary left.
    assert sorted(name.split(".", 1)[1] for name in files) == ["entry"] * 5 + ["rows.npy"]


def test_a_refitted_stateful_transformer_gets_new_cache_files(tmp_path):
    rng = np.random.default_rng(1)
    X = [rng.normal(size=(40, 2)) for _ in range(3)]
    scaler = FrameWise(StandardScaler()).fit(X)
    first = np.asarray(cached_features(scaler, X, tmp_path)[0])
    scaler.fit([x * 10 + 5 for x in X])
    second = np.asarray(cached_features(scaler, X, tmp_path)[0])
    np.testing.assert_allclose(second, scaler.transform(X)[0])
    assert not np.allclose(first, second)


@pytest.mark.parametrize(
    "damage",
    [b"garbage", b"", "truncated", "pickled", "data", "header"],
    ids=["garbage", "empty", "cut", "pickle", "data inside, header intact", "header"],
)
def test_a_damaged_cache_file_is_computed_again_with_a_warning(tmp_path, damage):
    X = [np.arange(30.0).reshape(10, 3)]
    transformer = ContextWindow(width=1, step=1)
    cached_features(transformer, X, tmp_path)
    (path,) = entry_files(tmp_path)
    good = path.read_bytes()
    if damage == "truncated":
        path.write_bytes(good[: len(good) // 2])
    elif damage == "pickled":
        with open(path, "wb") as handle:
            np.save(handle, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    elif damage == "data":  # one byte of the last value: the array still loads
        path.write_bytes(good[:-1] + bytes([good[-1] ^ 0x40]))
    elif damage == "header":  # the features' header no longer parses
        path.write_bytes(good.replace(b"'shape': (10, 9)", b"'shape': (10, 9"))
    else:
        path.write_bytes(damage)
    with pytest.warns(UserWarning, match=rf"{path.name} is damaged"):
        again = cached_features(transformer, X, tmp_path)
    np.testing.assert_array_equal(again[0], transformer.fit_transform(X)[0])


# ---------------------------------------------------------------- rating answers
def _kit_key(tmp_path):
    key = tmp_path / "key.csv"
    key.write_text(
        "kit_id,clip,system,sentence\n"
        "k1,clip_000.mp4,A,s1\nk1,clip_001.mp4,B,s1\nk1,clip_002.mp4,A|x,s2\n"
    )
    return key


def _answers(path, rows, bom=False):
    text = "kit_id,rater,task,clip,other_clip,answer,position\n" + "".join(
        f"k1,{r},{t},{c},{o},{a},0\n" for r, t, c, o, a in rows
    )
    path.write_bytes(("\ufeff" if bom else "").encode() + text.encode())
    return path


def test_one_answer_per_rater_and_question(tmp_path):
    from sklearn_headmotion.visualization import format_rating_results, mean_opinion_scores

    key = _kit_key(tmp_path)
    a = _answers(
        tmp_path / "a.csv",
        [("ann", "score", "clip_000.mp4", "", "4"), ("ann", "score", "clip_000.mp4", "", "4")],
        bom=True,
    )
    b = _answers(tmp_path / "b.csv", [("ann", "score", "clip_002.mp4", "", "2")])
    empty = _answers(tmp_path / "empty.csv", [])
    with pytest.warns(UserWarning, match="empty.csv' has the answer columns but no answers"):
        results = mean_opinion_scores(key, [a, a, b, empty])
    assert results.n_raters == 1  # one rater's two files, a header-only file: no rater
    assert {r["system"]: r["n_ratings"] for r in results.scores} == {"A": 1, "A|x": 1}
    table = format_rating_results(results)
    assert "| A\\|x |" in table
    conflict = _answers(tmp_path / "c.csv", [("ann", "score", "clip_000.mp4", "", "1")])
    with pytest.raises(ValueError, match="answered score clip_000.mp4 twice, differently"):
        mean_opinion_scores(key, [a, conflict])
    same = _answers(tmp_path / "d.csv", [("ann", "pair", "clip_000.mp4", "clip_000.mp4", "x")])
    with pytest.raises(ValueError, match="with itself"):
        mean_opinion_scores(key, [same])


def test_answers_files_in_another_encoding_are_named(tmp_path):
    from sklearn_headmotion.visualization import mean_opinion_scores

    key = _kit_key(tmp_path)
    latin = tmp_path / "latin.csv"
    latin.write_bytes(
        "kit_id,rater,task,clip,other_clip,answer\nk1,Jos\xe9,score,clip_000.mp4,,3\n".encode(
            "latin-1"
        )
    )
    with pytest.raises(ValueError, match="latin.csv.* is not UTF-8 text"):
        mean_opinion_scores(key, [latin])
    binary = tmp_path / "binary.csv"
    binary.write_bytes(bytes(range(256)))
    with pytest.raises(ValueError, match="binary.csv.* is not UTF-8 text"):
        mean_opinion_scores(key, [binary])


# ------------------------------------------------------------------ corpus folders
def test_a_fifo_named_like_a_pose_file_is_refused_not_waited_on(corpus_copy):
    fifo = corpus_copy / "zz_pipe.csv"
    os.mkfifo(fifo)
    outcome = []

    def load():
        try:
            load_corpus(corpus_copy)
        except ValueError as err:
            outcome.append(str(err))

    worker = threading.Thread(target=load, daemon=True)
    worker.start()
    worker.join(timeout=60)
    assert not worker.is_alive(), "load_corpus blocked on a FIFO"
    assert outcome and "zz_pipe.csv" in outcome[0] and "not a regular file" in outcome[0]


def test_a_folder_named_like_audio_is_not_an_unpaired_file(corpus_copy):
    (corpus_copy / "sub.wav").mkdir()
    assert len(load_corpus(corpus_copy).audio) == 10


def test_speakers_file_encodings(corpus_copy):
    ids = sorted(p.stem for p in corpus_copy.glob("*.wav"))
    speakers = corpus_copy / "speakers.csv"
    rows = "".join(f"{uid},Jos\xe9\n" for uid in ids)
    speakers.write_bytes(("\ufeffutterance_id,speaker\n" + rows).encode("utf-8"))
    assert set(load_corpus(corpus_copy).speakers) == {"Jos\xe9"}  # a byte-order mark is fine
    speakers.write_bytes(("utterance_id,speaker\n" + rows).encode("latin-1"))
    with pytest.raises(ValueError, match="speakers.csv.* is not UTF-8 text"):
        load_corpus(corpus_copy)


@pytest.mark.parametrize("angle", ["1e308", "12345"])
def test_angles_that_are_not_degrees_are_refused(tmp_path, angle):
    path = tmp_path / "a.csv"
    path.write_text(f"time_s,pitch_deg,yaw_deg,roll_deg\n0,0,0,0\n0.04,{angle},0,0\n")
    with pytest.raises(ValueError, match=r"a.csv.*beyond \+-360 degrees, first at data row 2"):
        read_head_csv(path)


def test_bvh_files_binary_or_with_two_heads_are_named(tmp_path):
    binary = tmp_path / "binary.bvh"
    binary.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(ValueError, match="binary.bvh.* is not UTF-8 text"):
        read_bvh(binary)
    two = tmp_path / "two.bvh"
    joint = "JOINT Head\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\n"
    two.write_text(
        "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\n"
        "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
        f"{joint}{joint}}}\nMOTION\nFrames: 1\nFrame Time: 0.04\n" + "0 " * 12 + "\n"
    )
    with pytest.raises(ValueError, match="two.bvh.*a second joint named 'Head'"):
        read_bvh(two)


# ----------------------------------------------------------------- sizes and shapes
def test_outputs_far_past_the_input_are_refused_before_allocating():
    X = [np.zeros((250, 3))]
    with pytest.raises(ValueError, match=r"X\[0\]: the output would hold .*target_rate="):
        Resampler(source_rate=25, target_rate=1e7).fit_transform(X)
    with pytest.raises(ValueError, match=r"X\[0\]: the output would hold .*width=10000000"):
        ContextWindow(width=10**7).fit_transform(X)


def test_an_odd_frame_size_is_named_before_the_encoder_fails(tmp_path):
    pytest.importorskip("av")
    from sklearn_headmotion.visualization import write_video

    frames = [np.zeros((33, 32, 3), dtype=np.uint8)] * 3
    with pytest.raises(ValueError, match="32x33 pixels; H.264 in MP4 needs an even"):
        write_video(tmp_path / "odd.mp4", frames, 25)
    assert not list(tmp_path.iterdir())


# ------------------------------------------------------------- command-line errors
@pytest.mark.parametrize("rate", ["0", "-25", "nan"])
def test_render_and_rating_kit_name_a_bad_frame_rate(corpus_dir, tmp_path, capsys, rate):
    wav = str(sorted(corpus_dir.glob("*.wav"))[0])
    pose = wav[:-4] + ".csv"
    render = ["render", "--motion", pose, "-o", str(tmp_path / "c.mp4"), "--frame-rate", rate]
    kit = ["rating-kit", wav, "--system", f"rec={corpus_dir}", "-o", str(tmp_path / "kit")]
    for argv in (render, [*kit, "--frame-rate", rate]):
        assert main(argv) == 1
        err = capsys.readouterr().err
        assert "--frame-rate must be" in err and "Traceback" not in err


def test_train_names_a_bad_seed_without_a_traceback(corpus_dir, tmp_path, capsys):
    argv = ["train", "--corpus", str(corpus_dir), "--model", "mean-pose"]
    argv += ["-o", str(tmp_path / "m.skops")]
    assert main([*argv, "--random-state", "-1"]) == 1
    err = capsys.readouterr().err
    assert "random_state" in err and "Traceback" not in err


def test_an_unwritable_output_folder_fails_before_any_work(tmp_path, capsys, monkeypatch):
    import sklearn_headmotion._files as files

    real_access = os.access
    locked = tmp_path / "locked"
    locked.mkdir()
    # Tests run as root in CI, where permission bits do not stop writes: the check's
    # answer is what is under test here.
    monkeypatch.setattr(
        files.os, "access", lambda p, mode: real_access(p, mode) and os.fspath(p) != str(locked)
    )
    started = []
    monkeypatch.setattr(
        "sklearn_headmotion.comparison.run_comparison", lambda *a, **k: started.append(1)
    )
    assert main(["compare", "--quick", "--out", str(locked)]) == 1
    assert f"cannot write in {locked}" in capsys.readouterr().err and not started
    assert main(["train", "--model", "mean-pose", "-o", str(locked / "m.skops")]) == 1
    assert f"cannot write in {locked}" in capsys.readouterr().err


def test_a_wav_written_by_the_corpus_writer_reads_back(tmp_path):
    # Guard for the fixtures above: the copied corpus is a real, readable corpus.
    audio = np.zeros(16000, dtype=np.float32)
    soundfile.write(tmp_path / "u.wav", audio, 16000)
    write_head_csv(tmp_path / "u.csv", np.zeros((26, 3)), 25.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert len(load_corpus(tmp_path).audio) == 1


def test_a_cache_entry_whose_header_claims_a_huge_array_is_damaged_not_a_memory_error(tmp_path):
    X = [np.arange(30.0).reshape(10, 3)]
    transformer = ContextWindow(width=1, step=1)
    cached_features(transformer, X, tmp_path)
    (path,) = entry_files(tmp_path)
    good = path.read_bytes()
    shape = f"'shape': {transformer.fit_transform(X)[0].shape}".encode()
    huge = b"'shape': (10000000000000, 9)"
    at = good.index(shape)
    end = good.index(b"\n", at)  # the header's padding of spaces ends there
    grown = len(huge) - len(shape)
    assert good[end - grown : end] == b" " * grown  # it absorbs the longer shape
    damaged = good[:at] + huge + good[at + len(shape) : end - grown] + good[end:]
    assert len(damaged) == len(good)
    path.write_bytes(damaged)
    with pytest.warns(UserWarning, match=rf"{path.name} is damaged .*cut short"):
        again = cached_features(transformer, X, tmp_path)
    np.testing.assert_array_equal(again[0], transformer.fit_transform(X)[0])
