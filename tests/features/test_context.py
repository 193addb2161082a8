import numpy as np
import pytest

from sklearn_headmotion import ContextWindow


def test_columns_hold_the_neighbours_with_repeated_edges():
    x = np.arange(20.0).reshape(10, 2)
    out = ContextWindow(width=2, step=3).fit_transform([x])[0]
    assert out.shape == (10, 10)
    offsets = [-6, -3, 0, 3, 6]
    for t in range(10):
        for k, offset in enumerate(offsets):
            np.testing.assert_array_equal(out[t, 2 * k : 2 * k + 2], x[min(max(t + offset, 0), 9)])
    # width 0 is the identity.
    np.testing.assert_array_equal(ContextWindow(width=0).fit_transform([x])[0], x)


def test_names_and_errors():
    model = ContextWindow(width=1, step=2).fit([np.zeros((3, 2))])
    assert model.get_feature_names_out(["a", "b"]).tolist() == [
        "a@-2",
        "b@-2",
        "a@+0",
        "b@+0",
        "a@+2",
        "b@+2",
    ]
    with pytest.raises(ValueError, match=r"X\[0\] has 3 features"):
        model.transform([np.zeros((4, 3))])
