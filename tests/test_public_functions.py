"""Every public function and estimator validates its parameters with one mechanism.

In the spirit of scikit-learn's ``sklearn/tests/test_public_functions.py``: functions
listed in an ``__all__`` of the package are wrapped by ``validate_params`` with a
constraint for every parameter, and a value of the wrong type for any parameter raises
``InvalidParameterError`` naming it; estimators declare ``_parameter_constraints`` for
every constructor parameter.
"""

import importlib
import inspect

import pytest
from sklearn.utils._param_validation import (
    InvalidParameterError,
    generate_invalid_param_val,
    generate_valid_param,
    make_constraint,
)

from sklearn_headmotion.utils.estimator_checks import all_estimators

PUBLIC_MODULES = [
    "sklearn_headmotion",
    "sklearn_headmotion.comparison",
    "sklearn_headmotion.datasets",
    "sklearn_headmotion.features",
    "sklearn_headmotion.labelling",
    "sklearn_headmotion.metrics",
    "sklearn_headmotion.models",
    "sklearn_headmotion.streaming",
    "sklearn_headmotion.systems",
    "sklearn_headmotion.utils",
    "sklearn_headmotion.visualization",
]


def _public_functions():
    found = {}
    for module_name in PUBLIC_MODULES:
        module = importlib.import_module(module_name)
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.isfunction(obj):
                found[f"{obj.__module__}.{obj.__qualname__}"] = obj
    return sorted(found.items())


PUBLIC_FUNCTIONS = _public_functions()


def test_the_walk_finds_the_functions():
    names = {name.rsplit(".", 1)[1] for name, _ in PUBLIC_FUNCTIONS}
    assert {"canonical_correlation", "mlpg", "load_corpus", "write_head_csv"} <= names


@pytest.mark.parametrize("name, func", PUBLIC_FUNCTIONS, ids=[n for n, _ in PUBLIC_FUNCTIONS])
def test_public_function_validates_every_parameter(name, func):
    constraints = getattr(func, "_skl_parameter_constraints", None)
    assert constraints is not None, f"{name} is not decorated with validate_params"
    params = [
        p.name
        for p in inspect.signature(func).parameters.values()
        if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
    ]
    missing = set(params) - set(constraints)
    assert not missing, f"{name} has no constraint for {sorted(missing)}"


class _NotAnything:
    """A value no constraint accepts (not array-like, not a number, not a string)."""


def _invalid_value(constraints):
    """A value outside every constraint: out of an interval's range, or of no type."""
    made = [make_constraint(c) for c in constraints]
    for c in made:
        try:
            value = generate_invalid_param_val(c)
        except NotImplementedError:
            continue
        if not any(other.is_satisfied_by(value) for other in made):
            return value
    return _NotAnything()


@pytest.mark.parametrize("name, func", PUBLIC_FUNCTIONS, ids=[n for n, _ in PUBLIC_FUNCTIONS])
def test_public_function_rejects_a_wrong_value_by_name(name, func):
    constraints = func._skl_parameter_constraints
    required = {
        p.name: generate_valid_param(make_constraint(constraints[p.name][0]))
        for p in inspect.signature(func).parameters.values()
        if p.default is p.empty and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
    }
    for param, param_constraints in constraints.items():
        made = [make_constraint(c) for c in param_constraints]
        bad = _invalid_value(param_constraints)
        if any(c.is_satisfied_by(bad) for c in made):
            continue  # a parameter that accepts anything: nothing to reject
        with pytest.raises(InvalidParameterError, match=f"'{param}' parameter"):
            func(**{**required, param: bad})


@pytest.mark.parametrize("name, cls", all_estimators(), ids=[n for n, _ in all_estimators()])
def test_estimator_constrains_every_parameter(name, cls):
    params = [p for p in inspect.signature(cls.__init__).parameters if p != "self"]
    missing = set(params) - set(getattr(cls, "_parameter_constraints", {}))
    assert not missing, f"{name} has no constraint for {sorted(missing)}"


@pytest.mark.parametrize("name, cls", all_estimators(), ids=[n for n, _ in all_estimators()])
def test_estimator_init_is_keyword_only(name, cls):
    kinds = {p.name: p.kind for p in inspect.signature(cls.__init__).parameters.values()}
    kinds.pop("self")
    # As scikit-learn's meta-estimators, a wrapped estimator may come first positionally.
    kinds.pop("estimator", None)
    positional = [p for p, kind in kinds.items() if kind != inspect.Parameter.KEYWORD_ONLY]
    assert not positional, f"{name} takes {positional} positionally"
