"""Folders the commands write: only the package's own files are ever replaced.

Every writer of a folder (the rating kit, the comparison's report, predictions into a
folder, extracted corpora in ``tests/datasets/test_video.py``) keeps a manifest of what
it wrote; it never deletes or replaces a file it did not write or one of its inputs,
and refuses a non-empty folder it did not write, the current folder and its parents.
"""

import json
import os
from pathlib import Path

import pytest

from sklearn_headmotion._files import JOURNAL_NAME, MANIFEST_NAME, OutputFolder
from sklearn_headmotion.cli import main


def _user_files(folder):
    """A user's own files in ``folder``: a text file and one in a sub-folder."""
    (folder / "sub").mkdir(parents=True, exist_ok=True)
    (folder / "thesis.txt").write_text("years of work\n")
    (folder / "sub" / "data.csv").write_text("a,b\n1,2\n")


def _assert_user_files_kept(folder):
    assert (folder / "thesis.txt").read_text() == "years of work\n"
    assert (folder / "sub" / "data.csv").read_text() == "a,b\n1,2\n"


# ------------------------------------------------------------------- the rules
def test_a_new_or_empty_folder_gets_a_manifest_of_what_was_written(tmp_path):
    for folder in (tmp_path / "new", tmp_path / "empty"):
        if folder.name == "empty":
            folder.mkdir()
        out = OutputFolder(folder)
        path = out.claim("a.csv")
        with open(path, "w") as handle:
            handle.write("x\n")
        manifest = json.loads((folder / MANIFEST_NAME).read_text())
        assert manifest["files"] == ["a.csv"]


def test_a_folder_the_package_did_not_write_is_refused_even_with_overwrite(tmp_path):
    _user_files(tmp_path / "mine")
    for overwrite in (False, True):
        with pytest.raises(ValueError, match=r"'.*mine' holds files \(sub, thesis.txt\)"):
            OutputFolder(tmp_path / "mine", overwrite=overwrite)
    _assert_user_files_kept(tmp_path / "mine")


def test_the_current_folder_and_its_parents_are_refused(tmp_path, monkeypatch):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    for name in (".", "..", str(tmp_path), os.sep):
        with pytest.raises(ValueError, match="is the current folder or contains it"):
            OutputFolder(name, overwrite=True)


def test_only_listed_files_are_replaced_and_only_with_overwrite(tmp_path):
    folder = OutputFolder(tmp_path / "out")
    folder.claim("b.csv")
    (tmp_path / "out" / "b.csv").write_text("the package's\n")
    (tmp_path / "out" / "a.csv").write_text("mine\n")  # not claimed: the user's
    with pytest.raises(ValueError, match="a.csv was not written by this package"):
        OutputFolder(tmp_path / "out", overwrite=True).claim("a.csv")
    with pytest.raises(FileExistsError, match="b.csv exists; it is not replaced without"):
        OutputFolder(tmp_path / "out").claim("b.csv")
    OutputFolder(tmp_path / "out", overwrite=True).claim("b.csv")
    assert (tmp_path / "out" / "a.csv").read_text() == "mine\n"


def test_an_input_inside_the_folder_is_never_claimed(tmp_path):
    folder = OutputFolder(tmp_path / "out")
    folder.claim("speech.wav")
    (tmp_path / "out" / "speech.wav").write_bytes(b"RIFF")
    again = OutputFolder(tmp_path / "out", overwrite=True, inputs=[tmp_path / "out/speech.wav"])
    with pytest.raises(ValueError, match="speech.wav, an input of this command"):
        again.claim("speech.wav")


def test_a_sub_folder_is_replaced_whole_only_when_every_file_in_it_is_the_packages(tmp_path):
    folder = OutputFolder(tmp_path / "out")
    with folder.new_folder("clips") as partial:
        (tmp_path / "out" / os.path.basename(partial) / "c.mp4").write_bytes(b"v1")
    assert (tmp_path / "out" / "clips" / "c.mp4").read_bytes() == b"v1"
    with OutputFolder(tmp_path / "out", overwrite=True).new_folder("clips") as partial:
        (tmp_path / "out" / os.path.basename(partial) / "c.mp4").write_bytes(b"v2")
    assert (tmp_path / "out" / "clips" / "c.mp4").read_bytes() == b"v2"
    (tmp_path / "out" / "clips" / "notes.txt").write_text("mine\n")
    with pytest.raises(ValueError, match="notes.txt was not written by this package"):
        OutputFolder(tmp_path / "out", overwrite=True).check(["clips"])
    assert (tmp_path / "out" / "clips" / "notes.txt").read_text() == "mine\n"


def test_a_failed_sub_folder_keeps_the_old_one_and_a_new_folder_is_removed(tmp_path):
    with pytest.raises(RuntimeError), OutputFolder(tmp_path / "new").new_folder("clips"):
        raise RuntimeError("the renderer failed")
    assert not (tmp_path / "new").exists()
    with OutputFolder(tmp_path / "out").new_folder("clips") as partial:
        (tmp_path / "out" / os.path.basename(partial) / "c.mp4").write_bytes(b"old")
    folder = OutputFolder(tmp_path / "out", overwrite=True)
    with pytest.raises(RuntimeError), folder.new_folder("clips") as partial:
        (tmp_path / "out" / os.path.basename(partial) / "c.mp4").write_bytes(b"half")
        raise RuntimeError("the renderer failed")
    assert (tmp_path / "out" / "clips" / "c.mp4").read_bytes() == b"old"
    assert set(os.listdir(tmp_path / "out")) - {JOURNAL_NAME} == {MANIFEST_NAME, "clips"}


def test_missing_parents_are_created_and_removed_again_when_nothing_is_written(tmp_path):
    from sklearn_headmotion._files import atomic_output

    with pytest.raises(RuntimeError), OutputFolder(tmp_path / "a" / "b").new_folder("clips"):
        raise RuntimeError("the renderer failed")
    assert os.listdir(tmp_path) == []
    with pytest.raises(RuntimeError), atomic_output(tmp_path / "x" / "y" / "model.skops"):
        raise RuntimeError("the model could not be written")
    assert os.listdir(tmp_path) == []
    with atomic_output(tmp_path / "x" / "y" / "model.skops") as temporary:
        open(temporary, "w").close()
    assert (tmp_path / "x" / "y" / "model.skops").is_file()


def test_a_folder_inside_an_input_folder_is_refused(tmp_path, corpus_dir, capsys):
    out = corpus_dir / "results"
    argv = ["compare", "--corpus", str(corpus_dir), "--quick", "--out", str(out)]
    assert main(argv) == 1
    assert "is inside" in capsys.readouterr().err and not out.exists()


def test_predict_into_missing_folders_creates_them(tmp_path, corpus_dir, mean_model):
    wav = sorted(corpus_dir.glob("*.wav"))[0]
    out = tmp_path / "a" / "b" / "c"
    assert main(["predict", str(mean_model), str(wav), "-o", f"{out}/", "--quiet"]) == 0
    assert (out / f"{wav.stem}.csv").is_file()


def test_a_damaged_manifest_is_refused(tmp_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / MANIFEST_NAME).write_text("{not json")
    with pytest.raises(ValueError, match="is not this package's manifest"):
        OutputFolder(tmp_path / "out", overwrite=True)


# ----------------------------------------------------------------- each writer
@pytest.mark.parametrize("name", [".", ".."])
def test_writers_refuse_the_current_folder_and_its_parent(
    corpus_dir, mean_model, tmp_path, monkeypatch, capsys, name
):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    wav = str(sorted(corpus_dir.glob("*.wav"))[0])
    commands = [
        ["predict", str(mean_model), wav, "-o", name],
        ["rating-kit", wav, "--system", f"m={mean_model}", "-o", name],
        ["compare", "--quick", "--out", name],
    ]
    for argv in commands:
        assert main([*argv, "--overwrite"]) == 1
        assert "is the current folder or contains it" in capsys.readouterr().err
    assert list(work.iterdir()) == []


def test_predict_into_a_folder_keeps_the_users_files_and_inputs(
    corpus_dir, mean_model, tmp_path, capsys
):
    wav = sorted(corpus_dir.glob("*.wav"))[0]
    out = tmp_path / "out"
    argv = ["predict", str(mean_model), str(wav), "-o", str(out), "--quiet"]
    assert main(argv) == 0
    _user_files(out)
    assert main([*argv, "--overwrite"]) == 0
    _assert_user_files_kept(out)
    users_pose = out / "other.csv"
    users_pose.write_text("mine\n")
    speech = out / "other.wav"  # the user's speech, and pose of the same name, inside out/
    speech.write_bytes(wav.read_bytes())
    assert main(["predict", str(mean_model), str(speech), "-o", str(out), "--overwrite"]) == 1
    assert "other.csv was not written by this package" in capsys.readouterr().err
    assert users_pose.read_text() == "mine\n" and speech.read_bytes() == wav.read_bytes()


@pytest.fixture(scope="module")
def quick_result(corpus_dir):
    from sklearn_headmotion.comparison import run_comparison
    from sklearn_headmotion.datasets import load_corpus

    # The references alone: these tests are about the files a report writes, which are
    # the same for any systems (the whole comparison of the corpus is test_cli's).
    references = ["mean-pose", "random-smooth", "energy-timed"]
    return run_comparison(load_corpus(corpus_dir), systems=references, quick=True, verbose=0)


def test_the_report_creates_missing_parents(quick_result, tmp_path):
    from sklearn_headmotion.comparison import write_report

    write_report(quick_result, tmp_path / "x" / "y" / "z")
    assert (tmp_path / "x" / "y" / "z" / "report.md").is_file()


@pytest.mark.extra("plot")
def test_the_report_keeps_the_users_files(quick_result, tmp_path):
    from sklearn_headmotion.comparison import REPORT_FILES, write_report

    out = tmp_path / "results"
    write_report(quick_result, out)
    _user_files(out)
    with pytest.raises(FileExistsError, match="not replaced without overwrite=True"):
        write_report(quick_result, out)
    written = write_report(quick_result, out, overwrite=True)
    assert sorted(os.path.basename(p) for p in written) == sorted(REPORT_FILES)
    _assert_user_files_kept(out)
    _user_files(tmp_path / "mine")
    with pytest.raises(ValueError, match="holds files"):
        write_report(quick_result, tmp_path / "mine", overwrite=True)
    _assert_user_files_kept(tmp_path / "mine")
    assert sorted(p.name for p in (tmp_path / "mine").iterdir()) == ["sub", "thesis.txt"]


def _dead_pid():
    """The id of a process that has exited."""
    import subprocess
    import sys

    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_dead_writers_temporaries_are_removed_and_the_folder_listed_once(tmp_path, monkeypatch):
    from sklearn_headmotion import _files

    dead = tmp_path / f".a.csv.{_dead_pid()}-0123456789ab.partial"
    alive = tmp_path / f".b.csv.{os.getppid()}-0123456789ab.partial"
    users = tmp_path / ".notes.partial"
    for path in (dead, alive, users):
        path.write_text("x")
    listed = []
    real_listdir = os.listdir
    monkeypatch.setattr(_files.os, "listdir", lambda p: listed.append(p) or real_listdir(p))
    for i in range(50):
        with _files.atomic_output(tmp_path / f"{i}.csv") as temporary:
            Path(temporary).write_text("1\n")
    assert not dead.exists() and alive.exists() and users.exists()
    assert listed.count(os.fspath(tmp_path)) == 1  # 50 writes, one listing: O(n)
    assert len(list(tmp_path.glob("*.csv"))) == 50


def test_names_recorded_one_by_one_are_journalled_and_taken_into_the_manifest(tmp_path):
    out = OutputFolder(tmp_path / "out")
    names = [f"clip_{i:04d}.csv" for i in range(300)]
    for name in names:
        with open(out.claim(name), "w") as handle:
            handle.write("x\n")
    # Another process (a new object) sees every name, from the manifest and the journal.
    again = OutputFolder(tmp_path / "out", overwrite=True)
    assert again._read_manifest() == set(names)
    manifest = json.loads((tmp_path / "out" / MANIFEST_NAME).read_text())["files"]
    journal = tmp_path / "out" / JOURNAL_NAME
    journalled = journal.read_text().split() if journal.exists() else []
    assert set(manifest) | set(journalled) == set(names)
    assert len(journalled) <= max(len(manifest), 64)  # the manifest took the rest in
    # A line cut short by a writer killed mid-line records nothing.
    with open(journal, "a") as handle:
        handle.write("half_writ")
    assert "half_writ" not in OutputFolder(tmp_path / "out")._read_manifest()
    with pytest.raises(FileExistsError):
        OutputFolder(tmp_path / "out").claim(names[-1])
