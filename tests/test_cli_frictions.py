"""The command line's start and its messages: light imports, examples, suggestions."""

import shlex
import subprocess
import sys

import pytest

from sklearn_headmotion.cli import build_parser, main
from sklearn_headmotion.cli._examples import EXAMPLES

HEAVY = ("sklearn", "scipy", "librosa", "joblib", "soundfile", "numba")


def _help_imports(argv):
    """The heavy libraries a fresh process has imported after ``headmotion ARGV``."""
    code = (
        "import sys\n"
        "from sklearn_headmotion.cli import main\n"
        "try:\n"
        f"    main({argv!r})\n"
        "except SystemExit:\n"
        "    pass\n"
        f"print(sorted({{m.split('.')[0] for m in sys.modules}} & {set(HEAVY)!r}))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    return done.stdout.strip().splitlines()[-1]


@pytest.mark.parametrize("command", [None, *EXAMPLES])
def test_help_imports_no_heavy_library(command):
    # --help must start at once: scikit-learn, SciPy and librosa wait for a command's work.
    argv = ["--help"] if command is None else [command, "--help"]
    assert _help_imports(argv) == "[]"


def test_every_command_has_examples_that_parse():
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    assert set(commands) == set(EXAMPLES)
    for name, lines in EXAMPLES.items():
        assert commands[name].description, name  # every command says what it does
        assert "examples:" in commands[name].format_help()
        for line in lines:
            argv = shlex.split(line.split("|")[-1])
            assert argv[0] == "headmotion"
            args = parser.parse_args(argv[1:])
            assert args.command == name, line


def test_compare_and_score_take_o_as_every_writing_command_does():
    parser = build_parser()
    assert parser.parse_args(["compare", "-o", "res"]).out == "res"
    assert parser.parse_args(["compare", "--out", "res"]).out == "res"
    args = parser.parse_args(["score", "--truth", "t", "--predictions", "a=b", "-o", "s"])
    assert args.out == "s"


def test_near_miss_names_get_a_suggestion(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["comprae"])
    assert stop.value.code == 2
    assert "did you mean 'compare'?" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["train", "--model", "natral", "--corpus", "x", "-o", "m.skops"])
    assert "did you mean 'natural'?" in capsys.readouterr().err


def test_a_system_to_train_first_says_how(tmp_path, capsys):
    wav = tmp_path / "speech.wav"
    _write_wav(wav)
    assert main(["predict", "mlp-context", str(wav), "-o", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "'mlp-context' is a system to train" in err
    assert "headmotion train --corpus DIR --model mlp-context" in err
    assert main(["predict", "natual", str(wav), "-o", str(tmp_path / "out")]) == 1
    assert "did you mean 'natural'?" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("command", ["predict", "stream"])
def test_swapped_model_and_speech_are_named(tmp_path, capsys, command):
    wav = tmp_path / "speech.wav"
    _write_wav(wav)
    argv = [command, str(wav), "natural"] + (["-o", str(tmp_path / "o")] * (command == "predict"))
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "'natural' is a model, given after the speech: the model comes first" in err
    assert f"headmotion {command} natural {wav}" in err


def _write_wav(path, seconds=1.0, sr=16000):
    import numpy as np
    import soundfile

    t = np.arange(int(seconds * sr)) / sr
    soundfile.write(path, 0.1 * np.sin(2 * np.pi * 200 * t), sr)
