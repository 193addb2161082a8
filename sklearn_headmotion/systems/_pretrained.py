"""The built-in models of real speech: small fitted systems shipped as plain JSON.

A built-in model holds fitted parameters only (coefficients and summary statistics of
the training motion, never audio, pose, features or anything per frame), written as
JSON by :func:`write_pretrained` and read back by :func:`load_pretrained` into the
package's own estimators. Reading builds only the types in :data:`PRETRAINED_TYPES`
from their parameters and fitted attributes; nothing in the file can run code, and it
needs no optional package. ``scripts/build_pretrained.py`` rebuilds the files from the
real development clips; ``docs/model_card.rst`` describes them.
"""

import importlib
import json
import os
from importlib import resources

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.utils import Bunch

from .._compat import validate_params
from .._files import atomic_output
from .._version import __version__
from ._model_files import TYPE_ALIASES
from ._trained import TrainedSystem, train_system

__all__ = [
    "PRETRAINED",
    "PRETRAINED_TYPES",
    "build_pretrained",
    "load_pretrained",
    "pretrained_document",
    "write_pretrained",
]

#: The built-in models, by name (the named systems they were trained as).
PRETRAINED = ("natural", "energy-timed")

#: The ``format`` field of a built-in model file.
PRETRAINED_FORMAT = "sklearn_headmotion.pretrained/1"

#: The only types a built-in model file may build (exact names).
PRETRAINED_TYPES = frozenset(
    {
        "sklearn.pipeline.Pipeline",
        "sklearn_headmotion.features._audio.AudioFeatures",
        "sklearn_headmotion.features._deltas.DeltaStacker",
        "sklearn_headmotion.models._energy_timed.EnergyTimedRegressor",
        "sklearn_headmotion.models._timed_motion.TimedMotionRegressor",
    }
)

#: The longest array a built-in model may hold: parameters, never frames.
MAX_ARRAY_SIZE = 300


def _type_name(obj):
    return f"{type(obj).__module__}.{type(obj).__qualname__}"


def _encode(value, where):
    """``value`` as JSON-ready data; estimators by their parameters and fitted state."""
    if isinstance(value, BaseEstimator):
        name = _type_name(value)
        if name not in PRETRAINED_TYPES:
            raise ValueError(f"{where}: {name} cannot be written as a built-in model.")
        params = value.get_params(deep=False)
        fitted = {k: v for k, v in vars(value).items() if k not in params}
        return {
            "estimator": name,
            "params": {k: _encode(v, f"{where}.{k}") for k, v in params.items()},
            "fitted": {k: _encode(v, f"{where}.{k}") for k, v in sorted(fitted.items())},
        }
    if isinstance(value, np.ndarray):
        if value.size > MAX_ARRAY_SIZE:
            raise ValueError(
                f"{where} has {value.size} values: a built-in model holds parameters only "
                f"(at most {MAX_ARRAY_SIZE} values an array), never per-frame data."
            )
        return {"array": value.tolist(), "dtype": str(value.dtype), "shape": list(value.shape)}
    if isinstance(value, tuple):
        return {"tuple": [_encode(v, f"{where}[{i}]") for i, v in enumerate(value)]}
    if isinstance(value, list):
        return [_encode(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise ValueError(f"{where}: a {type(value).__name__} cannot be written as a built-in model.")


def _decode(data, where):
    if isinstance(data, list):
        return [_decode(v, f"{where}[{i}]") for i, v in enumerate(data)]
    if not isinstance(data, dict):
        return data
    if "tuple" in data:
        return tuple(_decode(v, f"{where}[{i}]") for i, v in enumerate(data["tuple"]))
    if "array" in data:
        values = np.asarray(data["array"], dtype=np.dtype(data["dtype"]))
        if values.size > MAX_ARRAY_SIZE:
            raise ValueError(f"{where}: an array of {values.size} values; not a built-in model.")
        return values.reshape(data["shape"])
    if "estimator" in data:
        name = TYPE_ALIASES.get(data["estimator"], data["estimator"])  # a class that moved
        if name not in PRETRAINED_TYPES:
            raise ValueError(f"{where}: the type {name!r} is not built from a built-in model.")
        module, _, qualname = name.rpartition(".")
        cls = getattr(importlib.import_module(module), qualname)
        params = {k: _decode(v, f"{where}.{k}") for k, v in data["params"].items()}
        # A parameter that this scikit-learn version lacks is dropped when it is at its
        # default (None); any other is an error.
        known = set(cls._get_param_names())
        extra = {k: v for k, v in params.items() if k not in known}
        if any(v is not None for v in extra.values()):
            raise ValueError(f"{where}: {name} has no parameters {sorted(extra)} here.")
        estimator = cls(**{k: v for k, v in params.items() if k in known})
        for key, value in data["fitted"].items():
            setattr(estimator, key, _decode(value, f"{where}.{key}"))
        return estimator
    raise ValueError(f"{where}: an object with keys {sorted(data)} is not part of a model.")


def _library_versions():
    """The versions of the libraries whose arithmetic the fitted numbers depend on."""
    import scipy
    import sklearn

    return {
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "scikit-learn": sklearn.__version__,
    }


def pretrained_document(system, *, data):
    """The JSON document of a built-in model.

    Parameters
    ----------
    system : TrainedSystem
        A fitted system whose pipeline holds only :data:`PRETRAINED_TYPES`.
    data : dict
        What it was trained on (sources, clips, speakers, seconds): goes into the file.

    Returns
    -------
    dict
    """
    return {
        "format": PRETRAINED_FORMAT,
        "version": __version__,
        "built_with": _library_versions(),
        "model": system.name,
        "sr": system.sr,
        "frame_rate": system.frame_rate,
        "data": data,
        "pipeline": _encode(system.pipeline, system.name),
    }


def write_pretrained(system, path, *, data, overwrite=False):
    """Write a built-in model file (JSON), whole or not at all.

    Parameters
    ----------
    system : TrainedSystem
        The fitted system.
    path : str or path-like
        The file.
    data : dict
        What it was trained on.
    overwrite : bool, default=False
        Replace an existing file.

    Returns
    -------
    path : str
        Where the model was written.
    """
    text = json.dumps(pretrained_document(system, data=data), indent=1, sort_keys=True)
    with (
        atomic_output(path, overwrite=overwrite) as temporary,
        open(temporary, "w", encoding="utf-8") as handle,
    ):
        handle.write(text + "\n")
    return os.fspath(path)


def read_pretrained(document, where):
    """A :class:`TrainedSystem` from a built-in model's JSON document."""
    if not isinstance(document, dict) or document.get("format") != PRETRAINED_FORMAT:
        raise ValueError(f"{where} is not a sklearn_headmotion built-in model file.")
    pipeline = _decode(document["pipeline"], document["model"])
    return TrainedSystem(
        pipeline, name=document["model"], sr=document["sr"], frame_rate=document["frame_rate"]
    )


@validate_params({"name": [str]}, prefer_skip_nested_validation=True)
def load_pretrained(name):
    """A built-in model of real speech, ready to predict from any voice.

    ``"natural"`` (speech-timed motion with a person's amplitude and rhythm) and
    ``"energy-timed"`` (the timing rule), fitted on 20 real talking-head clips of 14
    speakers (see the documentation's model card). They need no training and no
    optional package.

    Parameters
    ----------
    name : str
        One of :data:`PRETRAINED`.

    Returns
    -------
    TrainedSystem
        Predicting head motion at 100 frames/s from speech at 16 kHz (files at other
        rates are resampled).

    Raises
    ------
    ValueError
        ``name`` is not a built-in model; the message lists them.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import load_pretrained
    >>> system = load_pretrained("natural")
    >>> speech = np.random.default_rng(0).uniform(-0.1, 0.1, 32000)  # 2 s at 16 kHz
    >>> system.predict(speech, frame_rate=25).shape
    (51, 3)
    """
    if name not in PRETRAINED:
        raise ValueError(
            f"{name!r} is not a built-in model (nor a model file); the built-in models "
            f"are {', '.join(PRETRAINED)}."
        )
    where = f"the built-in model {name!r}"
    text = resources.files(__package__).joinpath("pretrained", f"{name}.json").read_text()
    return read_pretrained(json.loads(text), where)


@validate_params(
    {"real_dev": [str, os.PathLike], "names": ["array-like", None]},
    prefer_skip_nested_validation=True,
)
def build_pretrained(real_dev, names=None):
    """Fit the built-in models on the real development clips, as they are shipped.

    Parameters
    ----------
    real_dev : str or path-like
        The folder holding ``hdtf_clips/`` and ``cnn_anchor/``.
    names : list of str, default=None
        Which built-in models (None: all of :data:`PRETRAINED`).

    Returns
    -------
    systems : dict of str to TrainedSystem
    data : dict
        What they were trained on: sources, clips, speakers, seconds.
    """
    from ..datasets import load_corpus

    parts = {
        folder: load_corpus(os.path.join(real_dev, folder), frame_rate=25, center="utterance")
        for folder in ("hdtf_clips", "cnn_anchor")
    }
    corpus = Bunch(
        audio=[a for part in parts.values() for a in part.audio],
        head=[h for part in parts.values() for h in part.head],
        sr=16000,
        frame_rate=25.0,
    )
    speakers = {f"{folder}/{s}" for folder, part in parts.items() for s in part.speakers}
    data = {
        "folders": {folder: len(part.audio) for folder, part in parts.items()},
        "clips": len(corpus.audio),
        "speakers": len(speakers),
        "seconds": round(sum(len(a) for a in corpus.audio) / corpus.sr, 1),
        "frame_rate": corpus.frame_rate,
        "center": "utterance",
    }
    names = PRETRAINED if names is None else list(names)
    unknown = sorted(set(names) - set(PRETRAINED))
    if unknown:
        raise ValueError(f"{unknown} are not built-in models; they are {', '.join(PRETRAINED)}.")
    systems = {name: train_system(name, corpus, random_state=0) for name in names}
    return systems, data
