"""librosa's numba cache across processes: no crash after concurrent first uses."""

import os
import subprocess
import sys
import textwrap

import pytest

# Features in two orders of first use, as the comparison's workers and a user's program.
WRITER = textwrap.dedent(
    """
    import sys, numpy as np
    from sklearn_headmotion import AudioFeatures
    y = np.random.default_rng(int(sys.argv[2])).uniform(-0.5, 0.5, 16000)
    for method in (("yin", "pyin") if sys.argv[1] == "a" else ("pyin", "yin")):
        AudioFeatures(f0_method=method).fit_transform([y])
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
        for k in range(4)
    ]
    for writer in writers:
        _, err = writer.communicate(timeout=900)
        assert writer.returncode == 0, err[-2000:]
    assert any(tmp_path.rglob("*.nbi")), "the writers cached nothing: the test tests nothing"
    _run_check(env)


LOCK_HOLDER = textwrap.dedent(
    """
    import sys, time
    from sklearn_headmotion.features._numba_cache import librosa_first_use
    with librosa_first_use("test"):
        start = time.time()
        time.sleep(1.0)
        end = time.time()
    with librosa_first_use("test"):  # a path used before: no lock, no wait
        pass
    print(start, end)
    """
)


def test_first_uses_in_two_processes_do_not_overlap():
    holders = [
        subprocess.Popen([sys.executable, "-c", LOCK_HOLDER], stdout=subprocess.PIPE, text=True)
        for _ in range(2)
    ]
    spans = sorted(tuple(map(float, h.communicate(timeout=60)[0].split())) for h in holders)
    assert all(h.returncode == 0 for h in holders)
    (_, first_end), (second_start, _) = spans
    assert second_start >= first_end - 0.01
