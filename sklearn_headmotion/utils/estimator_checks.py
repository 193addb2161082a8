"""Common checks for the package's estimators, sequence estimators included.

scikit-learn's :func:`~sklearn.utils.estimator_checks.check_estimator` feeds estimators
plain 2-D arrays; for an estimator whose samples are sequences (tag
``input_tags.two_d_array = False``) it runs nothing. This module runs, for every public
estimator found in :mod:`sklearn_headmotion`:

- scikit-learn's data-free API checks (cloning, ``get_params``/``set_params``, repr,
  tags, nothing set in ``__init__``, mixin order);
- sequence versions of its data checks: fit returns self, fit idempotence, pickle round
  trip, clone of a fitted estimator, subset and order invariance over utterances, no
  mutation of the input, ``n_features_in_`` and its check, unfitted errors, and errors
  for a NaN in one utterance that name the utterance;
- and, for estimators that also take plain 2-D arrays (frame mode), scikit-learn's full
  ``check_estimator``, with the failures an estimator is expected to have given by the
  caller (``expected_failed_checks``, as in scikit-learn).

Estimators are discovered from the package's ``__all__``, so a new public estimator is
covered without editing any list. Those that need constructor arguments get them from
:data:`CHECK_PARAMS_BY_NAME`, matched by parameter name. The input of the data checks
follows the estimator's tags: an estimator that takes 1-D sequences
(``input_tags.one_d_array``, such as AudioFeatures' waveforms) gets waveforms, the
others get frame sequences. Settings that only make the checks faster (fewer iterations)
belong to the caller's test layer, not to the estimators.
"""

import copy
import inspect
import pickle
from functools import partial

import numpy as np
from sklearn.base import BaseEstimator, clone, is_regressor
from sklearn.exceptions import NotFittedError
from sklearn.preprocessing import StandardScaler
from sklearn.utils import estimator_checks as sk_checks
from sklearn.utils import get_tags
from sklearn.utils.validation import check_is_fitted

__all__ = [
    "CHECK_PARAMS_BY_NAME",
    "all_estimators",
    "construct_instance",
    "check_sequence_estimator",
    "make_check_data",
    "parametrize_with_sequence_checks",
    "sequence_checks",
]

#: Values for required constructor parameters, by parameter name.
CHECK_PARAMS_BY_NAME = {
    "estimator": StandardScaler(),
    "source_rate": 25.0,
    "target_rate": 100.0,
}

#: Output methods compared by the invariance checks, in order of preference.
_OUTPUT_METHODS = ("predict", "transform", "recognize")

_DATA_FREE_CHECKS = (
    sk_checks.check_estimator_cloneable,
    sk_checks.check_estimator_tags_renamed,
    sk_checks.check_valid_tag_types,
    sk_checks.check_estimator_repr,
    sk_checks.check_no_attributes_set_in_init,
    sk_checks.check_do_not_raise_errors_in_init_or_set_params,
    sk_checks.check_mixin_order,
    sk_checks.check_parameters_default_constructible,
    sk_checks.check_get_params_invariance,
    sk_checks.check_set_params,
)


def all_estimators():
    """Public estimator classes of :mod:`sklearn_headmotion`, sorted by name.

    Returns
    -------
    list of (str, type)
        Name and class of every :class:`~sklearn.base.BaseEstimator` subclass listed in
        the package's ``__all__``.

    Examples
    --------
    >>> from sklearn_headmotion.utils.estimator_checks import all_estimators
    >>> [name for name, _ in all_estimators()][:3]
    ['AudioFeatures', 'ContextWindow', 'DeltaStacker']
    """
    import sklearn_headmotion

    found = []
    for name in sorted(sklearn_headmotion.__all__):
        obj = getattr(sklearn_headmotion, name)
        if inspect.isclass(obj) and issubclass(obj, BaseEstimator):
            found.append((name, obj))
    return found


def construct_instance(estimator_class):
    """Build an instance, filling required parameters from :data:`CHECK_PARAMS_BY_NAME`.

    Parameters
    ----------
    estimator_class : type
        Estimator class.

    Returns
    -------
    estimator instance
        With ``random_state=0`` where the estimator has one.

    Examples
    --------
    >>> from sklearn_headmotion import Resampler
    >>> from sklearn_headmotion.utils.estimator_checks import construct_instance
    >>> construct_instance(Resampler)
    Resampler(source_rate=25.0, target_rate=100.0)
    """
    params = {}
    for name, param in inspect.signature(estimator_class.__init__).parameters.items():
        if name == "self" or param.kind in (param.VAR_POSITIONAL, param.VAR_KEYWORD):
            continue
        if param.default is inspect.Parameter.empty:
            if name not in CHECK_PARAMS_BY_NAME:
                raise ValueError(
                    f"{estimator_class.__name__} needs the parameter {name!r}; add a value "
                    "for it to CHECK_PARAMS_BY_NAME."
                )
            params[name] = clone(CHECK_PARAMS_BY_NAME[name], safe=False)
    if "random_state" in inspect.signature(estimator_class.__init__).parameters:
        params["random_state"] = 0
    return estimator_class(**params)


def make_check_data(estimator, random_state=0):
    """Small ragged input and target collections suited to ``estimator``.

    Parameters
    ----------
    estimator : estimator instance
        Its tags choose the input: 1-D waveforms for an estimator whose input is 1-D
        sequences (``input_tags.one_d_array``), smooth 3-column feature sequences
        otherwise.
    random_state : int, default=0
        Seed.

    Returns
    -------
    X : list of ndarray
        Eight input sequences of different lengths.
    y : list of ndarray of shape (n_frames_i, 3)
        Matching head-motion-like targets (frame-aligned with ``X`` for frame input).

    Examples
    --------
    >>> from sklearn_headmotion import RandomHeadRegressor
    >>> from sklearn_headmotion.utils.estimator_checks import make_check_data
    >>> X, y = make_check_data(RandomHeadRegressor())
    >>> len(X) == len(y), X[0].ndim
    (True, 2)
    """
    rng = np.random.default_rng(random_state)
    lengths = rng.integers(60, 120, size=8)
    if _takes_waveforms(estimator):
        sr = getattr(estimator, "sr", 16000)
        X = [0.1 * rng.standard_normal(int(n * sr / 100)).astype(np.float32) for n in lengths]
        y = [np.cumsum(rng.normal(size=(n, 3)), axis=0) for n in lengths]
        return X, y
    X = [np.cumsum(rng.normal(size=(n, 3)), axis=0) for n in lengths]
    mixing = np.array([[1.0, 0.5, 0.0], [0.0, 1.0, -0.5], [0.3, 0.0, 1.0]])
    y = [x @ mixing + 0.1 * rng.normal(size=x.shape) for x in X]
    return X, y


def _takes_waveforms(estimator):
    tags = get_tags(estimator).input_tags
    return tags.one_d_array and not tags.two_d_array


def _fit(estimator, X, y):
    return estimator.fit(X, y) if _needs_y(estimator) else estimator.fit(X)


def _needs_y(estimator):
    return is_regressor(estimator) or get_tags(estimator).target_tags.required


def _outputs(estimator, X):
    """Outputs of every output method the estimator has, as lists of arrays."""
    return {
        method: [np.asarray(out) for out in getattr(estimator, method)(X)]
        for method in _OUTPUT_METHODS
        if hasattr(estimator, method)
    }


def _assert_outputs_equal(expected, actual, what, rtol=1e-7, atol=1e-9):
    assert expected.keys() == actual.keys(), what
    for method in expected:
        assert len(expected[method]) == len(actual[method]), f"{what}: {method} lengths"
        for i, (a, b) in enumerate(zip(expected[method], actual[method])):
            np.testing.assert_allclose(
                a, b, rtol=rtol, atol=atol, err_msg=f"{what}: {method} output {i} differs"
            )


def check_sequence_fit_returns_self(name, estimator):
    """``fit`` returns the estimator itself."""
    X, y = make_check_data(estimator)
    assert _fit(estimator, X, y) is estimator, f"{name}.fit does not return self"


def check_sequence_fit_idempotent(name, estimator):
    """Fitting twice on the same data gives the same outputs."""
    X, y = make_check_data(estimator)
    first = _outputs(_fit(estimator, X, y), X)
    second = _outputs(_fit(estimator, X, y), X)
    _assert_outputs_equal(first, second, f"{name}: refit changed the outputs")


def check_sequence_pickle(name, estimator):
    """A pickled and restored fitted estimator gives the same outputs."""
    X, y = make_check_data(estimator)
    _fit(estimator, X, y)
    restored = pickle.loads(pickle.dumps(estimator))
    _assert_outputs_equal(_outputs(estimator, X), _outputs(restored, X), f"{name}: pickle")


def check_sequence_clone(name, estimator):
    """A clone of a fitted estimator has its parameters and is not fitted."""
    X, y = make_check_data(estimator)
    _fit(estimator, X, y)
    cloned = clone(estimator)
    assert repr(cloned.get_params()) == repr(estimator.get_params()), f"{name}: clone params"
    if get_tags(estimator).requires_fit:
        try:
            check_is_fitted(cloned)
        except NotFittedError:
            pass
        else:
            raise AssertionError(f"{name}: a clone of a fitted estimator looks fitted")


def check_sequence_subset_invariance(name, estimator):
    """The outputs for a subset of utterances equal those computed with all of them."""
    X, y = make_check_data(estimator)
    _fit(estimator, X, y)
    full = _outputs(estimator, X)
    subset = [5, 1, 6]
    partial_out = _outputs(estimator, [X[i] for i in subset])
    expected = {m: [out[i] for i in subset] for m, out in full.items()}
    _assert_outputs_equal(expected, partial_out, f"{name}: subset of utterances")


def check_sequence_order_invariance(name, estimator):
    """Permuting the utterances permutes the outputs and changes nothing else."""
    X, y = make_check_data(estimator)
    _fit(estimator, X, y)
    full = _outputs(estimator, X)
    order = [3, 0, 7, 5, 1, 6, 2, 4]
    permuted = _outputs(estimator, [X[i] for i in order])
    expected = {m: [out[i] for i in order] for m, out in full.items()}
    _assert_outputs_equal(expected, permuted, f"{name}: permuted utterances")


def check_sequence_input_not_mutated(name, estimator):
    """Neither ``fit`` nor the output methods change the input arrays."""
    X, y = make_check_data(estimator)
    X_copy, y_copy = copy.deepcopy(X), copy.deepcopy(y)
    _fit(estimator, X, y)
    _outputs(estimator, X)
    for i, (a, b) in enumerate(zip(X, X_copy)):
        np.testing.assert_array_equal(a, b, err_msg=f"{name} changed X[{i}]")
    for i, (a, b) in enumerate(zip(y, y_copy)):
        np.testing.assert_array_equal(a, b, err_msg=f"{name} changed y[{i}]")


def check_sequence_n_features_in(name, estimator):
    """``n_features_in_`` is set in ``fit`` and a wrong column count is rejected."""
    X, y = make_check_data(estimator)
    if _takes_waveforms(estimator):
        return
    _fit(estimator, X, y)
    assert estimator.n_features_in_ == X[0].shape[1], f"{name}: n_features_in_"
    if not get_tags(estimator).requires_fit:
        return
    wrong = [np.hstack([x, x[:, :1]]) for x in X]
    for method in _OUTPUT_METHODS:
        if hasattr(estimator, method):
            _assert_raises_naming(
                getattr(estimator, method), wrong, "features", f"{name}.{method}"
            )


def check_sequence_unfitted(name, estimator):
    """Output methods of an unfitted estimator raise ``NotFittedError``."""
    if not get_tags(estimator).requires_fit:
        return
    X, _ = make_check_data(estimator)
    for method in _OUTPUT_METHODS:
        if hasattr(estimator, method):
            try:
                getattr(estimator, method)(X)
            except NotFittedError:
                continue
            raise AssertionError(f"{name}.{method} did not raise NotFittedError unfitted")


def check_sequence_nan_names_utterance(name, estimator):
    """A NaN in one utterance is rejected with an error that names that utterance."""
    X, y = make_check_data(estimator)
    X_bad = [x.copy() for x in X]
    X_bad[3][len(X_bad[3]) // 2] = np.nan
    _assert_raises_naming(partial(_fit, estimator, y=y), X_bad, "[3]", f"{name}.fit")
    _fit(estimator, X, y)
    for method in _OUTPUT_METHODS:
        if hasattr(estimator, method):
            _assert_raises_naming(getattr(estimator, method), X_bad, "[3]", f"{name}.{method}")


def _assert_raises_naming(func, X, fragment, what):
    try:
        func(X)
    except ValueError as err:
        assert fragment in str(err), f"{what}: the error does not mention {fragment!r}: {err}"
        return
    raise AssertionError(f"{what} accepted bad input without a ValueError")


_SEQUENCE_CHECKS = (
    check_sequence_fit_returns_self,
    check_sequence_fit_idempotent,
    check_sequence_pickle,
    check_sequence_clone,
    check_sequence_subset_invariance,
    check_sequence_order_invariance,
    check_sequence_input_not_mutated,
    check_sequence_n_features_in,
    check_sequence_unfitted,
    check_sequence_nan_names_utterance,
)


def sequence_checks(estimator, expected_failed_checks=None):
    """Yield the checks that apply to ``estimator``.

    Parameters
    ----------
    estimator : estimator instance
        Estimator to check.
    expected_failed_checks : dict, default=None
        A scikit-learn check's name -> the reason, for the checks of
        :func:`sklearn.utils.estimator_checks.check_estimator` the estimator is known to
        fail (frame-mode estimators only).

    Yields
    ------
    callable
        Check functions taking ``(name, estimator)``.

    Examples
    --------
    >>> from sklearn_headmotion import RandomHeadRegressor
    >>> from sklearn_headmotion.utils.estimator_checks import sequence_checks
    >>> estimator = RandomHeadRegressor(random_state=0)
    >>> for check in sequence_checks(estimator):  # doctest: +SKIP
    ...     check(estimator)
    """
    yield from _DATA_FREE_CHECKS
    input_tags = get_tags(estimator).input_tags
    if input_tags.two_d_array:
        yield partial(_check_with_sklearn, expected_failed_checks=expected_failed_checks or {})
    # Sequence estimators, and frame-level ones that also take collections (3-D tag).
    if input_tags.three_d_array or not input_tags.two_d_array:
        yield from _SEQUENCE_CHECKS


def _check_with_sklearn(name, estimator, *, expected_failed_checks):
    """scikit-learn's full check suite, for estimators that take plain 2-D arrays."""
    sk_checks.check_estimator(estimator, expected_failed_checks=expected_failed_checks)


def _check_name(check):
    return (check.func if isinstance(check, partial) else check).__name__


def check_sequence_estimator(estimator, *, expected_failed_checks=None):
    """Run every applicable check on ``estimator``; raise on the first failure.

    Parameters
    ----------
    estimator : estimator instance
        Estimator to check; it is cloned before every check.
    expected_failed_checks : dict, default=None
        See :func:`sequence_checks`.

    Examples
    --------
    >>> from sklearn_headmotion import DeltaStacker
    >>> check_sequence_estimator(DeltaStacker())
    """
    name = type(estimator).__name__
    for check in sequence_checks(estimator, expected_failed_checks):
        check(name, clone(estimator))


def parametrize_with_sequence_checks(estimators, *, expected_failed_checks=None):
    """Pytest decorator that runs every check of every estimator as its own test.

    Parameters
    ----------
    estimators : list of estimator instances
        Estimators to check.
    expected_failed_checks : callable, default=None
        Called with each estimator, returns its dict of expected scikit-learn check
        failures (see :func:`sequence_checks`), as in scikit-learn's
        ``parametrize_with_checks``.

    Returns
    -------
    decorator
        ``pytest.mark.parametrize("estimator, check", ...)``. The same instance is shared
        by all checks of an estimator: call ``check(name, clone(estimator))``.

    Examples
    --------
    >>> from sklearn.base import clone
    >>> from sklearn_headmotion import DeltaStacker
    >>> @parametrize_with_sequence_checks([DeltaStacker()])
    ... def test_common(estimator, check):
    ...     check(type(estimator).__name__, clone(estimator))
    """
    import pytest

    cases = [
        (est, check)
        for est in estimators
        for check in sequence_checks(
            est, expected_failed_checks(est) if expected_failed_checks else None
        )
    ]
    ids = [f"{type(est).__name__}-{_check_name(check)}" for est, check in cases]
    return pytest.mark.parametrize("estimator, check", cases, ids=ids)
