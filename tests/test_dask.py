"""The package's parallel work on a real Dask cluster gives the local results exactly."""

import json

import numpy as np
import pytest
from sklearn.model_selection import GridSearchCV, GroupKFold
from sklearn.pipeline import Pipeline

from sklearn_headmotion import (
    MLPHeadRegressor,
    Resampler,
    make_features,
    make_talking_head_corpus,
    mse_scorer,
    synchrony_scorer,
)
from sklearn_headmotion.cli import main
from sklearn_headmotion.features import cached_features
from sklearn_headmotion.utils import dask_backend
from tests.cache_files import entry_files

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def scheduler():
    """A LocalCluster of two worker processes on this machine, for the module."""
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        yield cluster.scheduler_address


@pytest.fixture(scope="module")
def corpus():
    return make_talking_head_corpus(n_utterances=12, n_speakers=3, duration=(3, 4), random_state=1)


def _search(sr):
    """A grid search over the whole pipeline: features are computed inside every fit."""
    pipeline = Pipeline(
        [*make_features(sr=sr).steps, ("model", MLPHeadRegressor(max_iter=30, random_state=0))]
    )
    return GridSearchCV(
        pipeline,
        {"model__hidden_layer_size": [4, 8]},
        scoring={"synchrony": synchrony_scorer, "mse": mse_scorer},
        refit="mse",
        cv=GroupKFold(3),
    )


def test_grid_search_on_the_cluster_matches_the_local_one(scheduler, corpus):
    X = corpus.audio
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    local = _search(corpus.sr).fit(X, y, groups=corpus.speakers)
    with dask_backend(scheduler) as client:
        on_cluster = _search(corpus.sr).fit(X, y, groups=corpus.speakers)
        assert len(client.scheduler_info()["workers"]) == 2
    for key in ("mean_test_mse", "mean_test_synchrony", "split0_test_mse"):
        assert np.array_equal(local.cv_results_[key], on_cluster.cv_results_[key]), key
    assert local.best_params_ == on_cluster.best_params_
    best_local, best_cluster = local.best_estimator_[-1], on_cluster.best_estimator_[-1]
    assert np.array_equal(best_local.coefs_[0], best_cluster.coefs_[0])


def test_cached_features_on_the_cluster_match_the_local_ones(scheduler, corpus, tmp_path):
    features = make_features(sr=corpus.sr)
    local = features.fit_transform(corpus.audio)
    with dask_backend(scheduler):
        cached = cached_features(features, corpus.audio, tmp_path / "cache")
    assert len(cached) == len(local) == len(entry_files(tmp_path / "cache"))
    assert all(np.array_equal(a, b) for a, b in zip(local, cached))


def _scores(folder):
    rows = json.loads((folder / "results.json").read_text())["results"]
    return {row["system"]: {k: v for k, v in row.items() if k != "seconds"} for row in rows}


def test_compare_quick_on_the_cluster_matches_the_local_run(scheduler, tmp_path, capsys):
    assert main(["compare", "--quick", "--out", str(tmp_path / "local")]) == 0
    argv = ["compare", "--quick", "--scheduler", scheduler, "--out", str(tmp_path / "dask")]
    assert main(argv) == 0
    assert "running on the Dask cluster" in capsys.readouterr().err
    assert _scores(tmp_path / "local") == _scores(tmp_path / "dask")


def test_a_cross_validated_comparison_on_the_cluster_matches_the_local_run(scheduler, corpus):
    from sklearn_headmotion.comparison import run_comparison

    kwargs = {"quick": True, "n_resamples": 50, "verbose": 0}
    kwargs["systems"] = ["mlp-paper", "natural", "mean-pose", "random-smooth", "energy-timed"]
    local = run_comparison(corpus, **kwargs)
    with dask_backend(scheduler):
        on_cluster = run_comparison(corpus, **kwargs)
    assert local.settings["evaluation"] == "cross-validation"
    assert len(local.settings["folds"]) == 3  # grouped by the 3 speakers
    figures = [{k: v for k, v in r.items() if k != "seconds"} for r in local.rows]
    assert figures == [{k: v for k, v in r.items() if k != "seconds"} for r in on_cluster.rows]
    assert local.per_utterance == on_cluster.per_utterance


def test_an_address_without_a_scheduler_is_a_clear_error(capsys):
    argv = ["compare", "--quick", "--scheduler", "tcp://127.0.0.1:9", "--out", "unused"]
    argv += ["--scheduler-timeout", "1"]
    assert main(argv) == 1
    assert "tcp://127.0.0.1:9" in capsys.readouterr().err


def test_a_corpus_folder_compared_on_the_cluster_matches_the_local_run(
    scheduler, corpus_dir, tmp_path, capsys
):
    # The workers compute the features into the cache, and read the features, the
    # motion and the predictions from it by their files' names.
    common = ["compare", "--quick", "--split", "--corpus", str(corpus_dir)]
    local = [*common, "--cache", str(tmp_path / "local"), "--out", str(tmp_path / "here")]
    assert main(local) == 0
    on_cluster = [*common, "--cache", str(tmp_path / "shared"), "--out", str(tmp_path / "dask")]
    assert main([*on_cluster, "--scheduler", scheduler]) == 0
    assert "running on the Dask cluster" in capsys.readouterr().err
    assert entry_files(tmp_path / "shared")  # written by the workers
    assert _scores(tmp_path / "here") == _scores(tmp_path / "dask")
