"""Files and folders that exist but cannot be read or written: named as permission.

Each command runs in a subprocess as a user without the right: as root (CI), the
subprocess imports what the commands need and then drops to ``nobody`` (the Python
installation itself may lie where ``nobody`` cannot read); as another user the files'
modes alone deny it.
"""

import os
import shutil
import subprocess
import sys
import tempfile

import pytest

NOBODY = 65534
# Everything the commands import, imported first; then the privileges dropped.
_DROP_AND_RUN = f"""
import os, sys, json, csv, tempfile, warnings, encodings.idna, encodings.utf_8_sig
import importlib.readers, importlib.resources
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot
import skops.io
import importlib, pkgutil
import sklearn_headmotion
# The package imports its modules when they are used; the user below cannot read this
# interpreter's files, so every module is imported while they still can be.
for module in pkgutil.walk_packages(sklearn_headmotion.__path__, "sklearn_headmotion."):
    if module.name.endswith("__main__"):  # runs the command when imported
        continue
    try:
        importlib.import_module(module.name)
    except ImportError:  # an extra that is not installed
        pass
from sklearn_headmotion.cli import main
from sklearn_headmotion.cli import _corpus_commands, _predict_command
# Reading a package resource imports more of importlib lazily (on Python 3.13,
# importlib.resources._adapters): read one while the interpreter's files are readable.
importlib.resources.files("sklearn_headmotion.visualization").joinpath(
    "_rating_page.html"
).read_text()
if os.geteuid() == 0:
    os.setgroups([])
    os.setgid({NOBODY})
    os.setuid({NOBODY})
sys.exit(main(sys.argv[1:]))
"""


@pytest.fixture
def place(corpus_dir, mean_model):
    """A folder every user can enter, with a corpus, a model and a speech file, and a
    private folder (only its owner may enter) and an unreadable file inside it."""
    root = tempfile.mkdtemp(prefix="headmotion-permissions-")
    os.chmod(root, 0o777)  # every user may write here, not in the folders below
    corpus = os.path.join(root, "corpus")
    shutil.copytree(corpus_dir, corpus)
    shutil.copy(mean_model, os.path.join(root, "mean.skops"))
    wav = sorted(f for f in os.listdir(corpus) if f.endswith(".wav"))[0]
    shutil.copy(os.path.join(corpus, wav), os.path.join(root, "speech.wav"))
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames:
            os.chmod(os.path.join(dirpath, name), 0o755)
        for name in filenames:
            os.chmod(os.path.join(dirpath, name), 0o644)
    private = os.path.join(root, "private")
    shutil.copytree(corpus, private)
    os.chmod(private, 0o700)  # entered by its owner only
    unreadable = os.path.join(root, "secret.wav")
    shutil.copy(os.path.join(root, "speech.wav"), unreadable)
    os.chmod(unreadable, 0o000)
    locked = os.path.join(root, "locked")
    os.mkdir(locked)
    os.chmod(locked, 0o555)  # readable, not writable
    yield root
    shutil.rmtree(root)


def _as_another_user(place, *argv):
    """``headmotion ARGV`` as a user without rights to the private files."""
    if os.geteuid() != 0 and os.access(os.path.join(place, "secret.wav"), os.R_OK):
        pytest.skip("this user can read a file of mode 000 and is not root")
    env = {**os.environ, "HOME": place, "MPLCONFIGDIR": os.path.join(place, "mpl")}
    env["NUMBA_CACHE_DIR"] = os.path.join(place, "numba")
    done = subprocess.run(
        [sys.executable, "-c", _DROP_AND_RUN, *argv],
        capture_output=True,
        text=True,
        cwd=place,
        env=env,
        timeout=300,
    )
    return done.returncode, done.stderr


@pytest.mark.parametrize(
    "argv, named",
    [
        (["predict", "mean.skops", "secret.wav", "-o", "out/"], "secret.wav exists but"),
        (["predict", "mean.skops", "private/utt000.wav", "-o", "out/"], "cannot reach"),
        (["predict", "mean.skops", "speech.wav", "-o", "locked/out/"], "cannot write in"),
        (["predict", "private/mean.skops", "speech.wav", "-o", "out/"], "model file"),
        (["train", "--corpus", "private", "--model", "mean-pose", "-o", "m.skops"], "corpus"),
        (["train", "--corpus", "corpus", "--model", "mean-pose", "-o", "locked/m.skops"], "write"),
        (["compare", "--corpus", "private", "--quick", "--out", "r"], "corpus folder"),
        (["score", "--truth", "corpus", "--predictions", "p=private", "--out", "r"], "private"),
        (["adapt", "natural", "--corpus", "private", "-o", "me.skops"], "corpus folder"),
        (["stream", "natural", "secret.wav"], "secret.wav exists but"),
        (["rating-kit", "secret.wav", "--system", "m=mean.skops", "-o", "kit"], "secret.wav"),
    ],
)
def test_a_file_that_exists_but_cannot_be_read_or_written_is_named_as_permission(
    place, argv, named
):
    status, err = _as_another_user(place, *argv)
    assert status == 1, err
    assert "permission denied" in err and named in err, err
    assert "not found" not in err and "does not exist" not in err and "Traceback" not in err
    assert not os.path.exists(os.path.join(place, "out"))
