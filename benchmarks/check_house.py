"""The package's house rules, measured: one concept per module, the command line thin.

Prints, each with met / not met:

- the largest module (at most 700 lines) and the largest under ``cli/`` (at most 300),
  the longest function under ``cli/`` (at most 80 lines), import cycles (none);
- repeated places as the ``duplicates`` tool counts them (at most 30 pairs in the
  tree; no pair of identical lines inside the package outside the name lists of
  ``__init__.py`` files), where that tool is installed;
- behaviour kept: ``compare --quick``, the default ``compare`` and ``score`` with and
  without a truth against the results stored from the code before the package's
  reorganisation (``tests/data/behaviour_kept``; largest relative difference at most
  1e-9 with the releases they were stored with), and ``score_systems`` in Python
  against the command's results.json.

Run: ``python benchmarks/check_house.py`` (about three minutes; ``--quick``: the
score cases only).
"""

import ast
import json
import math
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from _bench import benchmark_parser, quick_note, verdict

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tests.behaviour_kept import CASES, differences, make_data, run_case  # noqa: E402
from tests.test_behaviour_kept import stored_results  # noqa: E402
from tests.test_package import PACKAGE, _cycles, _imported_modules, _module_name  # noqa: E402

MAX_MODULE_LINES = 700
MAX_CLI_MODULE_LINES = 300
MAX_CLI_FUNCTION_LINES = 80
MAX_REPEATED_PAIRS = 30
MAX_RELATIVE_DIFFERENCE = 1e-9


def _lines(path):
    return len(path.read_text().splitlines())


def modules():
    """Module sizes, the command line's functions and the import cycles."""
    paths = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    largest = max(paths, key=lambda n: _lines(paths[n]))
    cli = [n for n in paths if ".cli." in n or n.endswith(".cli")]
    largest_cli = max(cli, key=lambda n: _lines(paths[n]))
    print(
        f"largest module: {largest} ({_lines(paths[largest])} lines; at most "
        f"{MAX_MODULE_LINES}): {verdict(_lines(paths[largest]) <= MAX_MODULE_LINES)}"
    )
    print(
        f"largest module under cli/: {largest_cli} ({_lines(paths[largest_cli])} lines; at "
        f"most {MAX_CLI_MODULE_LINES}): "
        f"{verdict(_lines(paths[largest_cli]) <= MAX_CLI_MODULE_LINES)}"
    )
    functions = [
        (node.end_lineno - node.lineno + 1, f"{name}.{node.name}")
        for name in cli
        for node in ast.walk(ast.parse(paths[name].read_text()))
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
    ]
    length, where = max(functions)
    print(
        f"longest function under cli/: {where} ({length} lines; at most "
        f"{MAX_CLI_FUNCTION_LINES}): {verdict(length <= MAX_CLI_FUNCTION_LINES)}"
    )
    graph = {name: _imported_modules(path, paths) for name, path in paths.items()}
    cycles = _cycles(graph)
    print(f"import cycles: {len(cycles)} {cycles[:3]}: {verdict(not cycles)}")


def repeated_places():
    """The duplicates tool's count of repeated places, where it is installed."""
    tool = shutil.which("duplicates")
    if tool is None:
        print("repeated places: not measured (the duplicates tool is not installed)")
        return
    run = subprocess.run(
        [tool, "--most", "200", "--seconds", "300"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    first = run.stdout.splitlines()[0]
    pairs = int(re.match(r"(\d+) pairs", first).group(1)) if "pairs" in first else 0
    identical = [
        line
        for line in run.stdout.splitlines()
        if re.match(r"D\d+ sklearn_headmotion/\S+ ~ sklearn_headmotion/", line)
        and " shape" not in line
        and "__init__.py" not in line
    ]
    print(
        f"repeated places: {pairs} pairs (at most {MAX_REPEATED_PAIRS}): "
        f"{verdict(pairs <= MAX_REPEATED_PAIRS)}"
    )
    print(
        f"identical pairs in the package, name lists of __init__.py aside: "
        f"{len(identical)}: {verdict(not identical)}"
    )
    for line in identical:
        print(f"  {line}")


def _largest_difference(stored, new):
    """The largest relative difference of two parsed results.json, and where; inf where
    a name, a label or a structure differs."""
    largest = (0.0, "-")
    for where, a, b in differences(stored, new, 0.0):
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (a, b))
        relative = abs(a - b) / max(1.0, abs(a)) if numbers else math.inf
        largest = max(largest, (relative, where))
    return largest


def behaviour(quick):
    """Each case's largest relative difference from its stored results."""
    folder, tolerance = stored_results()
    if tolerance > MAX_RELATIVE_DIFFERENCE:
        print(
            f"(the numeric libraries are not the releases the results were stored with: "
            f"{tolerance:g} relative is the bar here, not {MAX_RELATIVE_DIFFERENCE:g})"
        )
    cases = [c for c in CASES if c.startswith("score")] if quick else list(CASES)
    with tempfile.TemporaryDirectory() as root:
        root = Path(root)
        make_data(root)
        results = {}
        for case in cases:
            results[case] = run_case(case, root)
            stored = json.loads((folder / f"{case}.json").read_text())
            difference, where = _largest_difference(stored, results[case])
            print(
                f"{case}: largest relative difference {difference:.1e} (at {where}; at most "
                f"{tolerance:g}): {verdict(difference <= tolerance)}"
            )
        _python_against_command(root, results["score_truth_free"])


def _python_against_command(root, command_results):
    """``score_systems`` in Python gives the figures of ``headmotion score``'s results.json."""
    from sklearn_headmotion.comparison import score_systems
    from sklearn_headmotion.comparison._tables import truth_free_json

    systems = {"reversed": root / "reversed", "halved": root / "halved"}
    python = json.loads(truth_free_json(score_systems(systems, builtin=True, verbose=0)))
    difference, where = _largest_difference(python, command_results)
    print(
        f"score_systems in Python against the command's results.json: largest relative "
        f"difference {difference:.1e} (at {where}): {verdict(difference == 0.0)}"
    )


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    modules()
    repeated_places()
    behaviour(args.quick)


if __name__ == "__main__":
    main()
