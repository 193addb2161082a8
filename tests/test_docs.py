"""The user documentation: no measured figure copied by hand, no development-tree path.

Tables of measured figures go stale when they are copied into a page by hand: in the
documentation they come from the benchmarks' results files (the Performance page, the
model card's evaluation, the worked run of truth-free scoring, all written when the
documentation builds) or from the examples executed by the build; in the README from
``benchmarks/readme_tables.py``, between its markers. And a user page names no path of
the project's development tree (its shared data lives beside the checkout only).
"""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
pytestmark = pytest.mark.skipif(
    not (DOCS / "index.rst").is_file(), reason="the documentation's sources are in a checkout"
)

#: A decimal figure: 0.21, +0.316, -1.5.
DECIMAL = re.compile(r"(?<![\w.])[-+]?\d+\.\d+")
#: The README's tables that benchmarks/readme_tables.py writes.
GENERATED_README = re.compile(
    r"<!-- [^>]*written by benchmarks/readme_tables.py -->.*?<!-- end of [^>]* -->", re.S
)


def tables(text):
    """(line number, lines) of every table: RST simple, grid and directive tables,
    Markdown pipe tables."""
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if re.fullmatch(r"\s*=+( +=+)+\s*", line) or re.fullmatch(r"\s*\+[-=+]+\+\s*", line):
            end = i + 1
            while end < len(lines) and lines[end].strip():
                end += 1
        elif re.match(r"\s*\.\. (list-table|csv-table|table)::", line):
            end = i + 1
            while end < len(lines) and (not lines[end].strip() or lines[end][:1] in " \t"):
                end += 1
        elif line.lstrip().startswith("|") and line.rstrip().endswith("|"):
            end = i
            while end < len(lines) and lines[end].lstrip().startswith("|"):
                end += 1
        else:
            i += 1
            continue
        yield i + 1, lines[i:end]
        i = end


#: Pages the documentation build writes (from the benchmarks' results, the modules'
#: docstrings, the gallery's run): generated, so their figures are not typed in.
GENERATED = {"performance.rst", "module_map.rst", "sg_execution_times.rst"}


def user_pages():
    pages = [p for p in sorted(DOCS.glob("*.rst")) if p.name not in GENERATED]
    return [*pages, ROOT / "README.md", *sorted(ROOT.glob("examples/**/*"))]


def test_the_table_finder_sees_each_kind():
    text = "a\n\n==  ==\nx   1.5\n==  ==\n\n.. list-table::\n\n   * - 0.25\n\n| a | 0.3 |\n"
    found = [n for n, _ in tables(text)]
    assert found == [3, 7, 11]


def test_no_table_of_measured_figures_is_copied_by_hand():
    copied = []
    for page in user_pages():
        if page.suffix not in (".rst", ".md") or not page.is_file():
            continue
        text = page.read_text()
        if page.name == "README.md":
            text = GENERATED_README.sub("", text)
        for number, lines in tables(text):
            figures = [f for line in lines for f in DECIMAL.findall(line)]
            if figures:
                copied.append(f"{page.relative_to(ROOT)}:{number}: {figures[:4]}")
    assert not copied, "tables of figures typed into the pages (generate them):\n" + "\n".join(
        copied
    )


def test_no_user_page_names_the_development_tree():
    named = [
        f"{page.relative_to(ROOT)}:{number}"
        for page in user_pages()
        if page.is_file() and page.suffix in (".rst", ".md", ".py", ".txt")
        for number, line in enumerate(page.read_text().splitlines(), 1)
        if "../shared" in line or "shared/data" in line
    ]
    assert not named, f"pages that name the development tree's data: {named}"


def test_the_contributing_pages_map_lists_every_module():
    import importlib.util

    spec = importlib.util.spec_from_file_location("module_map", DOCS / "module_map.py")
    module_map = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module_map)
    text = module_map.module_map()
    package = ROOT / "sklearn_headmotion"
    for path in package.rglob("*.py"):
        if path.name not in ("__init__.py", "__main__.py"):
            assert f"``{path.relative_to(package).as_posix()}``: " in text, path
    assert "module_map.rst" in (DOCS / "contributing.rst").read_text()
