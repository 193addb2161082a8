"""The one place that imports scikit-learn's private modules and names.

scikit-learn does not promise to keep them; when a release moves one, this file is the
only one to change. Everything here is what the package uses, under its own name.
"""

from sklearn.base import _fit_context
from sklearn.utils import _safe_indexing
from sklearn.utils._available_if import available_if
from sklearn.utils._param_validation import (
    HasMethods,
    Interval,
    Options,
    StrOptions,
    validate_params,
)
from sklearn.utils.validation import _num_samples

__all__ = [
    "HasMethods",
    "Interval",
    "Options",
    "StrOptions",
    "_fit_context",
    "_num_samples",
    "_safe_indexing",
    "available_if",
    "validate_params",
]
