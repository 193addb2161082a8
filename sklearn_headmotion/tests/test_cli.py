import subprocess
import sys

import pytest

from sklearn_headmotion import __version__
from sklearn_headmotion.cli import main


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert __version__ in capsys.readouterr().out


def test_help_without_a_command(capsys):
    assert main([]) == 0
    assert "usage: headmotion" in capsys.readouterr().out


def test_unknown_command_fails():
    with pytest.raises(SystemExit) as info:
        main(["nonsense"])
    assert info.value.code == 2


def test_module_entry_point_runs():
    result = subprocess.run(
        [sys.executable, "-m", "sklearn_headmotion.cli", "--help"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0 and "head" in result.stdout
