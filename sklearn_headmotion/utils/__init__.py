"""Utilities: the Dask backend, versions for bug reports, and estimator checks for
developers of sequence estimators."""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._dask": [
            "dask_backend",
        ],
        "._parallel": [
            "WorkerDiedError",
        ],
        "._show_versions": [
            "show_versions",
            "versions_text",
        ],
    },
)
