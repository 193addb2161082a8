import numpy as np
import pytest
from sklearn.decomposition import PCA
from sklearn.preprocessing import StandardScaler

from sklearn_headmotion import FrameWise


def _collection(seed=0):
    rng = np.random.default_rng(seed)
    return [rng.normal(loc=3.0, scale=2.0, size=(n, 4)) for n in (30, 7, 55)]


def test_scaler_is_fitted_on_all_frames():
    X = _collection()
    out = FrameWise(StandardScaler()).fit_transform(X)
    assert [len(o) for o in out] == [30, 7, 55]
    frames = np.concatenate(out)
    np.testing.assert_allclose(frames.mean(axis=0), 0.0, atol=1e-12)
    np.testing.assert_allclose(frames.std(axis=0), 1.0, atol=1e-12)


def test_inverse_transform_and_feature_names():
    X = _collection()
    wrapper = FrameWise(PCA(n_components=2, random_state=0)).fit(X)
    reduced = wrapper.transform(X)
    assert reduced[0].shape == (30, 2)
    assert wrapper.get_feature_names_out().tolist() == ["pca0", "pca1"]
    scaler = FrameWise(StandardScaler()).fit(X)
    for a, b in zip(scaler.inverse_transform(scaler.transform(X)), X):
        np.testing.assert_allclose(a, b)


def test_nested_parameters():
    wrapper = FrameWise(StandardScaler())
    wrapper.set_params(estimator__with_std=False)
    out = wrapper.fit_transform(_collection())
    assert np.concatenate(out).std(axis=0)[0] > 1.5
    assert not hasattr(wrapper, "estimator__with_std")


def test_bad_estimator_and_input():
    with pytest.raises(ValueError, match="estimator"):
        FrameWise("scaler").fit(_collection())
    wrapper = FrameWise(StandardScaler()).fit(_collection())
    with pytest.raises(ValueError, match=r"X\[1\] has 3 features"):
        wrapper.transform([np.zeros((3, 4)), np.zeros((3, 3))])
    assert not hasattr(FrameWise(PCA()).fit(_collection()), "score_samples")


def test_inverse_transform_names_a_wrong_column_count():
    from sklearn.decomposition import PCA

    rng = np.random.default_rng(0)
    X = [rng.normal(size=(20, 4)) for _ in range(3)]
    model = FrameWise(PCA(n_components=2)).fit(X)
    assert model.n_features_out_ == 2
    with pytest.raises(
        ValueError, match=r"X\[0\] has 3 features but the output of transform has 2"
    ):
        model.inverse_transform([rng.normal(size=(5, 3))])
