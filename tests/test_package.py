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


PACKAGE = Path(sklearn_headmotion.__file__).resolve().parent
#: The longest a module of the package may be.
MAX_MODULE_LINES = 700


def _module_name(path):
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported_modules(path, modules):
    """The package's modules that ``path`` imports, at any depth (inside functions too)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:  # a submodule imported by name, or the module itself
                found.add(
                    f"{target}.{alias.name}" if f"{target}.{alias.name}" in modules else target
                )
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
    return {m for m in found if m in modules and m != name}


def _cycles(graph):
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while not component or component[-1] != v:
                component.append(stack.pop())
                on_stack.discard(component[-1])
            if len(component) > 1:
                cycles.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    return cycles


def test_no_import_circles_and_no_module_over_700_lines():
    paths = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph = {name: _imported_modules(path, paths) for name, path in paths.items()}
    assert graph["sklearn_headmotion.comparison._run"]  # the walk sees imports
    assert _cycles(graph) == []
    assert _cycles({"a": {"b"}, "b": {"a"}, "c": set()}) == [["a", "b"]]
    long = {n: len(p.read_text().splitlines()) for n, p in paths.items()}
    assert {n: k for n, k in long.items() if k > MAX_MODULE_LINES} == {}
