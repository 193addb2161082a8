"""The package as a whole: optimized imports, one door to scikit-learn's private API."""

import ast
import subprocess
import sys
from pathlib import Path

import sklearn_headmotion

PACKAGE = Path(sklearn_headmotion.__file__).parent


def test_imports_and_builds_under_python_OO():
    # -OO strips docstrings: shared docstring pieces must not assume they exist.
    code = (
        "import sklearn_headmotion as s; s.make_system('natural'); "
        "assert s.MLPHeadRegressor.__doc__ is None; print('ok')"
    )
    done = subprocess.run([sys.executable, "-OO", "-c", code], capture_output=True, text=True)
    assert done.returncode == 0 and "ok" in done.stdout, done.stderr


def test_shared_docstring_pieces_are_filled_in():
    for estimator in (
        sklearn_headmotion.MLPHeadRegressor,
        sklearn_headmotion.TrajectoryHMMRegressor,
    ):
        assert "global_variance :" in estimator.__doc__
        assert "{global_variance_doc}" not in estimator.__doc__


def _private_sklearn_imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.split(".")[0] != "sklearn":
                continue
            private_module = any(p.startswith("_") for p in node.module.split("."))
            names = [a.name for a in node.names if private_module or a.name.startswith("_")]
            if names:
                yield node.lineno, node.module, names


def test_only_compat_imports_sklearn_private_names():
    found = {
        f"{path.relative_to(PACKAGE)}:{line}": (module, names)
        for path in PACKAGE.rglob("*.py")
        if path.name != "_compat.py"
        for line, module, names in _private_sklearn_imports(path)
    }
    assert not found, f"import these through sklearn_headmotion._compat: {found}"
    assert list(_private_sklearn_imports(PACKAGE / "_compat.py"))
