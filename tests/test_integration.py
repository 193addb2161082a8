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


def test_natural_from_fitted_mlp_context_equals_its_own_fit():
    from sklearn_headmotion import Resampler, make_features, make_system, make_talking_head_corpus
    from sklearn_headmotion.systems._registry import variant_of_fitted

    corpus = make_talking_head_corpus(n_utterances=8, duration=(4, 5), random_state=2)
    X = make_features(include_voicing=True).fit_transform(corpus.audio)
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    # The 42 features are the 45 less the voicing column and its deltas.
    plain = make_features().fit_transform(corpus.audio)
    np.testing.assert_array_equal(np.delete(X[0], [14, 29, 44], axis=1), plain[0])
    base = make_system("mlp-context", random_state=0, quick=True).fit(plain, y)
    assert variant_of_fitted("natural", {}) is None
    derived = variant_of_fitted("natural", {"mlp-context": base})
    own = make_system("natural", random_state=0, quick=True).fit(plain, y)
    for a, b in zip(derived.predict(plain[:2]), own.predict(plain[:2])):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10)
    # The sibling itself is untouched.
    assert base[-1].global_variance is None
