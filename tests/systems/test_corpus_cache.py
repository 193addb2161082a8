"""The corpus feature cache: computed once, reused, recomputed when a file changes, safe."""

import errno
import os

import numpy as np
import pytest

from sklearn_headmotion import _disk_cache, make_features
from sklearn_headmotion._disk_cache import DiskCache, entry_key
from sklearn_headmotion.cli import main
from sklearn_headmotion.datasets import load_corpus
from sklearn_headmotion.features import Resampler
from sklearn_headmotion.systems import _corpus_cache, train_system
from sklearn_headmotion.systems._corpus_cache import cache_corpus, check_cache_folder
from tests.threads import run_at_once


def _entries(folder):
    return sorted(p for p in folder.rglob("*.npy"))


def _features_file(corpus, folder, i):
    """The cache file of utterance ``i``'s features (its entry)."""
    key = entry_key(_corpus_cache._settings(corpus, None), _corpus_cache._inputs_id(corpus, i))
    return DiskCache(folder, "features").path(key)


def test_cached_corpus_equals_the_features_computed_in_memory(corpus_dir, tmp_path):
    eager = load_corpus(corpus_dir)
    cached = cache_corpus(load_corpus(corpus_dir, lazy=True), tmp_path / "cache", n_jobs=2)
    assert (cached.computed, cached.reused) == (len(eager.audio), 0)
    X = make_features(sr=eager.sr).fit_transform(eager.audio)
    y = Resampler(source_rate=eager.frame_rate, target_rate=100).fit_transform(eager.head)
    assert all(np.array_equal(a, b) for a, b in zip(X, cached.X))
    assert all(np.array_equal(a, b) for a, b in zip(y, cached.y))
    assert isinstance(cached.X[0], np.memmap) and not cached.X[0].flags.writeable
    # The in-memory corpus's entries are keyed by its arrays: the same figures.
    again = cache_corpus(eager, tmp_path / "other")
    assert all(np.array_equal(a, b) for a, b in zip(again.X, cached.X))


def test_second_run_reuses_and_a_changed_file_is_computed_again(corpus_copy, tmp_path):
    folder = tmp_path / "cache"
    first = cache_corpus(load_corpus(corpus_copy, lazy=True), folder)
    second = cache_corpus(load_corpus(corpus_copy, lazy=True), folder)
    assert (second.computed, second.reused) == (0, first.computed)
    # The same pack of the same entries, read back: the same file, the same bounds.
    assert (second.X.loader.args, second.X.keys) == (first.X.loader.args, first.X.keys)
    wav = sorted(corpus_copy.glob("*.wav"))[3]
    data = bytearray(wav.read_bytes())
    data[-2000:] = bytes(2000)  # the last samples silenced: same size, new content
    wav.write_bytes(bytes(data))
    os.utime(wav, ns=(wav.stat().st_atime_ns, wav.stat().st_mtime_ns + 10**9))
    third = cache_corpus(load_corpus(corpus_copy, lazy=True), folder)
    assert (third.computed, third.reused) == (1, first.computed - 1)
    assert not np.array_equal(third.X[3], first.X[3])


def test_a_damaged_entry_is_computed_again(corpus_dir, tmp_path):
    folder = tmp_path / "cache"
    corpus = load_corpus(corpus_dir, lazy=True)
    first = cache_corpus(corpus, folder)
    before = np.array(first.X[2])
    with open(_features_file(corpus, folder, 2), "r+b") as handle:
        handle.truncate(100)
    with pytest.warns(UserWarning, match="is damaged"):
        again = cache_corpus(load_corpus(corpus_dir, lazy=True), folder)
    assert again.computed == 1
    np.testing.assert_array_equal(again.X[2], before)


def test_a_damaged_pack_is_named_and_packed_again(corpus_dir, tmp_path):
    folder = tmp_path / "cache"
    first = cache_corpus(load_corpus(corpus_dir, lazy=True), folder)
    before = [np.array(x) for x in first.X]
    (pack,) = first.X.loader.args
    held = [first.X[-1]]  # a view of the file about to be damaged, still held
    with open(pack, "rb") as handle:
        data = bytearray(handle.read())
    data[-3] ^= 0xFF  # one byte of the last value changed: the header intact, the data not
    with open(pack, "wb") as handle:
        handle.write(bytes(data))
    with pytest.warns(UserWarning, match=f"cache file {pack} is damaged.*checksum"):
        again = cache_corpus(load_corpus(corpus_dir, lazy=True), folder)
    assert again.computed == 0
    # Read from the file packed again, not from the damaged one still mapped.
    assert all(np.array_equal(a, b) for a, b in zip(again.X, before))
    assert not np.array_equal(held[0], before[-1])
    del held


def test_a_process_maps_each_pack_once_however_many_utterances_it_reads(corpus_dir, tmp_path):
    cached = cache_corpus(load_corpus(corpus_dir, lazy=True), tmp_path / "cache")
    (pack,) = cached.X.loader.args

    def mappings():
        with open("/proc/self/maps") as maps:
            return sum(line.rstrip().endswith(pack) for line in maps)

    if not os.path.exists("/proc/self/maps"):
        pytest.skip("no /proc on this system")
    held = list(cached.X) + list(cached.X)
    assert len(held) == 2 * len(cached.X) > 2
    assert mappings() == 1
    del held


def test_a_full_disk_stops_with_a_message_and_leaves_no_partial_file(
    corpus_dir, tmp_path, monkeypatch
):
    folder = tmp_path / "cache"
    real_replace = os.replace
    calls = []

    def full_after_two(source, target):
        calls.append(1)
        if len(calls) > 2:  # the third entry's temporary written, not renamed
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_replace(source, target)

    monkeypatch.setattr(_disk_cache.os, "replace", full_after_two)
    with pytest.raises(OSError, match="no space left on the device of the cache"):
        cache_corpus(load_corpus(corpus_dir, lazy=True), folder)
    names = [p.name for p in folder.rglob("*") if p.is_file()]
    assert not any(name.endswith(".partial") for name in names)
    monkeypatch.setattr(_disk_cache.os, "replace", real_replace)
    again = cache_corpus(load_corpus(corpus_dir, lazy=True), folder)
    assert (again.computed, again.reused) == (8, 2)  # the two entries written are whole


def test_two_runs_sharing_a_cache_at_once(corpus_dir, tmp_path):
    folder = tmp_path / "cache"
    results, errors = run_at_once(
        lambda: cache_corpus(load_corpus(corpus_dir, lazy=True), folder), n_threads=2
    )
    assert not errors
    a, b = results
    assert all(np.array_equal(x, z) for x, z in zip(a.X, b.X))
    assert not [p for p in folder.rglob("*.partial")]
    assert cache_corpus(load_corpus(corpus_dir, lazy=True), folder).computed == 0


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_cache_folder_that_cannot_be_written_is_named(tmp_path):
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        with pytest.raises(PermissionError, match=r"locked cannot be written.*--cache"):
            check_cache_folder(folder)
    finally:
        folder.chmod(0o700)


def test_cli_names_a_cache_that_is_a_file_before_any_work(corpus_dir, tmp_path, capsys):
    not_a_folder = tmp_path / "cache"
    not_a_folder.write_text("a file")
    status = main(
        [
            "compare",
            "--corpus",
            str(corpus_dir),
            "--cache",
            str(not_a_folder),
            "--out",
            str(tmp_path / "out"),
        ]
    )
    err = capsys.readouterr().err
    assert status != 0
    assert f"{not_a_folder} cannot be written" in err and "--cache" in err
    assert "Traceback" not in err and not (tmp_path / "out" / "report.md").exists()


def test_train_with_a_cache_equals_training_in_memory(corpus_dir, tmp_path):
    lazy = load_corpus(corpus_dir, lazy=True)
    cached = train_system("mean-pose", lazy, cache=tmp_path / "cache")
    in_memory = train_system("mean-pose", load_corpus(corpus_dir))
    audio = load_corpus(corpus_dir).audio[:2]
    assert cached.cache_summary["computed"] == 10
    for a, b in zip(cached.predict(audio), in_memory.predict(audio)):
        np.testing.assert_array_equal(a, b)


def test_another_process_reuses_the_cache(corpus_dir, tmp_path):
    import subprocess
    import sys

    folder = tmp_path / "cache"
    code = (
        "from sklearn_headmotion.datasets import load_corpus\n"
        "from sklearn_headmotion.systems import cache_corpus\n"
        f"print(cache_corpus(load_corpus({str(corpus_dir)!r}, lazy=True), {str(folder)!r})"
        ".computed)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.stdout.strip() == "10", done.stderr
    again = cache_corpus(load_corpus(corpus_dir, lazy=True), folder)
    assert (again.computed, again.reused) == (0, 10)


def test_a_file_changed_in_place_with_its_size_and_time_kept_is_computed_again(
    corpus_copy, tmp_path, monkeypatch
):
    folder = tmp_path / "cache"
    first = cache_corpus(load_corpus(corpus_copy, lazy=True), folder)
    wav = sorted(corpus_copy.glob("*.wav"))[3]
    stat = wav.stat()
    data = bytearray(wav.read_bytes())
    data[-2000:] = bytes(2000)
    wav.write_bytes(bytes(data))
    os.utime(wav, ns=(stat.st_atime_ns, stat.st_mtime_ns))  # as cp -p and rsync -t leave it
    assert (wav.stat().st_size, wav.stat().st_mtime_ns) == (stat.st_size, stat.st_mtime_ns)
    again = cache_corpus(load_corpus(corpus_copy, lazy=True), folder)
    assert (again.computed, again.reused) == (1, first.computed - 1)
    # Identified by path, size and time only (HEADMOTION_CACHE_BY_CONTENT=0), it is not.
    monkeypatch.setenv("HEADMOTION_CACHE_BY_CONTENT", "0")
    cache_corpus(load_corpus(corpus_copy, lazy=True), folder)
    data[-1] ^= 1
    wav.write_bytes(bytes(data))
    os.utime(wav, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert cache_corpus(load_corpus(corpus_copy, lazy=True), folder).computed == 0


def test_a_bad_utterance_among_short_ones_is_named(corpus_copy, tmp_path):
    wav = sorted(corpus_copy.glob("*.wav"))[3]
    wav.write_bytes(b"RIFF and nothing a decoder reads")
    folder = tmp_path / "cache"
    with pytest.raises(ValueError, match=rf"utterance 3 \({wav.stem}\): .*{wav.name}"):
        cache_corpus(load_corpus(corpus_copy, lazy=True), folder)
    assert not list(folder.rglob("*.partial"))


def test_a_second_run_with_progress_reports_every_utterance_reused(corpus_dir, tmp_path, capsys):
    folder = tmp_path / "cache"
    first = cache_corpus(load_corpus(corpus_dir, lazy=True), folder, verbose=1)
    again = cache_corpus(load_corpus(corpus_dir, lazy=True), folder, verbose=1)
    assert (again.computed, again.reused) == (0, first.computed)
    assert f"{first.computed}/{first.computed} utterances computed" in capsys.readouterr().err
