import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sklearn_headmotion import Resampler
from sklearn_headmotion.features import resampled_length

KINDS = ["linear", "cubic", "nearest", "polyphase"]


@pytest.mark.parametrize("kind", KINDS)
@settings(deadline=None, max_examples=25)
@given(
    value=st.floats(-180, 180, allow_nan=False),
    n_frames=st.integers(4, 60),
    rates=st.sampled_from([(25, 100), (100, 25), (30, 100), (100, 30), (25, 25), (50, 20)]),
)
def test_constants_are_preserved(kind, value, n_frames, rates):
    source, target = rates
    X = [np.full((n_frames, 3), value)]
    out = Resampler(source_rate=source, target_rate=target, kind=kind).fit_transform(X)[0]
    assert out.shape == (resampled_length(n_frames, source, target), 3)
    np.testing.assert_allclose(out, value, atol=1e-8 * (1 + abs(value)))


@settings(deadline=None, max_examples=30)
@given(n_frames=st.integers(1, 80), factor=st.sampled_from([2, 3, 4]), seed=st.integers(0, 99))
def test_linear_up_then_down_returns_the_original_frames(n_frames, factor, seed):
    X = [np.random.default_rng(seed).normal(size=(n_frames, 3))]
    up = Resampler(source_rate=25, target_rate=25 * factor).fit_transform(X)
    assert len(up[0]) == (n_frames - 1) * factor + 1
    back = Resampler(source_rate=25 * factor, target_rate=25).fit_transform(up)
    np.testing.assert_allclose(back[0], X[0], atol=1e-12)


def test_time_grid_and_length():
    # 10 frames at 25 fps span 0..0.36 s; at 100 fps that is 37 frames.
    assert resampled_length(10, 25, 100) == 37
    assert resampled_length(37, 100, 25) == 10
    assert resampled_length(1, 25, 100) == 1
    assert resampled_length(11, 30, 100) == 34  # 10 / 30 s = 0.333 s -> frames 0..33
    x = np.arange(10.0)[:, None]
    out = Resampler(source_rate=25, target_rate=100).fit_transform([x])[0].ravel()
    np.testing.assert_allclose(out, np.arange(37) / 4)


def test_nearest_keeps_integer_labels():
    labels = [np.array([0, 1, 2]), np.array([3, 3])]
    out = Resampler(source_rate=25, target_rate=100, kind="nearest").fit_transform(labels)
    assert out[0].dtype == labels[0].dtype
    assert out[0].tolist() == [0, 0, 1, 1, 1, 1, 2, 2, 2]
    assert out[1].tolist() == [3, 3, 3, 3, 3]


def test_one_dimensional_float_sequences_round_trip_shape():
    out = Resampler(source_rate=25, target_rate=100).fit_transform([np.array([0.0, 1.0])])
    assert out[0].ndim == 1 and len(out[0]) == 5


def test_cubic_is_exact_on_a_cubic_polynomial():
    t = np.arange(20) / 25
    x = (t**3 - 2 * t)[:, None]
    out = Resampler(source_rate=25, target_rate=100, kind="cubic").fit_transform([x])[0].ravel()
    t_out = np.arange(len(out)) / 100
    np.testing.assert_allclose(out, t_out**3 - 2 * t_out, atol=1e-10)


def test_polyphase_attenuates_aliasing():
    t = np.arange(1000) / 100
    tone = np.sin(2 * np.pi * 20 * t)[:, None]  # 20 Hz is above the 12.5 Hz Nyquist of 25 fps
    poly = Resampler(source_rate=100, target_rate=25, kind="polyphase").fit_transform([tone])[0]
    linear = Resampler(source_rate=100, target_rate=25, kind="linear").fit_transform([tone])[0]
    assert np.std(poly[20:-20]) < 0.1 * np.std(linear[20:-20])


def test_errors():
    with pytest.raises(ValueError, match="ratio of small integers"):
        Resampler(source_rate=100, target_rate=np.pi, kind="polyphase").fit([np.zeros((5, 1))])
    with pytest.raises(ValueError, match=r"X\[1\] has 3 frame\(s\); at least 4"):
        Resampler(source_rate=25, target_rate=100, kind="cubic").fit_transform(
            [np.zeros((5, 1)), np.zeros((3, 1))]
        )
    with pytest.raises(ValueError, match="source_rate"):
        Resampler(source_rate=0, target_rate=100).fit([np.zeros((5, 1))])
    with pytest.raises(ValueError, match="target_rate"):
        Resampler(source_rate=25, target_rate=-1).transform([np.zeros((5, 1))])
    with pytest.raises(ValueError, match=r"X\[0\] holds non-integer"):
        Resampler(source_rate=25, target_rate=100, kind="nearest").transform(
            [np.array([0.5, 1.0])]
        )
    with pytest.raises(ValueError, match=r"X\[0\] contains NaN"):
        Resampler(source_rate=25, target_rate=100).transform([np.array([[np.nan]])])
