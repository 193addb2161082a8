"""Sequence pipelines inside scikit-learn's model selection tools."""

import numpy as np
from sklearn.base import clone
from sklearn.model_selection import GridSearchCV, GroupKFold, cross_validate
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from sklearn_headmotion import DeltaStacker, FrameWise, cca_scorer, mse_scorer
from tests.toy_estimators import FrameRidgeRegressor


def _speaker_corpus(n_speakers=4, per_speaker=5, seed=0):
    """Ragged sequences whose targets depend on the inputs' dynamics, one style per speaker."""
    rng = np.random.default_rng(seed)
    X, y, groups = [], [], []
    for speaker in range(n_speakers):
        gain = 1.0 + 0.2 * speaker
        for _ in range(per_speaker):
            n = int(rng.integers(40, 120))
            x = np.cumsum(rng.normal(size=(n, 2)), axis=0) * gain + 10 * speaker
            velocity = np.gradient(x, axis=0)
            target = np.column_stack(
                [velocity[:, 0], velocity[:, 1], velocity[:, 0] - velocity[:, 1]]
            )
            X.append(x)
            y.append(target + 0.2 * rng.normal(size=target.shape))
            groups.append(speaker)
    return X, y, np.array(groups)


def test_grid_search_over_a_sequence_pipeline_with_group_kfold():
    X, y, groups = _speaker_corpus()
    pipe = make_pipeline(FrameWise(StandardScaler()), DeltaStacker(), FrameRidgeRegressor())
    search = GridSearchCV(
        pipe,
        {
            "deltastacker__order": [0, 1],
            "framewise__estimator__with_std": [True, False],
            "frameridgeregressor__alpha": [0.1, 10.0],
        },
        scoring={"cca": cca_scorer, "mse": mse_scorer},
        refit="cca",
        cv=GroupKFold(n_splits=4),
        error_score="raise",
    )
    search.fit(X, y, groups=groups)
    results = search.cv_results_
    assert len(results["params"]) == 8
    assert np.all(np.isfinite(results["mean_test_cca"]))
    assert np.all(results["mean_test_mse"] <= 0)
    # The targets are velocities: the delta features must win.
    assert search.best_params_["deltastacker__order"] == 1
    pred = search.predict(X[:3])
    assert [p.shape for p in pred] == [(len(x), 3) for x in X[:3]]
    with_deltas = results["mean_test_cca"][np.array(results["param_deltastacker__order"]) == 1]
    without = results["mean_test_cca"][np.array(results["param_deltastacker__order"]) == 0]
    assert with_deltas.min() > without.max()
    mse_with = results["mean_test_mse"][np.array(results["param_deltastacker__order"]) == 1]
    mse_without = results["mean_test_mse"][np.array(results["param_deltastacker__order"]) == 0]
    assert mse_with.min() > mse_without.max()


def test_cross_validate_splits_utterances_not_frames():
    X, y, groups = _speaker_corpus()
    pipe = make_pipeline(DeltaStacker(order=1), FrameRidgeRegressor())
    scores = cross_validate(
        clone(pipe),
        X,
        y,
        groups=groups,
        cv=GroupKFold(4),
        scoring={"cca": cca_scorer},
        return_indices=True,
    )
    for test in scores["indices"]["test"]:
        assert len(set(groups[test])) == 1 and len(test) == 5
    assert scores["test_cca"].shape == (4,)


def test_pipeline_score_is_pooled_r2():
    X, y, _ = _speaker_corpus()
    pipe = make_pipeline(DeltaStacker(order=1), FrameRidgeRegressor()).fit(X, y)
    assert 0.5 < pipe.score(X, y) <= 1.0


def test_the_named_systems_read_the_log_energy_where_make_features_puts_it():
    from sklearn_headmotion import make_features, make_system
    from sklearn_headmotion.models._loudness import PAPER_ENERGY_COLUMN

    names = list(make_features().steps[0][1].get_feature_names_out())
    assert names.index("log_energy") == PAPER_ENERGY_COLUMN
    for name in ("natural", "energy-timed"):
        assert make_system(name).energy_column == PAPER_ENERGY_COLUMN
