"""The comparison's systems side by side: the same figures for any n_jobs, clear failures."""

import os
import signal

import numpy as np
import pytest
from joblib import parallel_config

from sklearn_headmotion import RandomHeadRegressor, make_talking_head_corpus
from sklearn_headmotion.cli import main
from sklearn_headmotion.comparison import COMPARED_SYSTEMS, _run, _systems, run_comparison
from sklearn_headmotion.systems import GLOBAL_VARIANCE_TWINS
from sklearn_headmotion.utils import WorkerDiedError


@pytest.fixture(scope="module")
def small_corpus():
    return make_talking_head_corpus(n_utterances=10, duration=(3.0, 4.0), random_state=3)


def _figures(result):
    """Every figure of every row, without the wall times."""
    return [{k: v for k, v in row.items() if k != "seconds"} for row in result.rows]


def test_the_figures_do_not_depend_on_n_jobs(small_corpus):
    kwargs = {"quick": True, "n_resamples": 50, "verbose": 0}
    one = run_comparison(small_corpus, n_jobs=1, **kwargs)
    two = run_comparison(small_corpus, n_jobs=2, **kwargs)
    assert _figures(one) == _figures(two)
    assert list(one.predictions) == list(two.predictions)
    for name in one.predictions:
        for a, b in zip(one.predictions[name], two.predictions[name]):
            np.testing.assert_array_equal(a, b, err_msg=name)
    assert one.notes == two.notes and one.settings["mlp"] == two.settings["mlp"]


def test_the_longest_systems_are_scheduled_first():
    assert sorted(_systems.LONGEST_FIRST) == sorted(COMPARED_SYSTEMS)
    assert _systems.LONGEST_FIRST[0] == "mlp-context"


class _DiesInFit(RandomHeadRegressor):
    """A baseline whose fit kills the process fitting it, as the OOM killer would."""

    def fit(self, X, y):
        os.kill(os.getpid(), signal.SIGKILL)


def _with_a_dying_system(monkeypatch, dying):
    build = _systems.make_system

    def make_system(name, **kwargs):
        return _DiesInFit() if name == dying else build(name, **kwargs)

    monkeypatch.setattr(_systems, "make_system", make_system)


def test_a_worker_that_dies_is_an_error_naming_its_system(small_corpus, monkeypatch):
    _with_a_dying_system(monkeypatch, "mlp-paper")
    with pytest.raises(WorkerDiedError, match="fitting (.* or )?mlp-paper( or .*)? died"):
        run_comparison(small_corpus, quick=True, n_resamples=20, n_jobs=2, verbose=0)


def test_the_command_reports_a_dead_worker_and_writes_no_report(
    small_corpus, monkeypatch, tmp_path, capsys
):
    _with_a_dying_system(monkeypatch, "mean-pose")
    monkeypatch.setattr(_run, "make_talking_head_corpus", lambda **kwargs: small_corpus)
    out = tmp_path / "report"
    assert main(["compare", "--quick", "--n-jobs", "2", "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "mean-pose" in err and "died" in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize("n_jobs", ["0", "two"])
def test_a_count_of_jobs_that_is_not_one_is_refused_before_any_work(n_jobs, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["compare", "--quick", "--n-jobs", n_jobs, "--out", str(tmp_path / "r")])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "--n-jobs" in err and n_jobs in err
    assert not (tmp_path / "r").exists()


def test_run_comparison_refuses_zero_jobs_and_counts_negative_ones_from_the_cores(
    small_corpus,
):
    with pytest.raises(ValueError, match="'n_jobs' parameter .* Got 0 instead"):
        run_comparison(small_corpus, quick=True, n_jobs=0, verbose=0)
    references = ["mean-pose", "random-smooth", "energy-timed"]
    kwargs = {"systems": references, "n_resamples": 20, "verbose": 0}
    one = run_comparison(small_corpus, n_jobs=1, **kwargs)
    for n_jobs in (-2, -5):  # joblib's: all cores but one; fewer than none is one
        assert _figures(run_comparison(small_corpus, n_jobs=n_jobs, **kwargs)) == _figures(one)


def test_more_jobs_than_tasks_use_one_worker_per_task(small_corpus, monkeypatch):
    seen = []
    run_parallel = _systems.run_parallel

    def recording(tasks, *, n_jobs=None, **kwargs):
        seen.append(n_jobs)
        return run_parallel(tasks, n_jobs=1, **kwargs)

    monkeypatch.setattr(_systems, "run_parallel", recording)
    with parallel_config(backend="threading"):  # 64 workers of the features: threads
        run_comparison(
            small_corpus, evaluation="split", quick=True, n_resamples=20, n_jobs=64, verbose=0
        )
    # One fold: a task per system, but a global-variance variant is its twin's task.
    assert seen[0] == len(COMPARED_SYSTEMS) - len(GLOBAL_VARIANCE_TWINS)


@pytest.mark.slow
def test_compare_quick_gives_the_same_figures_with_one_and_two_jobs():
    kwargs = {"quick": True, "n_resamples": 200, "verbose": 0}
    one, two = (run_comparison(n_jobs=n_jobs, **kwargs) for n_jobs in (1, 2))
    assert len(one.rows) == 22 and _figures(one) == _figures(two)
