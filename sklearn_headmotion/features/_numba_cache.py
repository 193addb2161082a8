"""Safe use of numba's on-disk cache of librosa's compiled functions across processes.

librosa compiles its numba functions with ``cache=True``: the machine code goes to
``__pycache__/*.nbi`` (an index) and ``*.nbc`` (the code) beside librosa's sources, or
under ``NUMBA_CACHE_DIR``. Functions with explicit signatures compile as their module
is imported, the others at their first call with each new argument type, at any time
in a process. A compiled function calls the functions it uses by symbol names that
include a counter of the process that compiled them. numba writes each file
atomically, but not the set of files: when several processes compile at once, the
index of one function and the code it links to can come from different processes, and
every process that loads that cache afterwards crashes with a segmentation fault inside
librosa (seen in ``librosa.pyin`` and ``librosa.onset.onset_detect``, numba 0.67 and
0.68). ``benchmarks/bench_numba_cache.py`` reproduces it.

So the package's default path imports no librosa module that numba compiles (its own
spectral analysis, YIN and onset detection, ``features/_spectral.py``), and the one
librosa function it still offers, ``pyin`` (``AudioFeatures(f0_method="pyin")``), runs
every call under an inter-process file lock: a compile that a call may trigger, at its
first use or later with another argument type, never overlaps another process's.
"""

import contextlib
import hashlib
import os
import tempfile
import threading

try:  # POSIX; on Windows the guard only serialises the threads of one process
    import fcntl
except ImportError:  # pragma: no cover - not on the platforms CI runs
    fcntl = None

__all__ = ["numba_cache_lock"]

_thread_lock = threading.RLock()
_held = [False]  # whether the thread holding _thread_lock holds the file lock


def _lock_path():
    """One lock file per librosa installation and numba cache folder."""
    import importlib.util

    spec = importlib.util.find_spec("librosa")
    origin = spec.origin if spec is not None else ""
    where = f"{os.path.realpath(origin)}|{os.environ.get('NUMBA_CACHE_DIR', '')}"
    digest = hashlib.sha1(where.encode()).hexdigest()[:16]
    return os.path.join(tempfile.gettempdir(), f"sklearn_headmotion-numba-{digest}.lock")


@contextlib.contextmanager
def numba_cache_lock():
    """Hold the inter-process lock of numba's cache of librosa for the block.

    Every call into librosa code that numba compiles goes inside this block; the lock
    is re-entrant within a thread.

    Yields
    ------
    None
        Inside the block, librosa may compile and write numba's cache.
    """
    with _thread_lock:
        if fcntl is None or _held[0]:  # nested in this thread: the lock is held already
            yield
            return
        try:
            handle = open(_lock_path(), "a")  # noqa: SIM115 - held for the block
        except OSError:  # an unwritable temporary folder: run unguarded, as librosa does
            yield
            return
        with handle:
            fcntl.flock(handle, fcntl.LOCK_EX)
            _held[0] = True
            try:
                yield
            finally:
                _held[0] = False
                fcntl.flock(handle, fcntl.LOCK_UN)
