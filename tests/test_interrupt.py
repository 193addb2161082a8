"""Ctrl-C in a command: one line, exit status 130, nothing half-written, workers ended."""

import os
import signal
import subprocess
import sys
import time
import weakref

import pytest


def _children(pid):
    """The processes whose parent is ``pid`` (from /proc)."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as handle:
                    fields = handle.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry))
    return found


def _interrupt(argv, cwd, *, after, again=None, until=None):
    """Run ``headmotion ARGV``; Ctrl-C after ``after`` s (or once ``until(pid)`` holds),
    and again ``again`` s later; the exit status, stderr and the workers it had."""
    process = subprocess.Popen(
        [sys.executable, "-m", "sklearn_headmotion.cli", *argv],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # A shell's background job ignores SIGINT; a terminal's foreground one does not.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    start = time.monotonic()
    while time.monotonic() - start < after and (until is None or not until(process.pid)):
        time.sleep(0.05)
    workers = _children(process.pid)
    process.send_signal(signal.SIGINT)
    if again is not None:
        time.sleep(again)
        process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    return process.returncode, err, workers


def _workers(pid):
    """The loky worker processes among ``pid``'s children."""
    found = []
    for child in _children(pid):
        try:
            with open(f"/proc/{child}/cmdline", "rb") as handle:
                if b"LokyProcess" in handle.read():
                    found.append(child)
        except OSError:
            continue
    return found


def _alive(pids):
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        alive = [p for p in pids if os.path.exists(f"/proc/{p}")]
        if not alive:
            return []
        time.sleep(0.2)
    return alive


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads the workers from /proc")
@pytest.mark.parametrize("again", [None, 0.05])
def test_ctrl_c_in_compare_is_one_line_and_leaves_nothing(tmp_path, again):
    argv = ["compare", "--quick", "--n-jobs", "2", "--out", "res", "--quiet"]

    def working(pid):  # both worker processes started (on a busy machine, late)
        return len(_workers(pid)) >= 2

    status, err, workers = _interrupt(argv, tmp_path, after=120, again=again, until=working)
    assert status == 130, err
    assert err.strip() == "headmotion: interrupted; nothing written"
    assert os.listdir(tmp_path) == []  # no report, no half-written file
    assert workers and _alive(workers) == []  # the worker processes ended


def test_ctrl_c_in_predict_keeps_only_whole_files(tmp_path, corpus_dir, mean_model):
    wavs = sorted(str(p) for p in corpus_dir.glob("*.wav"))
    out = tmp_path / "out"

    def some_written(_pid):
        return out.is_dir() and any(p.suffix == ".csv" for p in out.iterdir())

    argv = ["predict", str(mean_model), *wavs * 1, "-o", str(out), "--quiet"]
    status, err, _ = _interrupt(argv, tmp_path, after=60, until=some_written)
    assert status in (0, 130), err
    if status == 130:
        kept = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
        assert err.startswith("headmotion: interrupted; kept") or "nothing written" in err
        assert err.count("\n") == 1 and "Traceback" not in err
        for name in kept:  # every file there is whole
            lines = (out / name).read_text().splitlines()
            assert lines[0].startswith("time_s") and len(lines) > 10
        assert not [p for p in out.iterdir() if p.name.endswith(".partial")]


def _mapped(name):
    """A condition: the process has a file whose path holds ``name`` mapped (an import
    of that library is under way or done)."""

    def holds(pid):
        try:
            with open(f"/proc/{pid}/maps") as handle:
                return name in handle.read()
        except OSError:
            return False

    return holds


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads the process's maps from /proc")
@pytest.mark.parametrize("library", ["/numpy/", "/scipy/", "/sklearn/"])
def test_ctrl_c_during_the_start_is_one_line(tmp_path, library):
    # While the command imports its libraries: no traceback, the interrupt's status.
    argv = ["compare", "--quick", "--out", "res", "--quiet"]
    status, err, _ = _interrupt(argv, tmp_path, after=120, until=_mapped(library))
    assert status == 130, err
    assert err.strip() == "headmotion: interrupted; nothing written"
    assert os.listdir(tmp_path) == []


def _swallowed_ctrl_c():
    """Ctrl-C where CPython cannot raise it: a weakref callback's exception is reported
    to ``sys.unraisablehook`` ("Exception ignored in ...") and dropped."""
    from sklearn_headmotion.cli import _main

    class Dropped:
        pass

    def callback(reference):
        _main._on_interrupt(signal.SIGINT, None)

    thing = Dropped()
    reference = weakref.ref(thing, callback)
    del thing  # the callback runs here; its KeyboardInterrupt does not come out
    return reference


def test_a_ctrl_c_that_cpython_swallows_is_raised_by_the_next_import(tmp_path):
    from sklearn_headmotion.cli import _main

    (tmp_path / "headmotion_fresh_module.py").write_text("VALUE = 1\n")
    sys.path.insert(0, str(tmp_path))
    try:
        with _main._interrupts_remembered():
            _swallowed_ctrl_c()
            assert _main._LOST  # kept, not printed
            with pytest.raises(KeyboardInterrupt):
                import headmotion_fresh_module  # noqa: F401
            assert not _main._LOST  # raised once
        assert sys.unraisablehook is not _main._keep_swallowed_interrupts
    finally:
        sys.path.remove(str(tmp_path))
        sys.modules.pop("headmotion_fresh_module", None)


def test_a_swallowed_ctrl_c_with_no_import_after_it_ends_the_command_as_one(monkeypatch, capsys):
    from sklearn_headmotion.cli import _main

    def command_whose_ctrl_c_is_swallowed(argv):
        _swallowed_ctrl_c()
        return 0

    monkeypatch.setattr(_main, "_run", command_whose_ctrl_c_is_swallowed)
    assert _main.main([]) == 130
    err = capsys.readouterr().err
    assert err.startswith("headmotion: interrupted") and "Exception ignored" not in err
