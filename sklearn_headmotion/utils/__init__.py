"""Utilities: the Dask backend, and estimator checks for developers of sequence estimators."""

from ._dask import dask_backend

__all__ = ["dask_backend"]
