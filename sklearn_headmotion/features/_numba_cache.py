"""Safe use of numba's on-disk cache of librosa's compiled functions across processes.

librosa compiles its numba functions with ``cache=True``: the machine code goes to
``__pycache__/*.nbi`` (an index) and ``*.nbc`` (the code) beside librosa's sources. A
compiled function calls the functions it uses by symbol names that include a counter of
the process that compiled them, so the names differ between processes that imported
librosa's modules in different orders. numba writes each file atomically, but not the
set of files: when several processes compile at once on an empty cache, the index of
one function and the code it links to can come from different processes. Every process
that loads that cache afterwards crashes with a segmentation fault inside librosa (seen
in ``librosa.pyin``, with numba 0.67 and 0.68). ``benchmarks/bench_numba_cache.py``
reproduces it.

The fix here: the first use of librosa in each process (for each code path) runs under
an inter-process lock, so only one process at a time compiles and writes the cache, and
every later process loads a cache written whole by one process. After its first call
a process has its code in memory and writes nothing more, so later calls run unlocked
and in parallel.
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

__all__ = ["librosa_first_use"]

_compiled_here = set()
_thread_lock = threading.Lock()


def _lock_path():
    """One lock file per librosa installation and numba cache folder."""
    import librosa

    where = f"{os.path.realpath(librosa.__file__)}|{os.environ.get('NUMBA_CACHE_DIR', '')}"
    digest = hashlib.sha1(where.encode()).hexdigest()[:16]
    return os.path.join(tempfile.gettempdir(), f"sklearn_headmotion-numba-{digest}.lock")


@contextlib.contextmanager
def _interprocess_lock():
    with _thread_lock:
        if fcntl is None:  # pragma: no cover
            yield
            return
        try:
            handle = open(_lock_path(), "a")  # noqa: SIM115 - held for the block
        except OSError:  # an unwritable temporary folder: run unguarded, as librosa does
            yield
            return
        with handle:
            fcntl.flock(handle, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(handle, fcntl.LOCK_UN)


@contextlib.contextmanager
def librosa_first_use(path):
    """Run the first use of a librosa code path in this process under a cache lock.

    Parameters
    ----------
    path : hashable
        Names the code path (e.g. the F0 method), so that a path that compiles other
        functions takes the lock on its own first use too.

    Yields
    ------
    None
        Inside the block, librosa may compile and write numba's cache.
    """
    if path in _compiled_here:
        yield
        return
    with _interprocess_lock():
        yield
        _compiled_here.add(path)
