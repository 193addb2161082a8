import warnings

import numpy as np
import pytest
from sklearn.model_selection import GridSearchCV, KFold

from sklearn_headmotion import (
    AudioFeatures,
    DeltaStacker,
    HeadMotionLabeller,
    Resampler,
    TrajectoryHMMRegressor,
    cca_scorer,
    make_talking_head_corpus,
    mse_scorer,
    recognition_rate,
)
from sklearn_headmotion._sequences import runs


@pytest.fixture(scope="module")
def data():
    corpus = make_talking_head_corpus(n_utterances=16, duration=(5, 7), random_state=2)
    X = DeltaStacker().fit_transform(AudioFeatures().fit_transform(corpus.audio))
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    return X[:12], y[:12], X[12:], y[12:]


@pytest.fixture(scope="module")
def fitted(data):
    X, y, _, _ = data
    return TrajectoryHMMRegressor(n_states=5, random_state=0).fit(X, y)


def test_fit_predict_recognize(data, fitted):
    _, _, X_test, y_test = data
    pred = fitted.predict(X_test)
    assert [p.shape for p in pred] == [t.shape for t in y_test]
    assert all(np.all(np.isfinite(p)) for p in pred)
    labels = fitted.recognize(X_test)
    assert all(set(np.unique(lab)) <= set(range(len(fitted.classes_))) for lab in labels)
    labels2, states = fitted.recognize(X_test, return_states=True)
    assert all(s.max() < 5 for s in states)
    assert list(fitted.classes_) == ["V", "S", "/", "P"]
    # Trajectories are smooth: far smaller frame-to-frame steps than their spread.
    steps = np.concatenate([np.abs(np.diff(p, axis=0)) for p in pred])
    assert np.median(steps) < 0.05 * np.concatenate(pred).std()


def test_oracle_labels_align_each_segment_to_its_class(data, fitted):
    _, _, X_test, y_test = data
    true_labels = fitted.labeller_.transform(y_test)
    oracle = fitted.predict(X_test, labels=true_labels)
    assert all(np.all(np.isfinite(p)) for p in oracle)
    # Inside every labeled segment the states run 0, ..., n_states - 1 in order.
    x_std = fitted._validated_audio(X_test[:1])[0]
    states = fitted._align(x_std, true_labels[0], 0)
    for start, end, _ in runs(true_labels[0]):
        seg = states[start:end]
        assert seg[0] == 0 and seg[-1] == fitted.n_states - 1
        assert np.all(np.diff(seg) >= 0) and np.all(np.diff(seg) <= 1)
    assert 0.0 <= recognition_rate(true_labels, fitted.recognize(X_test)) <= 1.0


def test_reproducible_and_parallel_training_matches(data):
    X, y, X_test, _ = data
    a = TrajectoryHMMRegressor(n_states=4, max_iter=4, random_state=1).fit(X, y).predict(X_test)
    b = TrajectoryHMMRegressor(n_states=4, max_iter=4, random_state=1, n_jobs=2).fit(X, y)
    for p, q in zip(a, b.predict(X_test)):
        np.testing.assert_allclose(p, q)


def test_gmm_states_and_global_variance(data):
    X, y, X_test, _ = data
    model = TrajectoryHMMRegressor(n_states=4, n_mix=2, max_iter=3, random_state=0).fit(X, y)
    plain = model.predict(X_test)
    assert all(np.all(np.isfinite(p)) for p in plain)
    model.set_params(global_variance="generation")
    boosted = model.predict(X_test)
    model.set_params(gv_weight=1e4)
    dominated = model.predict(X_test)
    target = model.gv_mean_
    for p, q, r in zip(plain, boosted, dominated):
        assert np.all(np.isfinite(q))
        # GV moves the variance from MLPG's towards the training utterances' mean.
        assert np.all(p.var(axis=0) < q.var(axis=0))
        assert np.all(np.abs(r.var(axis=0) - target) <= np.abs(q.var(axis=0) - target))
        np.testing.assert_allclose(r.var(axis=0), target, rtol=0.05)


def test_kmeans_and_given_labels(data):
    X, y, X_test, _ = data
    labeller = HeadMotionLabeller(scheme="kmeans", n_clusters=3, random_state=0).fit(y)
    labels = labeller.transform(y)
    model = TrajectoryHMMRegressor(n_states=4, random_state=0).fit(X, y, labels=labels)
    assert model.labeller_ is None and list(model.classes_) == [0, 1, 2]
    assert len(model.predict(X_test)) == len(X_test)


@pytest.mark.parametrize("n_mix", [1, 3])
def test_well_separated_data_gives_finite_parameters(n_mix):
    # Piecewise-constant, far-apart clusters: hmmlearn's k-means start with a
    # left-to-right topology can leave empty states and NaN; the flat start does not.
    rng = np.random.default_rng(0)
    X, y, labels = [], [], []
    for _ in range(6):
        levels = np.repeat([0.0, 100.0, -100.0, 50.0], 20)
        x = np.column_stack([levels, -levels]) + 1e-9 * rng.normal(size=(80, 2))
        X.append(x)
        y.append(np.column_stack([levels / 10, levels / 20, np.zeros(80)]))
        labels.append(np.repeat([0, 1, 0, 1], 20))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no division warnings escape
        model = TrajectoryHMMRegressor(n_states=3, n_mix=n_mix, random_state=0).fit(
            X, y, labels=labels
        )
    for m in model.class_models_.values():
        assert np.all(np.isfinite(m.means_)) and np.all(np.isfinite(m.transmat_))
        assert np.allclose(m.transmat_.sum(axis=1), 1.0)
        if n_mix > 1:
            assert np.all(np.isfinite(m.covars_)) and np.allclose(m.weights_.sum(axis=1), 1)
    assert all(np.all(np.isfinite(p)) for p in model.predict(X))


def test_empty_class_is_an_error_or_dropped(data):
    X, y, X_test, _ = data
    labels = [np.zeros(len(x), dtype=int) for x in X]
    labels[0][:3] = 2  # class 2 only ever appears in a 3-frame run; class 1 never
    with pytest.raises(ValueError, match=r"Class\(es\) \['1', '2'\] have no segment"):
        TrajectoryHMMRegressor(n_states=5).fit(X, y, labels=labels)
    with pytest.warns(UserWarning, match="dropped"):
        model = TrajectoryHMMRegressor(n_states=5, drop_empty_classes=True).fit(
            X, y, labels=labels
        )
    assert sorted(model.class_models_) == [0]
    assert all(np.all(lab == 0) for lab in model.recognize(X_test))
    with pytest.raises(ValueError, match="uses class 2, which the model has no HMM for"):
        model.predict(X_test[:1], labels=[np.full(len(X_test[0]), 2)])


def test_bad_input(data, fitted):
    X, y, X_test, _ = data
    with pytest.raises(ValueError, match=r"X\[0\] has 3 frames; the model needs at least"):
        fitted.predict([X_test[0][:3]])
    short = np.zeros(len(X_test[0]), dtype=int)
    short[10:12] = 1
    with pytest.raises(ValueError, match=r"labels\[0\]: the segment of class 'S' at frames 10-12"):
        fitted.predict(X_test[:1], labels=[short])
    bad = [x.copy() for x in X]
    bad[4][3, 0] = np.nan
    with pytest.raises(ValueError, match=r"X\[4\] contains NaN"):
        TrajectoryHMMRegressor().fit(bad, y)
    with pytest.raises(ValueError, match=r"X\[0\] has 5 features"):
        fitted.predict([x[:, :5] for x in X_test])
    with pytest.raises(ValueError, match="Utterance 1"):
        TrajectoryHMMRegressor().fit(X[:2], [y[0], y[1][:-50]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fitted.predict(X_test)


def test_labels_route_through_grid_search(data):
    X, y, _, _ = data
    labeller = HeadMotionLabeller(scheme="kmeans", n_clusters=3, random_state=0).fit(y)
    labels = labeller.transform(y)
    search = GridSearchCV(
        TrajectoryHMMRegressor(max_iter=2, random_state=0),
        {"n_states": [3, 4]},
        scoring={"cca": cca_scorer, "mse": mse_scorer},
        refit="mse",
        cv=KFold(3),
        error_score="raise",
    )
    search.fit(X, y, labels=labels)  # the per-utterance labels are split with X and y
    assert search.best_estimator_.labeller_ is None
    assert np.all(np.isfinite(search.cv_results_["mean_test_mse"]))


def test_a_mixture_component_without_data_is_disabled_not_nan():
    from hmmlearn import hmm

    from sklearn_headmotion.models._hmm_engine import restore_unvisited_states

    model = hmm.GMMHMM(n_components=2, n_mix=2, covariance_type="diag", init_params="")
    start = {
        "means_": np.zeros((2, 2, 3)),
        "covars_": np.ones((2, 2, 3)),
        "weights_": np.full((2, 2), 0.5),
    }
    transmat = np.array([[0.9, 0.1], [0.0, 1.0]])
    model.means_, model.covars_ = start["means_"] + 1.0, start["covars_"] * 2.0
    model.weights_, model.transmat_ = start["weights_"].copy(), transmat.copy()
    model.means_[1, 0] = np.nan  # what 0/0 in EM leaves behind
    model.weights_[1] = [np.nan, 1.0]
    restore_unvisited_states(model, start, transmat)
    assert np.all(np.isfinite(model.means_)) and np.all(np.isfinite(model.covars_))
    assert model.weights_[1, 0] < 1e-9 and np.allclose(model.weights_.sum(axis=1), 1.0)
    np.testing.assert_array_equal(model.means_[1, 1], np.ones(3))  # trained part kept
    np.testing.assert_array_equal(model.means_[0], np.ones((2, 3)))


def _stacked(segments):
    """A class's training matrix and segment lengths, as fit hands them to train_class."""
    return np.concatenate(segments), [len(s) for s in segments]


@pytest.mark.parametrize(
    "fast_name, stock_name, n_mix, lengths, rtol",
    [
        ("FastGMMHMM", "GMMHMM", 2, (40, 90, 12), 1e-6),  # a mixture per state
        ("FastGaussianHMM", "GaussianHMM", 1, (8, 40, 30), 1e-9),  # one Gaussian per state
    ],
)
def test_fast_em_equals_hmmlearns(fast_name, stock_name, n_mix, lengths, rtol):
    from hmmlearn import hmm

    from sklearn_headmotion.models import _hmm_engine as _hmm

    rng = np.random.default_rng(n_mix)
    low, high, count = lengths
    segments = [rng.normal(size=(int(rng.integers(low, high)), 5)) for _ in range(count)]
    fast = _hmm.train_class(*_stacked(segments), 3, n_mix, 5, 1e-2, 1e-3, 0, 0)
    assert type(fast) is getattr(_hmm, fast_name)
    original = getattr(_hmm, fast_name)
    try:
        setattr(_hmm, fast_name, getattr(hmm, stock_name))  # hmmlearn's own E-step
        reference = _hmm.train_class(*_stacked(segments), 3, n_mix, 5, 1e-2, 1e-3, 0, 0)
    finally:
        setattr(_hmm, fast_name, original)
    assert type(reference) is getattr(hmm, stock_name)
    for name in ("means_", "covars_", "transmat_"):
        np.testing.assert_allclose(
            getattr(fast, name), getattr(reference, name), rtol=rtol, atol=1e-9
        )
    np.testing.assert_allclose(fast.monitor_.history, reference.monitor_.history, rtol=1e-9)


@pytest.mark.parametrize("n_mix", [1, 2])
def test_em_in_batches_of_frames_equals_em_over_all_frames(n_mix, monkeypatch):
    from sklearn_headmotion.models import _hmm_engine

    rng = np.random.default_rng(n_mix)
    segments = [rng.normal(size=(int(rng.integers(8, 60)), 5)) for _ in range(30)]
    whole = _hmm_engine.train_class(*_stacked(segments), 3, n_mix, 5, 1e-2, 1e-3, 0, 0)
    monkeypatch.setattr(_hmm_engine, "ESTEP_FRAMES", 100)  # about 30 batches
    batched = _hmm_engine.train_class(*_stacked(segments), 3, n_mix, 5, 1e-2, 1e-3, 0, 0)
    for name in ("means_", "covars_", "transmat_"):
        np.testing.assert_allclose(getattr(batched, name), getattr(whole, name), rtol=1e-10)
    np.testing.assert_allclose(batched.monitor_.history, whole.monitor_.history, rtol=1e-12)


def test_batches_cover_every_sequence_once():
    from sklearn_headmotion.models._hmm_engine import _batches

    bounds = np.cumsum([0, 5, 7, 30, 2, 2, 9])
    runs = list(_batches(bounds, 10))
    assert runs == [(0, 1), (1, 2), (2, 3), (3, 5), (5, 6)]  # a longer sequence alone
    assert list(_batches(bounds, 1000)) == [(0, 6)]


def test_large_class_matrices_are_memory_mapped_with_the_same_fit(data, monkeypatch):
    from sklearn_headmotion import _buffers

    X, y, X_test, _ = data
    in_memory = TrajectoryHMMRegressor(n_states=4, random_state=0, drop_empty_classes=True)
    in_memory.fit(X, y)
    created = []
    real = _buffers._mapped_array

    def recorded(*args):
        created.append(real(*args))
        return created[-1]

    monkeypatch.setattr(_buffers, "SPILL_BYTES", 1000)
    monkeypatch.setattr(_buffers, "_mapped_array", recorded)
    spilled = TrajectoryHMMRegressor(n_states=4, random_state=0, drop_empty_classes=True)
    spilled.fit(X, y)
    assert created  # the class matrices went to mapped files
    for a, b in zip(spilled.predict(X_test), in_memory.predict(X_test)):
        np.testing.assert_array_equal(a, b)


def test_radians_and_overflowing_features_are_named(data):
    X, y, _, _ = data
    with pytest.raises(ValueError, match=r"angles must be degrees \(radians\?"):
        TrajectoryHMMRegressor(n_states=4).fit(X, [np.radians(t) for t in y])
    with pytest.raises(ValueError, match="X column 0 has values up to .* too large"):
        TrajectoryHMMRegressor(n_states=4).fit([x * 1e200 for x in X], y)


def test_oracle_labels_two_frames_short_are_padded(data):
    X, y, X_test, y_test = data
    model = TrajectoryHMMRegressor(n_states=4, random_state=0, drop_empty_classes=True).fit(X, y)
    labels = model.motion_labels(y_test[:1])
    full = model.predict(X_test[:1], labels=labels)[0]
    short = model.predict(X_test[:1], labels=[labels[0][:-2]])[0]
    assert short.shape == full.shape


def test_recognition_weights_act_at_decoding_and_grid_search_scores_kappa(data):
    from sklearn.model_selection import GridSearchCV, KFold

    from sklearn_headmotion import paper_stream_weights, recognition_scorer

    X, y, X_test, y_test = data
    model = TrajectoryHMMRegressor(n_states=4, random_state=0, drop_empty_classes=True)
    model.fit(X, y)
    before = model.recognize(X_test)
    weights = np.zeros(X[0].shape[1])
    weights[-1] = 1.0
    model.set_params(stream_weights=weights, audio_weight=0.1)
    after = model.recognize(X_test)
    assert any(not np.array_equal(a, b) for a, b in zip(before, after))
    with pytest.raises(ValueError, match="stream_weights has 3 values but the model has"):
        model.set_params(stream_weights=[1.0, 1.0, 1.0]).recognize(X_test)
    search = GridSearchCV(
        TrajectoryHMMRegressor(n_states=4, random_state=0, drop_empty_classes=True),
        {"audio_weight": [1.0, 0.1]},
        scoring=recognition_scorer,
        cv=KFold(2),
    ).fit(X, y)
    assert np.all(np.isfinite(search.cv_results_["mean_test_score"]))
    assert paper_stream_weights(n_mfcc=12).shape == (42,)


@pytest.fixture(scope="module")
def voiced_data():
    from sklearn_headmotion import make_features

    corpus = make_talking_head_corpus(n_utterances=12, duration=(4, 6), random_state=3)
    X = make_features(include_voicing=True).fit_transform(corpus.audio)
    y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    return X, y


def test_unvoiced_f0_is_not_observed_pitch(voiced_data):
    from sklearn_headmotion import paper_voicing_columns

    X, y = voiced_data
    columns = paper_voicing_columns()
    assert X[0].shape[1] == 45
    params = dict(n_states=3, n_mix=2, random_state=0, drop_empty_classes=True, **columns)
    model = TrajectoryHMMRegressor(**params).fit(X, y)
    # Any value in the F0 columns of unvoiced frames: the same recognition.
    scrambled = []
    rng = np.random.default_rng(0)
    for x in X:
        x = x.copy()
        unvoiced = x[:, columns["voicing_column"]] < 0.5
        assert unvoiced.any() and (~unvoiced).any()
        x[np.ix_(unvoiced, columns["f0_columns"])] = rng.normal(5.0, 3.0, (unvoiced.sum(), 3))
        scrambled.append(x)
    rec_a = model.recognize(X)
    rec_b = model.recognize(scrambled)
    for a, b in zip(rec_a, rec_b):
        np.testing.assert_array_equal(a, b)
    # Without the voicing columns the scrambled F0 changes recognition.
    plain = TrajectoryHMMRegressor(
        n_states=3, n_mix=2, random_state=0, drop_empty_classes=True
    ).fit(X, y)
    assert any(
        not np.array_equal(a, b) for a, b in zip(plain.recognize(X), plain.recognize(scrambled))
    )
    with pytest.raises(ValueError, match="go together"):
        TrajectoryHMMRegressor(n_states=3, voicing_column=14).fit(X, y)
    with pytest.raises(ValueError, match="must be columns of X, which has 45"):
        TrajectoryHMMRegressor(n_states=3, f0_columns=[50], voicing_column=14).fit(X, y)


def test_unvoiced_f0_training_ignores_unvoiced_values():
    from sklearn_headmotion.models import _hmm_engine as _hmm

    rng = np.random.default_rng(1)
    segments = []
    for _ in range(10):
        seg = rng.normal(size=(60, 4))
        seg[:, 3] = np.where(rng.random(60) < 0.5, -1.0, 1.0)  # voicing, standardized
        segments.append(seg)
    scrambled = [s.copy() for s in segments]
    for s in scrambled:
        s[s[:, 3] < 0, 1] = 100.0  # column 1 is F0: any value where unvoiced
    spec = (3, 0.0, np.array([1]))
    a = _hmm.train_class(*_stacked(segments), 3, 1, 5, 1e-9, 1e-3, 0, 0, spec)
    # The flat start averages all frames; start both from the same one.
    b = _hmm.train_class(*_stacked(scrambled), 3, 1, 5, 1e-9, 1e-3, 0, 0, spec)
    voiced_only = np.concatenate([s[s[:, 3] > 0, 1] for s in segments])
    assert np.all(np.abs(a.means_[:, :, 1]) < 3 * voiced_only.std() + 1)
    assert np.all(np.abs(b.means_[:, :, 1]) < 50)  # 100.0 never enters the F0 means


def _fitted_array_bytes(obj, seen=None):
    """Bytes of the arrays in an estimator's fitted attributes (names ending in "_"),
    recursively through the estimators and containers they hold; private caches
    (leading underscore) do not count."""
    seen = set() if seen is None else seen
    if id(obj) in seen:
        return 0
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        return obj.nbytes
    if isinstance(obj, dict):
        return sum(_fitted_array_bytes(v, seen) for v in obj.values())
    if isinstance(obj, (list, tuple)):
        return sum(_fitted_array_bytes(v, seen) for v in obj)
    if hasattr(obj, "__dict__") and not isinstance(obj, type):
        return sum(
            _fitted_array_bytes(v, seen)
            for k, v in vars(obj).items()
            if (k.endswith("_") or k.startswith("mixture_")) and not k.startswith("_")
        )
    return 0


@pytest.mark.parametrize("n_mix", [1, 3])
def test_a_fitted_model_pickles_to_its_parameters_not_its_training_data(data, n_mix):
    import pickle

    X, y, _, _ = data
    model = TrajectoryHMMRegressor(n_mix=n_mix, random_state=0).fit(X, y)
    size = len(pickle.dumps(model))
    parameters = _fitted_array_bytes(model)
    training_frames = sum(x.nbytes for x in X)
    assert size <= 2 * parameters, (size, parameters)
    assert size < training_frames / 4
    for class_model in model.class_models_.values():
        assert "_density_cache" not in vars(class_model)


def test_predict_with_other_weights_from_threads_equals_serial(data, fitted):
    import copy
    from concurrent.futures import ThreadPoolExecutor

    from sklearn_headmotion import paper_stream_weights

    _, _, X_test, _ = data
    settings = [
        {"audio_weight": 1.0, "stream_weights": None},
        {"audio_weight": 0.1, "stream_weights": paper_stream_weights(mfcc=0.0)},
        {"audio_weight": 0.3, "stream_weights": paper_stream_weights(f0=3.0)},
    ]
    # Shallow copies share one fitted recognizer, as estimators made from one fit do.
    models = [copy.copy(fitted).set_params(**s) for s in settings]
    assert len({id(m.recognizer_) for m in models}) == 1
    serial = [m.predict(X_test) for m in models]
    assert not np.allclose(serial[0][0], serial[1][0]), "the weights must matter here"

    with ThreadPoolExecutor(max_workers=6) as pool:
        results = list(pool.map(lambda k: (k % 3, models[k % 3].predict(X_test)), range(18)))
    for k, predictions in results:
        for a, b in zip(predictions, serial[k]):
            np.testing.assert_array_equal(a, b)
    assert fitted.recognizer_.audio_weight == 1.0 and fitted.recognizer_.column_weights is None
