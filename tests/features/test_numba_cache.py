"""librosa's numba cache across processes: nothing compiled on the default path, and no
crash after concurrent uses of pYIN."""

import os
import subprocess
import sys
import textwrap

import pytest

# Features and onsets in two orders of first use, float32 and float64 waveforms (new
# argument types later in the same process), as the comparison's workers and a user's
# program.
WRITER = textwrap.dedent(
    """
    import sys, numpy as np
    from sklearn_headmotion import AudioFeatures
    from sklearn_headmotion.metrics import speech_onsets
    y = np.random.default_rng(int(sys.argv[2])).uniform(-0.5, 0.5, 16000)
    first = sys.argv[1] == "a"
    for dtype in (np.float32, np.float64) if first else (np.float64, np.float32):
        for method in ("yin", "pyin") if first else ("pyin", "yin"):
            AudioFeatures(f0_method=method).fit_transform([y.astype(dtype)])
        speech_onsets([y.astype(dtype)])
    """
)

# pYIN of a 150 Hz tone, through the package and through librosa itself.
PYIN_CHECK = textwrap.dedent(
    """
    import numpy as np, librosa
    from sklearn_headmotion import AudioFeatures
    t = np.arange(16000) / 16000
    y = 0.5 * np.sin(2 * np.pi * 150 * t)
    feats = AudioFeatures(f0_method="pyin", include_voicing=True).fit_transform([y])[0]
    f0 = np.exp(np.median(feats[feats[:, -1] >= np.median(feats[:, -1]), -2]))
    assert abs(f0 - 150) < 5, f0
    f0, _, _ = librosa.pyin(y.astype(np.float32), fmin=60, fmax=400, sr=16000)
    assert abs(np.nanmedian(f0) - 150) < 5, np.nanmedian(f0)
    for dtype in (np.float32, np.float64):
        librosa.onset.onset_detect(y=(y * (t % 0.5 < 0.25)).astype(dtype), sr=16000)
    print("pyin ok")
    """
)


def _run_check(env=None):
    """Run the pYIN check in a fresh interpreter; a crash fails with its traceback."""
    done = subprocess.run(
        [sys.executable, "-X", "faulthandler", "-c", PYIN_CHECK],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert done.returncode == 0 and "pyin ok" in done.stdout, (
        f"pYIN in a subprocess exited with {done.returncode} "
        f"({'a signal: the process crashed' if done.returncode < 0 else 'an error'}):\n"
        f"{done.stderr[-3000:]}"
    )


def test_pyin_runs_in_a_fresh_process_on_this_environment_cache():
    # The environment's own numba cache, as a user's program meets it.
    _run_check()


@pytest.mark.slow
def test_concurrent_first_uses_leave_a_cache_that_loads(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    writers = [
        subprocess.Popen(
            [sys.executable, "-c", WRITER, "ab"[k % 2], str(k)],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        for k in range(2)  # both orders of first use, at once
    ]
    for writer in writers:
        _, err = writer.communicate(timeout=900)
        assert writer.returncode == 0, err[-2000:]
    assert any(tmp_path.rglob("*.nbi")), "the writers cached nothing: the test tests nothing"
    _run_check(env)


LOCK_HOLDER = textwrap.dedent(
    """
    import sys, time
    from sklearn_headmotion.features._numba_cache import numba_cache_lock
    for _ in range(2):  # every use takes the lock, not only the first
        with numba_cache_lock():
            with numba_cache_lock():  # nested in one thread: no deadlock
                start = time.time()
                time.sleep(0.5)
                end = time.time()
        print(start, end)
    """
)


def test_every_locked_call_excludes_the_other_process():
    holders = [
        subprocess.Popen([sys.executable, "-c", LOCK_HOLDER], stdout=subprocess.PIPE, text=True)
        for _ in range(2)
    ]
    outputs = [h.communicate(timeout=60)[0] for h in holders]
    assert all(h.returncode == 0 for h in holders)
    spans = sorted(
        tuple(map(float, line.split())) for out in outputs for line in out.split("\n") if line
    )
    assert len(spans) == 4
    for (_, end), (start, _) in zip(spans, spans[1:]):
        assert start >= end - 0.01


# The default path's audio analysis: features and onsets of every waveform type.
DEFAULT_PATH = textwrap.dedent(
    """
    import numpy as np
    from sklearn_headmotion import AudioFeatures
    from sklearn_headmotion.metrics import speech_onsets
    y = np.random.default_rng(0).uniform(-0.5, 0.5, 16000)
    for x in (y.astype(np.float32), y, (y * 30000).astype(np.int16)):
        AudioFeatures(include_voicing=True).fit_transform([x])
    for x in (y.astype(np.float32), y):
        speech_onsets([x])
    """
)


def test_the_default_path_compiles_nothing(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    done = subprocess.run(
        [sys.executable, "-c", DEFAULT_PATH], env=env, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert not [p for p in tmp_path.rglob("*") if p.is_file()], "numba compiled and cached code"


@pytest.mark.slow
def test_compare_quick_leaves_a_fresh_numba_cache_empty(tmp_path):
    cache = tmp_path / "numba"
    cache.mkdir()
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    command = [sys.executable, "-m", "sklearn_headmotion.cli", "compare", "--quick", "--quiet"]
    done = subprocess.run(
        [*command, "--out", str(tmp_path / "out")], env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert (tmp_path / "out" / "report.md").is_file()
    assert not [p for p in cache.rglob("*") if p.is_file()], "numba compiled and cached code"
