"""The versions of the package, Python, the platform and the libraries, for bug reports.

As :func:`sklearn.show_versions`: what a maintainer needs to reproduce a report. Versions
come from the installed distributions' metadata, so nothing heavy is imported (the face
tracker, Dask); the BLAS that NumPy and SciPy run on comes from threadpoolctl.
"""

import importlib.metadata
import platform
import sys

from .._compat import validate_params
from .._version import __version__

__all__ = ["show_versions"]

#: The runtime dependencies (distribution names), in pyproject.toml's order.
DEPENDENCIES = (
    "numpy",
    "scipy",
    "scikit-learn",
    "hmmlearn",
    "librosa",
    "joblib",
    "soundfile",
    "soxr",
    "threadpoolctl",
    "numba",
)

#: Each extra of pyproject.toml and the distributions it brings.
EXTRAS = {
    "plot": ("matplotlib",),
    "secure": ("skops",),
    "render": ("av", "pillow"),
    "video": ("mediapipe",),
    "cluster": ("dask", "distributed"),
    "avatar": ("python-osc",),
    "microphone": ("sounddevice",),
}


def _installed_version(distribution):
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


def _blas_lines():
    import numpy  # noqa: F401  (loads its BLAS, which threadpoolctl then finds)
    import scipy.linalg  # noqa: F401
    from threadpoolctl import threadpool_info

    lines = []
    for pool in threadpool_info():
        if pool.get("user_api") != "blas":
            continue
        library = f"{pool.get('internal_api')} {pool.get('version')}"
        lines.append(
            f"{library}, {pool.get('num_threads')} threads, "
            f"{pool.get('architecture') or 'architecture unknown'}: {pool.get('filepath')}"
        )
    return lines or ["none found"]


@validate_params({}, prefer_skip_nested_validation=True)
def versions_text():
    """The report that :func:`show_versions` prints, as one string.

    Returns
    -------
    str
        Sections "System", "Python dependencies", "Extras" and "BLAS", one
        ``name: value`` line each; an extra that is missing says "not installed".

    Examples
    --------
    >>> from sklearn_headmotion.utils import versions_text
    >>> "scikit-learn:" in versions_text()
    True
    """
    sections = {
        "System": {
            "sklearn-headmotion": __version__,
            "python": sys.version.replace("\n", " "),
            "executable": sys.executable,
            "machine": platform.platform(),
        },
        "Python dependencies": {
            name: _installed_version(name) or "not installed" for name in DEPENDENCIES
        },
        "Extras": {
            f"{name} [{extra}]": _installed_version(name) or "not installed"
            for extra, names in EXTRAS.items()
            for name in names
        },
    }
    lines = []
    for title, values in sections.items():
        lines += [f"{title}:", *(f"  {key}: {value}" for key, value in values.items()), ""]
    lines += ["BLAS:", *(f"  {line}" for line in _blas_lines())]
    return "\n".join(lines)


@validate_params({}, prefer_skip_nested_validation=True)
def show_versions():
    """Print the versions of the package, Python, the platform and the libraries.

    Paste its output into a bug report: the package's version, Python's, the operating
    system, every runtime dependency, each extra (installed or not) and the BLAS that
    NumPy and SciPy use. ``headmotion --version`` prints the same.

    Examples
    --------
    >>> import sklearn_headmotion
    >>> sklearn_headmotion.show_versions()  # doctest: +ELLIPSIS
    System:
      sklearn-headmotion: ...
    """
    print(versions_text())
