"""Per-estimator settings of the common checks: the test layer's, not the estimators'.

As scikit-learn's ``sklearn/utils/_test_common/instance_generator.py``: smaller
settings that keep the checks fast, or that suit their random-walk data, and the
scikit-learn checks an estimator is known to fail, with the reason.
"""

from sklearn.base import clone

from sklearn_headmotion import (
    EnergyTimedRegressor,
    HeadMotionLabeller,
    MLPHeadRegressor,
    TimedMotionRegressor,
    TrajectoryHMMRegressor,
)
from sklearn_headmotion.utils.estimator_checks import all_estimators, construct_instance

#: Estimator class -> parameters set for the common checks.
PER_ESTIMATOR_CHECK_PARAMS = {
    # The checks' data has 3 feature columns: the first stands for the log energy.
    EnergyTimedRegressor: {"energy_column": 0},
    TimedMotionRegressor: {"energy_column": 0},
    MLPHeadRegressor: {"hidden_layer_size": 5, "max_iter": 30},
    # The checks' random-walk data has no graf4 events: K-means classes instead.
    TrajectoryHMMRegressor: {
        "n_states": 3,
        "max_iter": 3,
        "labeller": HeadMotionLabeller(scheme="kmeans", n_clusters=3, random_state=0),
    },
}

#: Estimator class -> {scikit-learn check name: reason it is expected to fail}.
PER_ESTIMATOR_XFAIL_CHECKS = {}


def check_instances():
    """One instance of every public estimator, with its check settings applied.

    Returns
    -------
    list of estimator instances
    """
    instances = []
    for _, cls in all_estimators():
        estimator = construct_instance(cls)
        params = PER_ESTIMATOR_CHECK_PARAMS.get(cls, {})
        instances.append(
            estimator.set_params(**{k: clone(v, safe=False) for k, v in params.items()})
        )
    return instances


def expected_failed_checks(estimator):
    """The scikit-learn checks ``estimator`` is known to fail, with reasons.

    Parameters
    ----------
    estimator : estimator instance
        The estimator about to be checked.

    Returns
    -------
    dict
    """
    return PER_ESTIMATOR_XFAIL_CHECKS.get(type(estimator), {})
