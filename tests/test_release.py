"""What a release holds and how the project presents itself.

These tests read the checkout's (or the unpacked sdist's) README, documentation,
metadata and benchmark results: the README is a front page, measured figures live in
``benchmarks/results/`` and nowhere in prose, the version is decided in one place.
"""

import importlib.util
import json
import re
import sys
from pathlib import Path

import pytest

from sklearn_headmotion import __version__
from sklearn_headmotion.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: The user-facing texts that must hold no dated measurement.
PROSE = [README, ROOT / "docs" / "quickstart.rst", ROOT / "docs" / "user_guide.rst"]
#: A calendar date, as dated measurements carry them.
DATE = re.compile(r"\b20\d\d-[01]\d-[0-3]\d\b")
#: Phrases of measurement reports ("measured on", "median of 3 runs").
REPORT = re.compile(r"\b(measured on|medians? of \d+ runs?|on an (otherwise )?idle)\b", re.I)

tomllib = pytest.importorskip("tomllib")  # Python 3.11 and newer

pytestmark = pytest.mark.skipif(not README.is_file(), reason="not a checkout or an sdist")


def _module(path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[path.stem] = module
    spec.loader.exec_module(module)
    return module


def _every_help():
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    return [parser.format_help(), *(command.format_help() for command in commands.values())]


def test_the_readme_is_a_front_page():
    lines = README.read_text().splitlines()
    assert len(lines) <= 150
    text = "\n".join(lines)
    # What a new user needs, in order: install, the two commands, their own voice.
    order = [text.index(h) for h in ("## Install", "## Two commands", "## Your own voice")]
    assert order == sorted(order)
    assert "headmotion predict natural" in text


@pytest.mark.parametrize("path", PROSE, ids=lambda p: p.name)
def test_no_dated_measurement_in_the_prose(path):
    text = path.read_text()
    assert not DATE.findall(text), f"{path.name}: dates belong in benchmarks/results/"
    assert not REPORT.findall(text), f"{path.name}: measurement reports belong there too"


def test_no_dated_measurement_in_any_help():
    for text in _every_help():
        assert not DATE.findall(text)
        assert not REPORT.findall(text)


def test_the_readme_tables_are_the_results_files():
    tables = _module(ROOT / "benchmarks" / "readme_tables.py")
    text = README.read_text()
    assert tables.updated_readme(text) == text, "run python benchmarks/readme_tables.py"


def test_the_performance_page_shows_every_results_file(tmp_path):
    page = _module(ROOT / "docs" / "performance_page.py")
    record = {
        "benchmark": "bench_example",
        "title": "Speed of an example.",
        "command": "python benchmarks/bench_example.py",
        "quick": False,
        "started": "2026-01-01T00:00:00+00:00",
        "commit": "abc1234",
        "machine": {
            "system": "Linux",
            "python": "3.11",
            "cpu": "a CPU",
            "cores": 2,
            "memory_gib": 8.0,
            "load_average_at_start": [0.5, 0.5, 0.5],
            "libraries": {"numpy": "2.0"},
        },
        "seconds": 12.0,
        "load_average_at_end": [1.0, 1.0, 1.0],
        "targets": [
            {"line": "ratio 0.4 (target <= 0.5) -> met", "met": True},
            {"line": "time *12 s* (target <= 10 s) -> NOT met", "met": False},
        ],
        "output": "ratio 0.4 (target <= 0.5) -> met\n",
        "data": {},
    }
    (tmp_path / "bench_example.json").write_text(json.dumps(record))
    text = page.performance_page(tmp_path, benchmarks=["bench_example", "bench_missing"])
    assert "Speed of an example (``bench_example.py``)" in text
    assert "Targets met: 1 of 2." in text
    assert r"time \*12 s\* (target <= 10 s) -> NOT met" in text  # escaped for reST
    assert "**not met**" in text
    assert "``bench_missing``" in text  # listed as not measured yet
    # The repository's own results files make a page too.
    assert page.performance_page().startswith(".. _performance:")


def test_the_version_is_decided_in_one_place():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert "version" not in project and "version" in project["dynamic"]
    assert not re.search(r"^version:", (ROOT / "CITATION.cff").read_text(), flags=re.M)
    assert __version__ in (ROOT / "CHANGES.rst").read_text()


def test_the_licence_and_metadata():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"].startswith("BSD-3-Clause")
    assert all((ROOT / name).is_file() for name in project["license-files"])
    assert "BSD 3-Clause License" in (ROOT / "LICENSE").read_text()
    assert project["authors"]
    assert not any(c.startswith("License ::") for c in project["classifiers"])  # PEP 639
    assert {"Documentation", "Source", "Issues", "Changelog"} <= set(project["urls"])


def test_the_changelog_has_an_unreleased_section_first():
    text = (ROOT / "CHANGES.rst").read_text()
    headings = re.findall(r"^(.+)\n-+$", text, flags=re.M)
    assert headings[0] == "Unreleased" and any(__version__ in h for h in headings[1:])


def test_benchmark_target_lines_are_verdicts_not_counts():
    bench = _module(ROOT / "benchmarks" / "_bench.py")
    output = "ratio 0.4 (target <= 0.5) -> met\n12 of 19 targets met.\nspeed: NOT met\nmeets"
    assert bench.target_lines(output) == [
        {"line": "ratio 0.4 (target <= 0.5) -> met", "met": True},
        {"line": "speed: NOT met", "met": False},
    ]
