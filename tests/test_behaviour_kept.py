"""The commands give the figures of the code before the package's reorganisation.

Each case runs a command and compares its results.json with the one stored from that
code (see :mod:`tests.behaviour_kept`): every name and label equal, every number within
1e-9 relative where the numeric libraries are the releases the results were stored
with (``versions.json`` of ``tests/data/behaviour_kept`` and of its subfolders: the
oldest supported releases in ``oldest/``), within 1e-5 with other releases, whose
rounding moves the last digits of a long training; timings, dates and paths aside.
"""

import json

import numpy as np
import pytest

from tests.behaviour_kept import STORED, differences, library_versions, make_data, run_case

#: Largest relative difference from a figure stored with the installed releases.
RTOL = 1e-9
#: Largest relative difference from a figure stored with other releases.
OTHER_RELEASES_RTOL = 1e-5


def stored_results():
    """The results stored with the installed releases (else the main ones), and the tolerance."""
    installed = library_versions()
    for versions in sorted(STORED.glob("**/versions.json")):
        if json.loads(versions.read_text()) == installed:
            return versions.parent, RTOL
    return STORED, OTHER_RELEASES_RTOL


@pytest.fixture(scope="module")
def kept_data(tmp_path_factory):
    root = tmp_path_factory.mktemp("behaviour_kept")
    make_data(root)
    return root


def assert_as_stored(case, results):
    folder, rtol = stored_results()
    stored = json.loads((folder / f"{case}.json").read_text())
    found = differences(stored, results, rtol)
    if found:
        made_with = json.loads((folder / "versions.json").read_text())
        shown = "\n".join(f"  {where}: stored {a!r}, now {b!r}" for where, a, b in found[:10])
        pytest.fail(
            f"{case}: {len(found)} figure(s) differ from the stored results by more than "
            f"{rtol} relative:\n{shown}\n(stored with {made_with}; installed "
            f"{library_versions()})"
        )


@pytest.mark.extra("plot")
def test_compare_quick_on_a_corpus_folder(kept_data, capsys):
    results = run_case("compare_quick", kept_data)
    table = capsys.readouterr().out
    assert "| graf4 (true labels) |" in table and "| mean pose |" in table
    assert "paper MSE" not in table  # the paper's column: only for its corpus
    out = kept_data / "out" / "compare_quick"
    for name in ("report.md", "results.csv", "results.json", "pitch_curves.png", "scores.png"):
        assert (out / name).stat().st_size > 0
    systems = [row["system"] for row in results["results"]]
    assert len(systems) == 22 and systems[:2] == ["hmm-graf4", "hmm-graf4:true-labels"]
    assert results["results"][1]["label"] == "graf4 (true labels)"
    assert results["settings"]["n_test"] == 10 and results["settings"]["corpus"] == "folder"
    assert results["settings"]["evaluation"] == "cross-validation"  # every utterance scored
    assert all(np.isfinite(row["mse_deg2"]) for row in results["results"])
    assert_as_stored("compare_quick", results)


@pytest.mark.parametrize("case", ["score_truth", "score_truth_free"])
def test_score_gives_the_stored_figures(kept_data, case):
    assert_as_stored(case, run_case(case, kept_data))


@pytest.mark.slow
def test_default_compare_gives_the_stored_figures(kept_data):
    assert_as_stored("compare_default", run_case("compare_default", kept_data))


def test_a_changed_figure_is_found():
    stored = {"results": [{"system": "a", "mse": 1.0, "notes": ["x"]}], "timings": {"s": 1}}
    moved = {"results": [{"system": "a", "mse": 1.0 + 1e-8, "notes": ["x"]}], "timings": {}}
    assert differences(stored, moved, RTOL) == [("results.results[0].mse", 1.0, 1.0 + 1e-8)]
    assert differences(stored, json.loads(json.dumps(stored)), RTOL) == []
    renamed = {"results": [{"system": "b", "mse": 1.0, "notes": ["x"]}], "timings": {}}
    assert differences(stored, renamed, RTOL) == [("results.results[0].system", "a", "b")]
