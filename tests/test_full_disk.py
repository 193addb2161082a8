"""A full disk and a dead run's leftovers: one clear line, nothing half-written, cleaned up.

The full disks are small tmpfs mounts (where this process may mount them: root on
Linux; elsewhere the tests skip), so that the kernel itself refuses the writes.
"""

import os
import subprocess
import sys

import numpy as np
import pytest

from sklearn_headmotion.comparison._saved import (
    PREDICTIONS_PREFIX,
    new_predictions_folder,
    save_sequences,
)
from sklearn_headmotion.datasets import load_corpus
from sklearn_headmotion.systems import cache_corpus
from tests.cache_files import entry_files


def _mounted_disk(folder, size_kib):
    """``folder`` made a tmpfs of ``size_kib`` KiB (the test skips where it may not)."""
    folder.mkdir()
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size_kib}k", "tmpfs", str(folder)],
        capture_output=True,
        check=False,
    )
    if mounted.returncode != 0:
        pytest.skip("this process may not mount a small tmpfs to fill")
    return folder


def _unmount(folder):
    # Lazily: a mapping still open in this process would keep it busy.
    subprocess.run(["umount", "-l", str(folder)], check=False)


@pytest.fixture
def small_disk(tmp_path):
    """A 256 KiB file system of its own, unmounted afterwards."""
    yield _mounted_disk(tmp_path / "disk", 256)
    _unmount(tmp_path / "disk")


def _dead_pid():
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_predictions_on_a_full_disk_are_one_clear_error(small_disk):
    sequences = [np.ones((20_000, 3))] * 2  # about 1 MB: four times the disk
    with pytest.raises(OSError, match="no space left on the device of .*disk") as info:
        save_sequences(small_disk, "mlp-paper", sequences)
    assert "'mlp-paper'" in str(info.value) and "--cache DIR" in str(info.value)
    assert list(small_disk.iterdir()) == []  # no temporary left
    saved = save_sequences(small_disk, "small", [np.ones((100, 3)), np.zeros((5, 3))])
    np.testing.assert_array_equal(saved[1], np.zeros((5, 3)))  # room for what fits
    del saved


def test_the_features_on_a_full_disk_are_one_clear_error(small_disk, corpus_dir):
    corpus = load_corpus(corpus_dir, lazy=True)
    with pytest.raises(OSError, match="no space left on the device of the cache") as info:
        cache_corpus(corpus, small_disk)
    assert "while writing an utterance's features" in str(info.value)
    left = [p.name for p in small_disk.rglob("*") if p.is_file()]
    assert not [name for name in left if name.endswith(".partial")]


def test_a_disk_with_room_for_the_entries_but_not_their_pack(tmp_path, corpus_dir):
    corpus = load_corpus(corpus_dir, lazy=True)
    cache_corpus(corpus, tmp_path / "measure")
    entries = entry_files(tmp_path / "measure")
    pages = sum(-(-p.stat().st_size // 4096) * 4 for p in entries)
    # Room for every entry's files (in pages of 4 KiB) and a little, not for the packs.
    disk = _mounted_disk(tmp_path / "disk", pages + 64)
    try:
        with pytest.raises(OSError, match="no space left on the device of the cache") as info:
            cache_corpus(corpus, disk)
        assert "nothing half-written is kept" in str(info.value)
        assert not [p.name for p in disk.rglob("*.partial")]
        assert len(entry_files(disk)) == len(corpus.audio)  # kept
    finally:
        _unmount(disk)


def test_the_command_line_says_it_in_one_line(small_disk, corpus_dir):
    run = subprocess.run(
        [sys.executable, "-m", "sklearn_headmotion.cli", "train", "--corpus", str(corpus_dir),
         "--model", "mean-pose", "-o", str(small_disk.parent / "m.pkl"), "--trust-pickle",
         "--cache", str(small_disk), "--quiet"],
        capture_output=True,
        text=True,
        check=False,
    )  # fmt: skip
    assert run.returncode == 1
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "no space left on the device of the cache" in lines[0]
    assert "Traceback" not in run.stderr


def test_dead_runs_leftovers_are_removed_and_live_ones_kept(tmp_path, corpus_dir, monkeypatch):
    from sklearn_headmotion import _files

    cache = tmp_path / "cache"
    first = cache_corpus(load_corpus(corpus_dir, lazy=True), cache)
    sub = sorted(p for p in cache.iterdir() if p.is_dir())[0]
    dead, alive = _dead_pid(), os.getppid()
    stale = sub / f".x.features.npy.{dead}-0123456789ab.partial"
    live = sub / f".x.features.npy.{alive}-0123456789ab.partial"
    for path in (stale, live):
        path.write_bytes(b"half")
    dead_run = cache / f"{PREDICTIONS_PREFIX}{dead}-abc"
    live_run = cache / f"{PREDICTIONS_PREFIX}{alive}-abc"
    for folder in (dead_run, live_run):
        folder.mkdir()
        (folder / "hmm.npy").write_bytes(b"x")
    monkeypatch.setattr(_files, "_SWEPT_FOLDERS", set())  # the next run: a new process
    again = cache_corpus(load_corpus(corpus_dir, lazy=True), cache)
    assert again.reused == first.computed
    assert not stale.exists() and live.exists()
    mine = new_predictions_folder(cache)
    assert not dead_run.exists() and live_run.exists()
    assert os.path.basename(mine).startswith(f"{PREDICTIONS_PREFIX}{os.getpid()}-")


def test_a_cache_subfolder_that_cannot_be_written_is_named(tmp_path, corpus_dir, monkeypatch):
    import builtins

    cache = tmp_path / "cache"
    real_open = builtins.open

    def refusing(file, mode="r", *args, **kwargs):
        in_an_entry_folder = len(os.path.basename(os.path.dirname(os.fspath(file)))) == 2
        if "w" in mode and in_an_entry_folder and os.fspath(file).endswith(".partial"):
            raise PermissionError(13, "Permission denied", os.fspath(file))
        return real_open(file, mode, *args, **kwargs)

    monkeypatch.setattr(builtins, "open", refusing)
    with pytest.raises(PermissionError, match="the cache folder .* cannot be written") as info:
        cache_corpus(load_corpus(corpus_dir, lazy=True), cache)
    assert "--cache DIR" in str(info.value) and ".partial" not in str(info.value)


def test_predictions_read_onto_a_full_disk_are_one_clear_error(tmp_path, corpus_dir):
    from sklearn_headmotion.comparison import read_predictions

    truth = load_corpus(corpus_dir)
    copy = tmp_path / "copy"
    copy.mkdir()
    for path in corpus_dir.glob("*.csv"):
        (copy / path.name).write_bytes(path.read_bytes())
    disk = _mounted_disk(tmp_path / "disk", 256)
    try:
        (disk / "filler").write_bytes(bytes(256 * 1024 - 4096))  # room for a folder, no file
        with pytest.raises(OSError, match="no space left on the device of .*disk") as info:
            read_predictions(copy, truth, cache=disk, name="copy")
        assert "the predictions 'copy'" in str(info.value)
        assert sorted(p.name for p in disk.iterdir()) == ["filler"]  # nothing else kept
    finally:
        _unmount(disk)
