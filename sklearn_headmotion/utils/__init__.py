"""Utilities: the Dask backend, and estimator checks for developers of sequence estimators."""

from ._dask import dask_backend
from ._parallel import WorkerDiedError

__all__ = ["WorkerDiedError", "dask_backend"]
