"""The contributing page's map of the package: which module owns which concept.

Built when the documentation builds, from each module's docstring (its first
paragraph), so that the map follows the code: a new module appears with the summary
its docstring gives, and a module without one is an error.
"""

import ast
from pathlib import Path

__all__ = ["module_map", "write_module_map"]

HERE = Path(__file__).resolve().parent
PACKAGE = HERE.parent / "sklearn_headmotion"
#: The subpackages in the order a reader meets them, after the package's own modules.
ORDER = (
    "",
    "features",
    "models",
    "metrics",
    "datasets",
    "systems",
    "comparison",
    "streaming",
    "visualization",
    "utils",
    "cli",
)


def _summary(path):
    docstring = ast.get_docstring(ast.parse(path.read_text()))
    if not docstring:
        raise ValueError(f"{path}: a module without a docstring has no place in the map")
    return " ".join(docstring.split("\n\n")[0].split())


def module_map(package=PACKAGE):
    """The map's reStructuredText: one line per module, grouped by subpackage."""
    groups = {}
    for path in sorted(Path(package).rglob("*.py")):
        if path.name in ("__init__.py", "__main__.py"):
            continue
        relative = path.relative_to(package)
        group = relative.parts[0] if len(relative.parts) > 1 else ""
        groups.setdefault(group, []).append((relative.as_posix(), _summary(path)))
    lines = []
    for group in [g for g in ORDER if g in groups] + sorted(set(groups) - set(ORDER)):
        title = f"``{group}/``" if group else "The package's own modules"
        lines += [title, "~" * len(title), ""]
        lines += [f"- ``{name}``: {summary}" for name, summary in groups[group]] + [""]
    return "\n".join(lines)


def write_module_map(target=HERE / "module_map.rst"):
    """Write the map beside this file, for the contributing page to include."""
    Path(target).write_text(module_map())
