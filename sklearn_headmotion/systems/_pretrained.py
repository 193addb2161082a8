"""The built-in models of real speech: small fitted systems shipped as plain JSON.

A built-in model holds fitted parameters only (coefficients and summary statistics of
the training motion, never audio, pose, features or anything per frame), written as
JSON by :func:`write_pretrained` and read back by :func:`load_pretrained` into the
package's own estimators. Reading builds only the types in :data:`PRETRAINED_TYPES`
from their parameters and fitted attributes; nothing in the file can run code, and it
needs no optional package. ``scripts/build_pretrained.py`` rebuilds the files from the
real development recordings; ``docs/model_card.rst`` describes them.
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
    ``"energy-timed"`` (the timing rule), fitted on real talking-head recordings of
    26 speakers (see the documentation's model card). They need no training and no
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


#: The training data a built-in model may be fitted on, tried in turn: which
#: recordings (``"every recording"``, or ``"clips with pose"``: the tracked videos left
#: out) and the most seconds of one speaker (None: all of theirs). The one used is the
#: best by cross-validation by speaker inside the training recordings
#: (:func:`choose_training_data`).
TRAINING_DATA_CANDIDATES = tuple(
    (recordings, seconds)
    for recordings in ("every recording", "clips with pose")
    for seconds in (None, 20.0, 10.0)
)
#: Folds of speakers of that cross-validation.
SELECTION_FOLDS = 3


def training_data(corpus, recordings, max_seconds):
    """The clips of ``corpus`` a candidate of :data:`TRAINING_DATA_CANDIDATES` trains on.

    With ``"clips with pose"``, the tracked videos' clips (speakers ``videos/...``) are
    left out. A speaker with many clips (a news anchor's seven, a long video cut at
    pauses) would weigh in the fit as many speakers: their first clips are kept until
    the next would pass ``max_seconds`` (at least one clip each; None keeps them all).

    Parameters
    ----------
    corpus : Bunch
        ``audio``, ``head``, ``speakers``, ``sr`` and ``frame_rate``.
    recordings : {"every recording", "clips with pose"}
        Which recordings.
    max_seconds : float or None
        The most seconds of one speaker.

    Returns
    -------
    Bunch
        The same fields, of the clips kept.
    """
    kept, seconds = [], {}
    for i, speaker in enumerate(corpus.speakers):
        if recordings == "clips with pose" and speaker.startswith("videos/"):
            continue
        length = len(corpus.audio[i]) / corpus.sr
        if (
            max_seconds is None
            or speaker not in seconds
            or (seconds[speaker] + length <= max_seconds)
        ):
            kept.append(i)
            seconds[speaker] = seconds.get(speaker, 0.0) + length
    return clips_of(corpus, kept)


def clips_of(corpus, rows):
    """The clips ``rows`` of ``corpus`` (``audio``, ``head``, ``speakers``), with its rates."""
    return Bunch(
        audio=[corpus.audio[i] for i in rows],
        head=[corpus.head[i] for i in rows],
        speakers=[corpus.speakers[i] for i in rows],
        sr=corpus.sr,
        frame_rate=corpus.frame_rate,
    )


def _label(candidate):
    recordings, seconds = candidate
    return f"{recordings}, {'all' if seconds is None else f'{seconds:g} s'} per speaker"


def choose_training_data(corpus, *, candidates=TRAINING_DATA_CANDIDATES, random_state=0):
    """The training data that ``natural`` predicts unseen speakers best from.

    Cross-validation by speaker (:data:`SELECTION_FOLDS` folds) inside ``corpus``: for
    each candidate, ``natural`` is trained on :func:`training_data` of the other folds
    and predicts every clip of the held-out speakers (every kind of recording); the
    score is the speed synchrony (above chance) of all held-out clips. Ties go to the
    earlier candidate (more data).

    Parameters
    ----------
    corpus : Bunch
        ``audio``, ``head``, ``speakers``, ``sr`` and ``frame_rate``.
    candidates : sequence of (str, float or None), default=TRAINING_DATA_CANDIDATES
        ``(recordings, max_seconds)`` pairs, in order of preference.
    random_state : int, default=0
        Seeds the models.

    Returns
    -------
    chosen : tuple
        The candidate chosen.
    scores : dict
        Each candidate's label -> its cross-validated speed synchrony.
    """
    from sklearn.model_selection import GroupKFold

    from ..metrics import speed_synchrony

    speakers = np.asarray(corpus.speakers)
    folds = list(GroupKFold(n_splits=SELECTION_FOLDS).split(speakers, groups=speakers))
    scores = {}
    for candidate in candidates:
        predicted = [None] * len(speakers)
        for train, test in folds:
            data = training_data(clips_of(corpus, train), *candidate)
            system = train_system("natural", data, random_state=random_state)
            for i in test:
                predicted[i] = system.take(corpus.audio[i], frame_rate=corpus.frame_rate)
        synchrony = speed_synchrony(corpus.head, predicted, frame_rate=corpus.frame_rate)
        scores[_label(candidate)] = round(float(synchrony), 10)
    best = max(scores.values())
    chosen = next(c for c in candidates if scores[_label(c)] == best)
    return chosen, scores


def train_builtin(names, corpus, *, candidates=TRAINING_DATA_CANDIDATES, random_state=0):
    """Train built-in models as they are shipped: on the training data chosen by speaker.

    Parameters
    ----------
    names : list of str
        Built-in models (:data:`PRETRAINED`).
    corpus : Bunch
        ``audio``, ``head``, ``speakers``, ``sr`` and ``frame_rate``.
    candidates : sequence of (str, float or None), default=TRAINING_DATA_CANDIDATES
        The training data to choose from (:func:`choose_training_data`).
    random_state : int, default=0
        Seeds the models and the choice.

    Returns
    -------
    systems : dict of str to TrainedSystem
    choice : dict
        ``training_data`` (the candidate chosen by :func:`choose_training_data`),
        ``selection`` (each candidate's score), ``clips_used`` and ``speakers_used``.
    """
    chosen, scores = choose_training_data(corpus, candidates=candidates, random_state=random_state)
    data = training_data(corpus, *chosen)
    systems = {name: train_system(name, data, random_state=random_state) for name in names}
    choice = {
        "training_data": _label(chosen),
        "selection": scores,
        "clips_used": len(data.audio),
        "speakers_used": len(set(data.speakers)),
        "seconds_used": round(sum(len(a) for a in data.audio) / data.sr, 1),
    }
    return systems, choice


@validate_params(
    {
        "real_dev": [str, os.PathLike],
        "names": ["array-like", None],
        "videos": [str, os.PathLike, None],
    },
    prefer_skip_nested_validation=True,
)
def build_pretrained(real_dev, names=None, *, videos=None):
    """Fit the built-in models on the real development recordings, as they are shipped.

    Every recording is read (:func:`~sklearn_headmotion.datasets._development.
    load_development_recordings`), and the models are trained on the part of them
    that :func:`train_builtin` chooses by cross-validation by speaker.

    Parameters
    ----------
    real_dev : str or path-like
        The folder holding the clips with pose, ``hdtf_clips/`` and ``cnn_anchor/``.
    names : list of str, default=None
        Which built-in models (None: all of :data:`PRETRAINED`).
    videos : str or path-like, default=None
        The folder of the real development videos, tracked and added (needs the
        ``video`` extra); the shipped models are fitted with them.

    Returns
    -------
    systems : dict of str to TrainedSystem
    data : dict
        What was read (sources, clips, speakers, seconds), and the training data chosen
        from it with every candidate's score.
    """
    from ..datasets._development import load_development_recordings

    names = PRETRAINED if names is None else list(names)
    unknown = sorted(set(names) - set(PRETRAINED))
    if unknown:
        raise ValueError(f"{unknown} are not built-in models; they are {', '.join(PRETRAINED)}.")
    corpus = load_development_recordings(real_dev, videos, frame_rate=25.0)
    systems, choice = train_builtin(names, corpus)
    return systems, {**corpus.data, **choice}
