import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from sklearn_headmotion import DeltaStacker
from sklearn_headmotion.features import HTS_WINDOWS, apply_window, window_matrix

finite = st.floats(-1e3, 1e3, allow_nan=False)


@settings(deadline=None, max_examples=50)
@given(
    value=st.lists(finite, min_size=1, max_size=4),
    n_frames=st.integers(1, 40),
)
def test_deltas_of_a_constant_are_zero(value, n_frames):
    X = [np.tile(np.asarray(value), (n_frames, 1))]
    out = DeltaStacker(order=2).fit_transform(X)[0]
    d = len(value)
    np.testing.assert_allclose(out[:, :d], X[0])
    np.testing.assert_allclose(out[:, d:], 0.0, atol=1e-9)


@settings(deadline=None, max_examples=50)
@given(
    slope=finite,
    offset=finite,
    n_frames=st.integers(3, 40),
)
def test_delta_of_a_ramp_is_its_slope_away_from_the_edges(slope, offset, n_frames):
    ramp = offset + slope * np.arange(n_frames, dtype=float)
    out = DeltaStacker(order=2).fit_transform([ramp[:, None]])[0]
    inner = slice(1, n_frames - 1)
    np.testing.assert_allclose(out[inner, 1], slope, atol=1e-9 * (1 + abs(offset)))
    np.testing.assert_allclose(out[inner, 2], 0.0, atol=1e-9 * (1 + abs(offset) + abs(slope)))
    # Documented edge rule: the edge frame is repeated.
    np.testing.assert_allclose(out[0, 1], slope / 2, atol=1e-9 * (1 + abs(offset)))


@settings(deadline=None, max_examples=30)
@given(x=arrays(np.float64, st.tuples(st.integers(1, 30), st.integers(1, 3)), elements=finite))
def test_window_matrix_matches_apply_window(x):
    for w in HTS_WINDOWS + (np.array([0.1, -0.3, 0.0, 0.7, 0.2]),):
        np.testing.assert_allclose(window_matrix(len(x), w) @ x, apply_window(x, w), atol=1e-9)


def test_column_layout_and_feature_names():
    X = [np.arange(12.0).reshape(4, 3)]
    stacker = DeltaStacker(order=2).fit(X)
    out = stacker.transform(X)[0]
    assert out.shape == (4, 9)
    names = stacker.get_feature_names_out(["pitch", "yaw", "roll"]).tolist()
    assert names[:4] == ["pitch", "yaw", "roll", "pitch_d1"]
    assert names[-1] == "roll_d2"
    assert DeltaStacker(order=1).fit(X).get_feature_names_out().tolist() == [
        "x0",
        "x1",
        "x2",
        "x0_d1",
        "x1_d1",
        "x2_d1",
    ]
    with pytest.raises(ValueError, match="2 names but DeltaStacker was fitted on 3"):
        stacker.get_feature_names_out(["a", "b"])


def test_order_zero_is_identity_and_custom_windows():
    X = [np.random.default_rng(0).normal(size=(10, 2))]
    np.testing.assert_array_equal(DeltaStacker(order=0).fit_transform(X)[0], X[0])
    out = DeltaStacker(order=1, windows=[[-1.0, 1.0, 0.0]]).fit_transform(X)[0]
    np.testing.assert_allclose(out[1:, 2:], X[0][1:] - X[0][:-1])


@pytest.mark.parametrize(
    "params, fragment",
    [
        ({"order": 3}, "order=3 needs 3 dynamic windows but 2"),
        ({"order": 1, "windows": [[1.0, -1.0]]}, "odd length"),
        ({"order": 1, "windows": [[1.0, np.nan, 0.0]]}, "NaN"),
    ],
)
def test_bad_windows(params, fragment):
    with pytest.raises(ValueError, match=fragment):
        DeltaStacker(**params).fit([np.zeros((5, 1))])


def test_wrong_number_of_features_at_transform():
    stacker = DeltaStacker().fit([np.zeros((5, 3))])
    with pytest.raises(ValueError, match=r"X\[0\] has 2 features but the data DeltaStacker"):
        stacker.transform([np.zeros((5, 2))])


def test_negative_order_is_rejected_by_parameter_validation():
    with pytest.raises(ValueError, match="order"):
        DeltaStacker(order=-1).fit([np.zeros((5, 1))])
