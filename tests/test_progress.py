"""Progress of long commands: steps with an ETA, a heartbeat inside long steps, --quiet."""

import io
import time

import pytest

from sklearn_headmotion._progress import Progress
from sklearn_headmotion.cli import main


def test_a_long_step_keeps_saying_it_runs_and_steps_give_the_time_left():
    stream = io.StringIO()
    progress = Progress(2, stream=stream, heartbeat=0.05)
    with progress.working("training x"):
        time.sleep(0.3)
    progress.step("x")
    lines = stream.getvalue().splitlines()
    assert sum("training x: still running" in line for line in lines) >= 3
    assert "1/2 x" in lines[-1] and "left" in lines[-1]
    progress.step("y")
    assert "left" not in stream.getvalue().splitlines()[-1]  # the last step: done


def test_disabled_progress_writes_nothing():
    stream = io.StringIO()
    progress = Progress(1, stream=stream, enabled=False, heartbeat=0.01)
    with progress.working("x"):
        time.sleep(0.05)
    progress.step("x")
    assert stream.getvalue() == ""


@pytest.mark.extra("secure")
def test_quiet_commands_write_no_progress(corpus_dir, tmp_path, capsys):
    argv = ["train", "--corpus", str(corpus_dir), "--model", "mean-pose"]
    assert main([*argv, "-o", str(tmp_path / "a.skops")]) == 0
    assert "training mean-pose on" in capsys.readouterr().err
    assert main([*argv, "-o", str(tmp_path / "b.skops"), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and "wrote" in captured.out
