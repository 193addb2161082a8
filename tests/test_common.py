"""Every public estimator passes the package's common checks (discovered automatically)."""

import numpy as np
import pytest
from sklearn.base import clone

from sklearn_headmotion.utils.estimator_checks import (
    all_estimators,
    check_sequence_estimator,
    parametrize_with_sequence_checks,
)
from tests.instance_generator import check_instances, expected_failed_checks
from tests.toy_estimators import FrameRidgeRegressor

ESTIMATORS = check_instances() + [FrameRidgeRegressor()]


def test_discovery_finds_the_public_estimators():
    names = {name for name, _ in all_estimators()}
    assert {"DeltaStacker", "FrameWise", "Resampler"} <= names


@parametrize_with_sequence_checks(ESTIMATORS, expected_failed_checks=expected_failed_checks)
def test_common_checks(estimator, check):
    check(type(estimator).__name__, clone(estimator))


class _ForgetsToValidate(FrameRidgeRegressor):
    """A broken estimator: predictions ignore NaN checks and depend on the batch."""

    def predict(self, X):
        out = super().predict([np.nan_to_num(np.asarray(x)) for x in X])
        return [o + len(X) for o in out]


def test_checks_catch_a_broken_estimator():
    with pytest.raises(AssertionError):
        check_sequence_estimator(_ForgetsToValidate())
