"""Running the package's parallel work on a Dask cluster through joblib's Dask backend."""

import contextlib
from numbers import Integral, Real

from .._compat import Interval, validate_params

DASK_EXTRA_HINT = "pip install 'sklearn-headmotion[cluster]' (dask[distributed])"


def _distributed():
    try:
        import distributed
    except ImportError as err:
        raise ImportError(
            f"A Dask cluster needs the 'distributed' package: {DASK_EXTRA_HINT}."
        ) from err
    return distributed


@validate_params(
    {
        "scheduler": [str, None],
        "n_workers": [Interval(Integral, 1, None, closed="left")],
        "threads_per_worker": [Interval(Integral, 1, None, closed="left")],
        "timeout": [Interval(Real, 0, None, closed="neither")],
    },
    prefer_skip_nested_validation=True,
)
def dask_backend(scheduler=None, *, n_workers=2, threads_per_worker=1, timeout=20.0):
    """Run every joblib-parallel step of the package on a Dask cluster.

    Inside the ``with`` block, joblib sends its tasks to the cluster's workers, so
    feature extraction (:class:`~sklearn_headmotion.AudioFeatures`,
    :func:`~sklearn_headmotion.features.cached_features`), the per-class HMM training of
    :class:`~sklearn_headmotion.TrajectoryHMMRegressor`, ``GridSearchCV`` and
    ``cross_val_predict`` over the package's pipelines, and
    :func:`~sklearn_headmotion.comparison.run_comparison` run there with ``n_jobs=None``
    (a step's explicit ``n_jobs`` still caps it). Results are the same as a local run's:
    tasks come back in order and every random choice is made from ``random_state``
    before tasks are sent. Audio given as file paths is read by the workers, so the
    files must be on a file system every worker sees.

    Parameters
    ----------
    scheduler : str, default=None
        Address of a running scheduler (``"tcp://10.0.0.5:8786"``, as ``dask scheduler``
        prints). None starts a ``distributed.LocalCluster`` on this machine for the block
        and closes it after.
    n_workers : int, default=2
        Worker processes of the local cluster (ignored with ``scheduler``).
    threads_per_worker : int, default=1
        Threads per local worker: 1 suits the package's NumPy-heavy tasks.
    timeout : float, default=20.0
        Seconds to wait for the scheduler at ``scheduler`` to answer.

    Returns
    -------
    context manager
        Entering it connects (or starts the local cluster) and gives the
        ``distributed.Client`` (its ``dashboard_link`` shows the work).

    Examples
    --------
    >>> from sklearn_headmotion.utils import dask_backend
    >>> with dask_backend("tcp://scheduler:8786") as client:  # doctest: +SKIP
    ...     search.fit(X, y, groups=speakers)
    """
    return _on_dask(scheduler, n_workers, threads_per_worker, timeout)


@contextlib.contextmanager
def _on_dask(scheduler, n_workers, threads_per_worker, timeout):
    distributed = _distributed()
    import joblib

    with contextlib.ExitStack() as stack:
        if scheduler is None:
            cluster = stack.enter_context(
                distributed.LocalCluster(
                    n_workers=n_workers,
                    threads_per_worker=threads_per_worker,
                    processes=True,
                    dashboard_address=None,
                )
            )
            client = stack.enter_context(distributed.Client(cluster))
        else:
            try:
                client = stack.enter_context(distributed.Client(scheduler, timeout=f"{timeout}s"))
            except OSError as err:
                raise OSError(f"No Dask scheduler answers at {scheduler!r} ({err}).") from err
        stack.enter_context(joblib.parallel_config(backend="dask", n_jobs=-1))
        yield client
