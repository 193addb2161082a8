"""One thread budget: inside the package's parallel workers, BLAS runs one thread."""

import numpy as np
import pytest
from joblib import delayed, parallel_config
from threadpoolctl import threadpool_info

from sklearn_headmotion.utils._parallel import run_parallel


def _blas_threads():
    np.dot(np.ones((50, 50)), np.ones((50, 50)))  # BLAS loaded and used
    return [pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"]


def test_a_worker_sees_one_blas_thread():
    np.dot(np.ones((50, 50)), np.ones((50, 50)))
    for backend_jobs in (2, -1):
        seen = run_parallel([delayed(_blas_threads)() for _ in range(4)], n_jobs=backend_jobs)
        assert all(threads and set(threads) == {1} for threads in seen), seen
    # Threads of the parent (joblib's threading backend, as on a Dask worker) too: there
    # joblib itself limits nothing.
    with parallel_config(backend="threading"):
        seen = run_parallel([delayed(_blas_threads)() for _ in range(4)], n_jobs=2)
    assert all(threads and set(threads) == {1} for threads in seen), seen


def test_without_n_jobs_the_libraries_keep_their_defaults():
    own = _blas_threads()
    assert run_parallel([delayed(_blas_threads)()], n_jobs=None) == [own]
    assert _blas_threads() == own  # nothing left limited after a parallel loop
    run_parallel([delayed(_blas_threads)() for _ in range(2)], n_jobs=2)
    assert _blas_threads() == own


def test_the_work_meanwhile_returns_and_raises_as_called_directly():
    from sklearn_headmotion.utils._parallel import while_workers_start

    assert while_workers_start(2, ["json"], None, sum, [1, 2, 3]) == 6
    assert while_workers_start(1, ["json"], None, max, [1, 5]) == 5  # one job: no workers
    with pytest.raises(ZeroDivisionError):
        while_workers_start(2, ["json"], None, divmod, 1, 0)


def test_the_thread_pools_are_found_once_per_process_and_limited(monkeypatch):
    """Finding the thread pools reads the process's libraries: once, not on every call."""
    from threadpoolctl import threadpool_info

    import sklearn_headmotion.utils._parallel as parallel

    found = []
    real = parallel.ThreadpoolController
    monkeypatch.setattr(parallel, "ThreadpoolController", lambda: found.append(1) or real())
    monkeypatch.setitem(parallel._pools, "controller", None)

    @parallel.one_blas_thread
    def threads_inside():
        return [pool["num_threads"] for pool in threadpool_info()]

    assert set(threads_inside()) <= {1}
    assert set(threads_inside()) <= {1}
    assert len(found) == 1
