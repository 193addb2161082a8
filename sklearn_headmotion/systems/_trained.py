"""A trained system: a fitted pipeline from speech to head motion, with its rates."""

import copy
import math
import os
from numbers import Integral, Real

import numpy as np
from sklearn.pipeline import Pipeline
from sklearn.utils import Bunch, check_random_state

from .._compat import StrOptions, validate_params
from .._version import __version__
from ..features import Resampler
from ..utils._parallel import N_JOBS
from ._model_files import read_model_file, write_model_file
from ._names import DEFAULT_TAKE_SEED, GLOBAL_VARIANCE_TWINS
from ._registry import FRAME_RATE, REGISTRY, make_features, make_system

__all__ = ["MODEL_FORMAT", "TrainedSystem", "train_system", "train_systems"]

#: The ``format`` field of the package's model files.
MODEL_FORMAT = "sklearn_headmotion.model/1"


def _positive(value, what, where):
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
        raise ValueError(f"{where}: {what} must be a positive number, got {value!r}")
    if value <= 0:
        raise ValueError(f"{where}: {what} must be positive, got {value!r}")
    return value


def _final_steps(pipeline):
    """The transforming steps of nested pipelines, and the estimator at their end."""
    steps, last = [], pipeline
    while isinstance(last, Pipeline):
        steps += [step for _, step in last.steps[:-1]]
        last = last.steps[-1][1]
    return steps, last


def _generating_step(pipeline, name):
    """The transforming steps before the estimator that draws takes, and that estimator."""
    steps, last = _final_steps(pipeline)
    if not hasattr(last, "sample"):
        raise ValueError(
            f"the system {name!r} ({type(last).__name__}) generates one trajectory, not "
            "takes: use predict, or a system that samples (natural, energy-timed, the HMM "
            "systems, mlp-context)"
        )
    return steps, last


class TrainedSystem:
    """A fitted system from speech to head motion, with its sample and frame rates.

    Parameters
    ----------
    pipeline : Pipeline
        Fitted: audio waveforms or files at ``sr`` -> head angles at ``frame_rate``
        (pitch, yaw, roll in degrees).
    name : str
        The named system it was built as (:data:`~sklearn_headmotion.SYSTEMS`), or any
        name of the user's.
    sr : int
        Sampling rate of the speech the pipeline takes.
    frame_rate : float, default=100.0
        Frames per second of the head motion it predicts.

    Examples
    --------
    >>> from sklearn_headmotion import make_talking_head_corpus
    >>> from sklearn_headmotion import train_system
    >>> corpus = make_talking_head_corpus(n_utterances=4, duration=(3, 4), random_state=0)
    >>> system = train_system("mean-pose", corpus)
    >>> [motion.shape for motion in system.predict(corpus.audio[:2], frame_rate=25)]
    [(101, 3), (100, 3)]
    """

    def __init__(self, pipeline, *, name, sr, frame_rate=FRAME_RATE):
        if not hasattr(pipeline, "predict"):
            raise ValueError(f"pipeline must be a fitted estimator, got {type(pipeline)!r}")
        if isinstance(sr, bool) or not isinstance(sr, Integral) or sr <= 0:
            raise ValueError(f"sr must be a positive whole number of samples/s, got {sr!r}")
        self.pipeline = pipeline
        self.name = str(name)
        self.sr = int(sr)
        self.frame_rate = float(_positive(frame_rate, "frame_rate", "TrainedSystem"))

    def __repr__(self):
        return f"TrainedSystem(name={self.name!r}, sr={self.sr}, frame_rate={self.frame_rate:g})"

    def predict(self, audio, *, frame_rate=None):
        """Head motion for each speech recording.

        Parameters
        ----------
        audio : str, path-like, 1-D array or list of them
            Audio files, or waveforms at ``sr``.
        frame_rate : float, default=None
            Frames per second of the output; None keeps the system's ``frame_rate``.

        Returns
        -------
        ndarray of shape (n_frames, 3) or list of them
            Pitch, yaw, roll in degrees: one array for one recording, a list for a list.

        Raises
        ------
        ValueError
            A recording that cannot be read or used, named by its index or path.
        """
        return self._per_recording(audio, frame_rate, lambda x: self.pipeline.predict([x])[0])

    def sample(self, audio, *, n_samples=1, random_state=None, frame_rate=None):
        """Several takes of head motion for each speech recording.

        Only systems that generate takes have them (``"natural"``, ``"energy-timed"``,
        the HMM systems, ``"mlp-context"``, the random baselines): each take moves at
        the moments the system's model says, in its own direction.

        Parameters
        ----------
        audio : str, path-like, 1-D array or list of them
            Audio files, or waveforms at ``sr``.
        n_samples : int, default=1
            Takes per recording.
        random_state : int, RandomState instance or None, default=None
            Seeds the takes: the same seed gives the same takes, None new ones.
        frame_rate : float, default=None
            Frames per second of the output; None keeps the system's ``frame_rate``.

        Returns
        -------
        ndarray of shape (n_samples, n_frames, 3) or list of them
            One array for one recording, a list for a list.

        Raises
        ------
        ValueError
            The system has no takes, or a recording cannot be read or used.
        """
        rng = check_random_state(random_state)
        steps, generator = _generating_step(self.pipeline, self.name)

        def takes(recording):
            X = [recording]
            for step in steps:
                X = step.transform(X)
            return generator.sample(X, n_samples=n_samples, random_state=rng)[0]

        return self._per_recording(audio, frame_rate, takes, stacked=True)

    def set_motion_scale(self, motion_scale):
        """Scale the motion of every later prediction and take (1 is the training motion's).

        Parameters
        ----------
        motion_scale : float
            Non-negative; for systems with that setting (``"natural"``).

        Returns
        -------
        self : TrainedSystem
            The system, changed in place.

        Raises
        ------
        ValueError
            The system has no motion scale, or the value is negative.
        """
        _, last = _final_steps(self.pipeline)
        if "motion_scale" not in last.get_params():
            raise ValueError(
                f"the system {self.name!r} ({type(last).__name__}) has no motion scale; "
                "'natural' has one"
            )
        last.set_params(motion_scale=motion_scale)._validate_params()
        return self

    def adapt(self, corpus, *, prior_seconds=30.0, random_state=0, cache=None):
        """A new system moved towards the speaker of ``corpus``; this one is the prior.

        The system's model adapts (:meth:`TimedMotionRegressor.adapt
        <sklearn_headmotion.TimedMotionRegressor.adapt>`): ``"natural"`` can, the paper's
        HMMs, the networks and the baselines cannot. 20-60 s of the speaker's speech with
        tracked head pose adapt well; under 5 s is an error.

        Parameters
        ----------
        corpus : Bunch
            ``audio`` (waveforms at ``sr``, or files), ``head`` and ``frame_rate``, as
            from :func:`~sklearn_headmotion.load_corpus`.
        prior_seconds : float, default=30.0
            The prior's strength, in seconds of adaptation data.
        random_state : int, RandomState instance or None, default=0
            Seeds the adaptation.
        cache : str or path-like, default=None
            A feature cache folder (see :func:`train_systems`), used where the system's
            features are :func:`~sklearn_headmotion.make_features`'s at 100 frames/s;
            None computes them in memory.

        Returns
        -------
        TrainedSystem
            The adapted system (this one is unchanged).

        Raises
        ------
        ValueError
            The system cannot adapt (the message names those that can), or the corpus
            is too short or does not match the system (named).
        """
        steps, last = _final_steps(self.pipeline)
        if not hasattr(last, "adapt"):
            able = [name for name in REGISTRY if hasattr(make_system(name), "adapt")]
            raise ValueError(
                f"the system {self.name!r} ({type(last).__name__}) cannot adapt to a speaker; "
                f"the systems that can: {', '.join(able)}"
            )
        X, y = self._features_and_motion(corpus, steps, cache)
        adapted = last.adapt(X, y, prior_seconds=prior_seconds, random_state=random_state)
        pipeline = copy.deepcopy(self.pipeline)
        inner = pipeline
        while isinstance(inner.steps[-1][1], Pipeline):
            inner = inner.steps[-1][1]
        inner.steps[-1] = (inner.steps[-1][0], adapted)
        return TrainedSystem(pipeline, name=self.name, sr=self.sr, frame_rate=self.frame_rate)

    def _features_and_motion(self, corpus, steps, cache):
        """The corpus's features by the system's own steps and its motion at its rate."""
        from ._corpus_cache import cache_corpus, own_features

        if cache is not None and self.frame_rate == FRAME_RATE and not own_features(self, corpus):
            cached = cache_corpus(corpus, cache)
            return cached.X, cached.y
        X = corpus.audio
        for step in steps:
            X = step.transform(X)
        resampler = Resampler(source_rate=corpus.frame_rate, target_rate=self.frame_rate)
        return X, resampler.fit_transform(corpus.head)

    def check_takes(self):
        """Raise a ValueError naming the system if it cannot draw takes (:meth:`sample`)."""
        _generating_step(self.pipeline, self.name)

    @property
    def draws_takes(self):
        """Whether the system draws takes (:meth:`sample`) rather than one prediction."""
        try:
            self.check_takes()
        except ValueError:
            return False
        return True

    def take(self, audio, *, random_state=None, frame_rate=None):
        """The motion to show for one recording: a take, or the one prediction.

        A system that samples gives the take of ``random_state``
        (:data:`DEFAULT_TAKE_SEED` when None), so the same speech always shows the same
        take; another gives its prediction, and a seed is then an error.

        Parameters
        ----------
        audio : str, path-like or 1-D array
            An audio file, or a waveform at ``sr``.
        random_state : int, default=None
            The take's seed; None for :data:`DEFAULT_TAKE_SEED`.
        frame_rate : float, default=None
            Frames per second of the output; None keeps the system's ``frame_rate``.

        Returns
        -------
        motion : ndarray of shape (n_frames, 3)
            Pitch, yaw, roll in degrees.

        Raises
        ------
        ValueError
            A seed for a system that does not sample, or a recording that cannot be
            read or used.
        """
        if not self.draws_takes:
            if random_state is not None:
                self.check_takes()  # names the system and those that sample
            return self.predict(audio, frame_rate=frame_rate)
        seed = DEFAULT_TAKE_SEED if random_state is None else random_state
        return self.sample(audio, random_state=seed, frame_rate=frame_rate)[0]

    def _per_recording(self, audio, frame_rate, one, stacked=False):
        """``one(recording)`` for each recording, errors named, resampled to ``frame_rate``."""
        single = isinstance(audio, (str, os.PathLike)) or (
            isinstance(audio, np.ndarray) and audio.ndim == 1
        )
        recordings = [audio] if single else list(audio)
        rate = self.frame_rate if frame_rate is None else frame_rate
        _positive(rate, "frame_rate", "sample" if stacked else "predict")
        motion = []
        for i, recording in enumerate(recordings):
            where = os.fspath(recording) if isinstance(recording, (str, os.PathLike)) else None
            try:
                motion.append(one(recording))
            except ValueError as err:
                raise ValueError(f"{where or f'audio[{i}]'}: {err}") from err
        if rate != self.frame_rate:
            resampler = Resampler(source_rate=self.frame_rate, target_rate=rate)
            if stacked:
                motion = [np.stack(resampler.fit_transform(list(m))) for m in motion]
            else:
                motion = resampler.fit_transform(motion)
        return motion[0] if single else motion

    def save(self, path, *, overwrite=False):
        """Write the system to a model file, whole or not at all.

        Parameters
        ----------
        path : str or path-like
            ``NAME.skops`` (loads safely anywhere; needs the ``secure`` extra), or any
            other name for a joblib pickle (load only your own).
        overwrite : bool, default=False
            Replace an existing file.

        Returns
        -------
        str
            The path written.
        """
        content = {
            "format": MODEL_FORMAT,
            "version": __version__,
            "model": self.name,
            "pipeline": self.pipeline,
            "sr": self.sr,
            "frame_rate": self.frame_rate,
        }
        write_model_file(content, path, overwrite=overwrite)
        return os.fspath(path)

    @classmethod
    def load(cls, path, *, trust_pickle=False):
        """Read a model file written by :meth:`save` or ``headmotion train``.

        Parameters
        ----------
        path : str or path-like
            A ``.skops`` file (only the package's types are built), or a pickle.
        trust_pickle : bool, default=False
            Read a pickle, which runs code as it loads: only for files you made.

        Returns
        -------
        system : TrainedSystem
            The system the file holds.

        Raises
        ------
        ValueError
            An untrusted type, a pickle without ``trust_pickle``, or a file whose
            fields are missing or wrong (named).
        """
        content = read_model_file(path, trust_pickle=trust_pickle)
        where = os.fspath(path)
        if not isinstance(content, dict) or content.get("format") != MODEL_FORMAT:
            raise ValueError(
                f"{where} is not a sklearn_headmotion model file (write one with "
                "'headmotion train' or TrainedSystem.save)"
            )
        missing = [k for k in ("pipeline", "sr", "frame_rate", "model") if k not in content]
        if missing:
            raise ValueError(f"{where}: the model file has no {', '.join(missing)}")
        if not hasattr(content["pipeline"], "predict"):
            raise ValueError(f"{where}: the model file's pipeline cannot predict")
        try:
            return cls(
                content["pipeline"],
                name=content["model"],
                sr=content["sr"],
                frame_rate=content["frame_rate"],
            )
        except ValueError as err:
            raise ValueError(f"{where}: {err}") from err


#: What :func:`train_system` and :func:`train_systems` both take besides the names.
_TRAINING_CONSTRAINTS = {
    "corpus": [Bunch],
    "random_state": ["random_state"],
    "n_jobs": N_JOBS,
    "quick": ["boolean"],
    "cache": [str, os.PathLike, None],
}


@validate_params(
    {"name": [StrOptions(set(REGISTRY))], **_TRAINING_CONSTRAINTS},
    prefer_skip_nested_validation=True,
)
def train_system(name, corpus, *, random_state=0, n_jobs=None, quick=False, cache=None):
    """Train a named system on a corpus: the features and the model in one pipeline.

    Parameters
    ----------
    name : str
        One of :data:`~sklearn_headmotion.SYSTEMS`.
    corpus : Bunch
        ``audio``, ``sr``, ``head`` and ``frame_rate``, as from
        :func:`~sklearn_headmotion.load_corpus` or
        :func:`~sklearn_headmotion.make_talking_head_corpus`.
    random_state : int, RandomState instance or None, default=0
        Seed of every random choice.
    n_jobs : int, default=None
        Parallel jobs for the features and the models that have them.
    quick : bool, default=False
        The system's small settings (see :func:`~sklearn_headmotion.make_system`).
    cache : str or path-like, default=None
        A feature cache folder (see :func:`train_systems`).

    Returns
    -------
    TrainedSystem
        Predicting head motion at 100 frames/s from speech at ``corpus.sr``.

    Examples
    --------
    >>> from sklearn_headmotion import make_talking_head_corpus as make_corpus
    >>> corpus = make_corpus(n_utterances=6, n_speakers=3, duration=(2, 3), random_state=0)
    >>> from sklearn_headmotion import train_system
    >>> system = train_system("energy-timed", corpus)
    >>> system.predict(corpus.audio[0]).shape[1]  # pitch, yaw, roll at 100 frames/s
    3
    """
    return train_systems(
        [name], corpus, random_state=random_state, n_jobs=n_jobs, quick=quick, cache=cache
    )[name]


@validate_params(
    {"names": [list, tuple], **_TRAINING_CONSTRAINTS}, prefer_skip_nested_validation=True
)
def train_systems(names, corpus, *, random_state=0, n_jobs=None, quick=False, cache=None):
    """Train several named systems on one corpus, computing its features once.

    A system generating with global variance whose twin is among ``names``
    (:data:`~sklearn_headmotion.systems.GLOBAL_VARIANCE_TWINS`) is its twin's fitted model
    predicting with ``global_variance="generation"``, as in the comparison.

    Parameters
    ----------
    names : sequence of str
        Names of :data:`~sklearn_headmotion.SYSTEMS`.
    corpus : Bunch
        As for :func:`train_system`.
    random_state : int, RandomState instance or None, default=0
        Seed of every random choice.
    n_jobs : int, default=None
        Parallel jobs for the features and the models that have them.
    quick : bool, default=False
        The systems' small settings.
    cache : str or path-like, default=None
        A feature cache folder: each utterance's features and motion are computed once
        into it (:func:`~sklearn_headmotion.systems.cache_corpus`, on ``n_jobs``
        workers) and read from it memory-mapped, so that a corpus loaded with
        ``lazy=True`` is never held in memory as audio. None computes them in memory.

    Returns
    -------
    dict
        Name -> :class:`TrainedSystem`, in the order of ``names``. With ``cache``, each
        has ``cache_summary`` (the folder, utterances computed and reused, bytes read).

    Examples
    --------
    >>> from sklearn_headmotion import make_talking_head_corpus as make_corpus
    >>> corpus = make_corpus(n_utterances=6, n_speakers=3, duration=(2, 3), random_state=0)
    >>> from sklearn_headmotion import train_systems
    >>> systems = train_systems(["mean-pose", "energy-timed"], corpus)  # features once
    >>> sorted(systems)
    ['energy-timed', 'mean-pose']
    """
    unknown = [name for name in names if name not in REGISTRY]
    if unknown or len(set(names)) != len(names):
        raise ValueError(
            f"names must be distinct names of SYSTEMS; got {list(names)}"
            + (f" ({unknown} are not systems)" if unknown else "")
        )
    features = make_features(sr=corpus.sr, n_jobs=n_jobs)
    summary = None
    if cache is None:
        X = features.fit_transform(corpus.audio)
        y = Resampler(source_rate=corpus.frame_rate, target_rate=FRAME_RATE).fit_transform(
            corpus.head
        )
    else:
        from ._corpus_cache import cache_corpus, cache_summary

        cached = cache_corpus(corpus, cache, n_jobs=n_jobs)
        X, y, summary = cached.X, cached.y, cache_summary(cached)
        features.fit(corpus.audio[:1])  # it learns nothing: one utterance fits it
    fitted = {}
    for name in names:
        twin = GLOBAL_VARIANCE_TWINS.get(name)
        if twin in names:
            continue
        model = make_system(name, random_state=random_state, n_jobs=n_jobs, quick=quick)
        fitted[name] = model.fit(X, y)
    for name in names:
        if name not in fitted:
            twin = fitted[GLOBAL_VARIANCE_TWINS[name]]
            fitted[name] = copy.copy(twin).set_params(global_variance="generation")
    systems = {
        name: TrainedSystem(
            Pipeline([*features.steps, ("model", fitted[name])]),
            name=name,
            sr=corpus.sr,
            frame_rate=FRAME_RATE,
        )
        for name in names
    }
    for system in systems.values():
        system.cache_summary = summary
    return systems
