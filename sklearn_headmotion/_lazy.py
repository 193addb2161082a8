"""Packages whose public names are imported when first used (PEP 562).

The package's ``__init__`` modules re-export names from private modules. Importing them
all at once pulls in scikit-learn, SciPy and librosa (about two seconds), which every
``headmotion`` command would pay before argparse even runs, ``--help`` included. With
:func:`attach`, ``from sklearn_headmotion import make_system`` imports only what
``make_system`` needs, when it is asked for.
"""

import importlib
import sys

__all__ = ["attach"]


def attach(package, exports, submodules=()):
    """Give a package lazy public names.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    exports : dict of str to list of str
        Module, relative to the package (``"._audio"``), -> the names it exports.
    submodules : sequence of str, default=()
        Subpackages reachable as attributes (``sklearn_headmotion.metrics``) without an
        import statement of their own.

    Returns
    -------
    __getattr__ : callable
        The package's module-level ``__getattr__``.
    __dir__ : callable
        The package's module-level ``__dir__``.
    __all__ : list of str
        Every exported name, sorted.
    """
    home = {name: module for module, names in exports.items() for name in names}
    public = sorted(home)

    def __getattr__(name):
        if name in home:
            value = getattr(importlib.import_module(home[name], package), name)
        elif name in submodules:
            value = importlib.import_module(f".{name}", package)
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        # Later look-ups find the name directly, without this function.
        setattr(sys.modules[package], name, value)
        return value

    def __dir__():
        return sorted({*public, *submodules, *vars(sys.modules[package])})

    return __getattr__, __dir__, public
