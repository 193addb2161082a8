"""Every public name's docstring passes numpydoc's validation, as scikit-learn's do.

As ``sklearn/tests/test_docstrings.py``: every class and function listed in an
``__all__`` of the package, and every public method a class defines, is checked with
:func:`numpydoc.validate.validate`, ignoring the codes scikit-learn ignores (``RT02``,
``GL01``, ``GL02``; a method's missing examples, extended summary or See Also) and, for
every name, the extended summary (``ES01``) and See Also (``SA01``), which are optional
here. So parameters are documented in their order with types and descriptions, returns
are named and described, summaries are one line in the imperative, and sections come in
numpydoc's order; the examples themselves run as doctests.

numpydoc comes with the ``docs`` extra; CI runs this module beside the documentation
build (with ``HEADMOTION_REQUIRE_NUMPYDOC=1``, so that it cannot skip there), and
``python -m tests.test_docstrings`` prints the count of errors.
"""

import importlib
import inspect
import os

import pytest

from tests.test_public_functions import PUBLIC_MODULES as VALIDATED_MODULES

if os.environ.get("HEADMOTION_REQUIRE_NUMPYDOC"):
    import numpydoc.validate as numpydoc_validation
else:
    numpydoc_validation = pytest.importorskip(
        "numpydoc.validate", reason="needs numpydoc (the [docs] extra)"
    )

#: The modules whose functions validate their parameters, the command line's and the
#: developers' estimator checks.
PUBLIC_MODULES = [
    *VALIDATED_MODULES,
    "sklearn_headmotion.cli",
    "sklearn_headmotion.exceptions",
    "sklearn_headmotion.utils.estimator_checks",
]

#: Codes ignored everywhere: scikit-learn's three, and two sections optional here.
IGNORED = {"RT02", "GL01", "GL02", "ES01", "SA01"}
#: Codes ignored for methods only (scikit-learn's rule).
IGNORED_FOR_METHODS = {"EX01"}


def public_names():
    """Import path -> whether it is a method, for every public class, function, method."""
    found = {}
    for module_name in PUBLIC_MODULES:
        module = importlib.import_module(module_name)
        for name in getattr(module, "__all__", []):
            obj = getattr(module, name)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue  # constants and registries are documented where they are listed
            if not obj.__module__.startswith("sklearn_headmotion"):
                continue
            home = f"{obj.__module__}.{obj.__qualname__}"
            if home in found:
                continue
            found[home] = (f"{module_name}.{name}", False)
            if inspect.isclass(obj):
                for method, value in vars(obj).items():
                    if method.startswith("_") or not (
                        callable(value) or isinstance(value, property)
                    ):
                        continue
                    found[f"{home}.{method}"] = (f"{module_name}.{name}.{method}", True)
    return sorted(found.values())


def docstring_errors(import_path, is_method):
    """numpydoc's errors for one name, less the ignored codes."""
    result = numpydoc_validation.validate(import_path)
    ignored = IGNORED | (IGNORED_FOR_METHODS if is_method else set())
    return [(code, message) for code, message in result["errors"] if code not in ignored]


NAMES = public_names()


def test_the_walk_finds_classes_functions_and_methods():
    paths = {path for path, _ in NAMES}
    assert "sklearn_headmotion.load_corpus" in paths
    assert "sklearn_headmotion.TrajectoryHMMRegressor.predict" in paths
    assert "sklearn_headmotion.show_versions" in paths
    assert len(NAMES) > 100


@pytest.mark.parametrize("import_path, is_method", NAMES, ids=[path for path, _ in NAMES])
def test_docstring(import_path, is_method):
    errors = docstring_errors(import_path, is_method)
    assert not errors, "\n".join(f"{import_path}: {code} {message}" for code, message in errors)


if __name__ == "__main__":
    count = sum(len(docstring_errors(path, method)) for path, method in NAMES)
    verdict = "met" if count == 0 else "NOT met"
    print(f"numpydoc validation: {count} errors over {len(NAMES)} public names: {verdict}")
    raise SystemExit(0 if count == 0 else 1)
