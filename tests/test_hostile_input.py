"""Bad input to every public estimator gets a ValueError or TypeError, never a crash.

A sweep over the estimators found in ``__all__`` (as the common checks do), with the
inputs a careless or hostile user gives: nothing, strings, scalars, ragged columns,
non-finite values, empty sequences, complex numbers, text, nested dimensions. An
``IndexError``, ``ZeroDivisionError``, ``AttributeError`` or a silent acceptance is a
failure.
"""

import numpy as np
import pytest
from sklearn.base import clone

from tests.instance_generator import check_instances

BAD_INPUTS = {
    "empty list": [],
    "None": None,
    "a string": "abc",
    "a scalar": 3.0,
    "ragged columns": [np.zeros((5, 3)), np.zeros((5, 2))],
    "infinite values": [np.full((5, 3), np.inf)],
    "NaN": [np.full((5, 3), np.nan)],
    "zero frames": [np.zeros((0, 3))],
    "complex numbers": [np.zeros((5, 3), complex)],
    "text": [np.array([["a"] * 3] * 5, dtype=object)],
    "a dict": {"a": 1},
    "a 4-D array": np.zeros((2, 3, 4, 5)),
}
FRAME_ESTIMATORS = [e for e in check_instances() if type(e).__name__ != "AudioFeatures"]


def _data():
    rng = np.random.default_rng(0)
    X = [rng.normal(size=(60, 3)) for _ in range(6)]
    y = [np.cumsum(rng.normal(size=(60, 3)), axis=0) for _ in range(6)]
    return X, y


@pytest.mark.parametrize("estimator", FRAME_ESTIMATORS, ids=lambda e: type(e).__name__)
@pytest.mark.parametrize("kind", list(BAD_INPUTS))
def test_bad_input_is_a_clear_error(estimator, kind):
    X, y = _data()
    fitted = clone(estimator).fit(X, y)
    method = getattr(fitted, "predict", None) or fitted.transform
    for call in (
        lambda: clone(estimator).fit(BAD_INPUTS[kind], y),
        lambda: method(BAD_INPUTS[kind]),
    ):
        with pytest.raises((ValueError, TypeError)) as info:
            call()
        assert str(info.value), f"{type(estimator).__name__}: an error without a message"
