"""Parallel loops with one thread budget: each worker's BLAS runs one thread.

With ``n_jobs`` workers on a machine of ``n_jobs`` cores, a BLAS that also starts one
thread per core in every worker oversubscribes the cores several times over (a gradient
pass measured 8.5 times slower on two busy cores). So, as scikit-learn does for its own
parallel loops, every task the package hands to joblib (or to a Dask cluster through
joblib) runs under ``threadpool_limits(1)``, and so does the parent while it waits.
``n_jobs=None`` (and 1) leaves everything as the libraries set it.
"""

import contextlib
import functools
import importlib
import sys
import threading
from concurrent.futures.process import BrokenProcessPool
from numbers import Integral

from joblib import Parallel, delayed, effective_n_jobs
from joblib.parallel import LokyBackend, SequentialBackend, get_active_backend
from threadpoolctl import ThreadpoolController

from .._compat import Interval

__all__ = [
    "N_JOBS",
    "WorkerDiedError",
    "one_blas_thread",
    "run_parallel",
    "while_workers_start",
    "worker_death_errors",
]

#: The ``n_jobs`` a parameter validation accepts, as joblib and scikit-learn read it:
#: None, a positive count, or a negative one counted from the cores (-1: every core, -2:
#: all but one, ...); 0 is refused.
N_JOBS = [
    Interval(Integral, 1, None, closed="left"),
    Interval(Integral, None, -1, closed="right"),
    None,
]


class WorkerDiedError(ChildProcessError):
    """A worker process died (killed, out of memory) before its task returned.

    Examples
    --------
    >>> from sklearn_headmotion.utils import WorkerDiedError
    >>> issubclass(WorkerDiedError, OSError)  # caught with the other system errors
    True
    """


def worker_death_errors():
    """The exceptions by which joblib's backends report a worker that died.

    loky's and multiprocessing's broken pools, and Dask's ``KilledWorker`` when
    ``distributed`` is in use (it is not imported for this).
    """
    errors = [BrokenProcessPool]
    scheduler = sys.modules.get("distributed.scheduler")
    if scheduler is not None and hasattr(scheduler, "KilledWorker"):
        errors.append(scheduler.KilledWorker)
    return tuple(errors)


_pools = {"controller": None, "modules": -1}


def _thread_pools():
    """The process's thread pools (BLAS, OpenMP), found once and again after an import.

    Finding them reads the process's list of loaded libraries, which costs milliseconds:
    done for every call, it was the larger part of computing a short utterance's
    features. A library comes with a module, so a new import means a new look.
    """
    if _pools["controller"] is None or len(sys.modules) != _pools["modules"]:
        _pools["modules"] = len(sys.modules)
        _pools["controller"] = ThreadpoolController()
    return _pools["controller"]


def limited_threads(limits):
    """Every thread pool limited to ``limits`` threads in the block (None: unchanged).

    Parameters
    ----------
    limits : int or None
        Threads per pool.

    Returns
    -------
    context manager
    """
    if limits is None:
        return contextlib.nullcontext()
    return _thread_pools().limit(limits=limits)


def one_blas_thread(method):
    """Run ``method`` with BLAS (and OpenMP) limited to one thread.

    For the steps whose float32 sums would otherwise depend on the number of BLAS
    threads (a product split across threads is summed in another order): with one
    thread they give the same result in the parent, in a joblib worker and on a Dask
    cluster. Their matrices are too small for BLAS threads to pay anyway.
    """

    @functools.wraps(method)
    def limited(*args, **kwargs):
        with limited_threads(1):
            return method(*args, **kwargs)

    return limited


class _OneThread:
    """``function`` called with every thread pool (BLAS, OpenMP) limited to one thread."""

    def __init__(self, function):
        self.function = function

    def __call__(self, *args, **kwargs):
        with limited_threads(1):
            return self.function(*args, **kwargs)


def run_parallel(tasks, *, n_jobs=None, verbose=0, return_as="list"):
    """Run joblib ``delayed`` tasks, one BLAS thread per worker when ``n_jobs`` is set.

    Parameters
    ----------
    tasks : iterable of (function, args, kwargs)
        What ``joblib.delayed(function)(*args, **kwargs)`` makes.
    n_jobs : int, default=None
        joblib's ``n_jobs``. None or 1: joblib's and the BLAS's own defaults. Otherwise
        every task, and the parent while the workers run, uses one BLAS thread.
    verbose : int, default=0
        joblib's ``verbose``.
    return_as : {"list", "generator"}, default="list"
        ``"generator"`` yields each result as soon as it and those before it are done.

    Returns
    -------
    list or generator
        The tasks' results, in order.
    """
    results = _results_in_order(tasks, n_jobs, verbose)
    return results if return_as == "generator" else list(results)


def _in_this_process(n_jobs):
    """Whether joblib would run the tasks one by one in this process: then they are run
    so directly, without its machinery (a millisecond a call, which short utterances
    paid once each)."""
    backend, _ = get_active_backend()
    return isinstance(backend, SequentialBackend) or (
        n_jobs in (None, 1) and isinstance(backend, LokyBackend) and effective_n_jobs(n_jobs) == 1
    )


def _results_in_order(tasks, n_jobs, verbose):
    if not verbose and _in_this_process(n_jobs):
        for function, args, kwargs in tasks:
            yield function(*args, **kwargs)
        return
    limits = None if n_jobs is None or n_jobs == 1 else 1  # None: as the libraries set it
    with limited_threads(limits):
        if limits is not None:
            tasks = ((_OneThread(function), args, kwargs) for function, args, kwargs in tasks)
        yield from Parallel(n_jobs=n_jobs, verbose=verbose, return_as="generator")(tasks)


def _warm_up(modules, work):
    for name in modules:
        importlib.import_module(name)
    if work is not None:
        work()


def while_workers_start(n_jobs, modules, work, function, *args):
    """``function(*args)``, computed while joblib's local worker processes start.

    A worker's first task pays for its start: the interpreter, the imports, the
    compiled code loaded. Here the calling thread starts the workers of the process pool
    that the next ``run_parallel(..., n_jobs=n_jobs)`` reuses (joblib keeps one pool per
    count of workers), each importing ``modules`` and calling ``work`` (a picklable
    function, e.g. one that runs the compiled code once), while another thread computes
    ``function(*args)`` (say, synthesising a corpus). joblib's loop stays in the calling
    thread, where Ctrl-C ends it and its workers as in any loop. Nothing is started for
    one job, or when the active backend is not joblib's local process pool (a Dask
    cluster starts its own workers).

    Parameters
    ----------
    n_jobs : int or None
        The next loop's ``n_jobs``.
    modules : sequence of str
        Modules every worker imports.
    work : callable or None
        Called in every worker after the imports.
    function : callable
        The work done meanwhile; its exceptions are raised here.
    *args
        Its arguments.

    Returns
    -------
    object
        What ``function`` returned.
    """
    backend, _ = get_active_backend()
    n_workers = effective_n_jobs(n_jobs) if n_jobs is not None else 1
    if n_workers <= 1 or not isinstance(backend, LokyBackend):
        return function(*args)
    outcome = {}

    def compute():
        try:
            outcome["result"] = function(*args)
        except BaseException as err:  # raised again in the calling thread
            outcome["error"] = err

    thread = threading.Thread(target=compute, name="headmotion-meanwhile", daemon=True)
    thread.start()
    # A failure to start is the next loop's to report: it meets it again, in its task.
    with contextlib.suppress(Exception):
        Parallel(n_jobs=n_jobs)(delayed(_warm_up)(modules, work) for _ in range(n_workers))
    thread.join()
    if "error" in outcome:
        raise outcome["error"]
    return outcome["result"]
