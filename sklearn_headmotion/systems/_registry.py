"""Named systems: the configurations that ``headmotion compare`` scores, built by name.

Every system is an unfitted estimator (or pipeline) that takes the paper's 42 audio
dimensions at 100 frames/s as ``X`` (:func:`make_features`: AudioFeatures followed by
DeltaStacker(order=2)) and head angles at 100 frames/s as ``y``. The comparison, the
command line and the benchmarks all build their systems here, so a name means one
configuration everywhere.
"""

from collections.abc import Callable
from dataclasses import dataclass
from numbers import Integral, Real

import numpy as np
from sklearn.pipeline import make_pipeline

from .._compat import Interval, StrOptions, validate_params
from ..features import AudioFeatures, DeltaStacker
from ..labelling import HeadMotionLabeller
from ..models import (
    EnergyTimedRegressor,
    MLPHeadRegressor,
    RandomHeadRegressor,
    TimedMotionRegressor,
    TrajectoryHMMRegressor,
)
from ..models._loudness import PAPER_ENERGY_COLUMN
from ..utils._parallel import N_JOBS
from ._names import NAMED_SYSTEMS

__all__ = [
    "FRAME_RATE",
    "REGISTRY",
    "SystemSpec",
    "make_features",
    "make_system",
    "paper_stream_weights",
    "paper_voicing_columns",
]

#: Frames per second of the features and of the head motion every system models.
FRAME_RATE = 100.0


#: Recognition settings of the HMM systems: Gaussians per state, audio weight and the
#: stream weights (MFCC, energy, F0). Chosen by 3-fold cross-validation on the 133
#: training sentences of the default synthetic corpus (best held-out Cohen's kappa),
#: never on its test sentences; ``benchmarks/bench_recognition.py`` reproduces the choice.
RECOGNITION_SETTINGS = {
    "graf4": {"n_mix": 1, "audio_weight": 0.3, "streams": (0.05, 0.5, 2.0)},
    "fine6": {"n_mix": 1, "audio_weight": 0.03, "streams": (0.1, 1.0, 3.0)},
    "kmeans8": {"n_mix": 1, "audio_weight": 0.1, "streams": (0.0, 1.0, 1.0)},
}


def _hmm(scheme, n_clusters=None, global_variance=None):
    def build(random_state, n_jobs, quick):
        chosen = RECOGNITION_SETTINGS["kmeans8" if n_clusters else scheme]
        mfcc, energy, f0 = chosen["streams"]
        labeller = HeadMotionLabeller(
            scheme="kmeans" if n_clusters else scheme,
            n_clusters=n_clusters or 8,
            frame_rate=FRAME_RATE,
            random_state=random_state,
        )
        settings = {"n_states": 5, "max_iter": 3} if quick else {"n_states": 7, "max_iter": 10}
        return TrajectoryHMMRegressor(
            labeller=labeller,
            n_mix=chosen["n_mix"],
            audio_weight=chosen["audio_weight"],
            stream_weights=paper_stream_weights(mfcc=mfcc, energy=energy, f0=f0),
            drop_empty_classes=True,
            global_variance=global_variance,
            n_jobs=n_jobs,
            random_state=random_state,
            **settings,
        )

    return build


def _mlp_paper(random_state, n_jobs, quick):
    settings = {"hidden_layer_size": 20, "max_iter": 100} if quick else {}
    return MLPHeadRegressor(random_state=random_state, n_jobs=n_jobs, **settings)


def _mlp_context(random_state, n_jobs, quick):
    """The network with 250 ms of context either side, generating trajectories.

    It reads 12 principal components of each frame's 42 features: the fewest that cost
    no accuracy against all 42 (neither a higher MSE nor a lower CCA beyond the paired
    95% interval), by cross-validation inside the synthetic corpus's training sentences
    and leave-one-speaker-out on the real development clips, and 0.43-0.46 of the epoch's
    time (``benchmarks/bench_context.py``). It stops after 15 epochs without a better
    validation score: the shortest patience of 20, 15 and 10 that costs no accuracy by
    the same rule and data, measured while it trained by SCG
    (``benchmarks/bench_stopping.py``). It trains by Adam over
    mini-batches of 512 frames at a rate of 0.001, not by full-batch SCG: the fastest
    of the candidate settings with no figure worse than SCG's in the synthetic training
    sentences, and no figure worse on the test sentences or the real clips either
    (``benchmarks/bench_context_solver.py``).
    """
    settings = {"hidden_layer_size": 20, "max_iter": 100} if quick else {}
    return MLPHeadRegressor(
        solver="adam",
        batch_size=512,
        learning_rate_init=0.001,
        output="trajectory",
        context_width=5,
        context_step=5,
        context_components=12,
        n_iter_no_change=15,
        random_state=random_state,
        n_jobs=n_jobs,
        **settings,
    )


def _mlp_context_gv(random_state, n_jobs, quick):
    return _mlp_context(random_state, n_jobs, quick).set_params(global_variance="generation")


def _timed(random_state, n_jobs, quick):
    return TimedMotionRegressor(energy_column=PAPER_ENERGY_COLUMN, random_state=random_state)


def _energy_timed(random_state, n_jobs, quick):
    return EnergyTimedRegressor(energy_column=PAPER_ENERGY_COLUMN, random_state=random_state)


def _baseline(strategy):
    def build(random_state, n_jobs, quick):
        return RandomHeadRegressor(strategy=strategy, random_state=random_state)

    return build


@dataclass(frozen=True)
class SystemSpec:
    """One named system: how reports call it, what it is, how to build it.

    Its fields are its parameters and its attributes.

    Parameters
    ----------
    name : str
        The name :func:`make_system` takes (``"natural"``).
    label : str
        Its label in reports and tables.
    description : str
        One line for ``--help`` and the documentation.
    build : callable
        ``build(random_state, n_jobs, quick)`` -> unfitted estimator.

    Examples
    --------
    >>> from sklearn_headmotion.systems import REGISTRY
    >>> spec = REGISTRY["natural"]
    >>> spec.name, type(spec).__name__
    ('natural', 'SystemSpec')
    """

    name: str
    label: str
    description: str
    build: Callable


#: How each named system is built: name -> ``build(random_state, n_jobs, quick)``.
_BUILDERS = {
    "hmm-graf4": _hmm("graf4"),
    "hmm-fine6": _hmm("fine6"),
    "hmm-kmeans8": _hmm(None, 8),
    "hmm-graf4-gv": _hmm("graf4", global_variance="generation"),
    "hmm-fine6-gv": _hmm("fine6", global_variance="generation"),
    "hmm-kmeans8-gv": _hmm(None, 8, global_variance="generation"),
    "mlp-paper": _mlp_paper,
    "mlp-context": _mlp_context,
    "mlp-context-gv": _mlp_context_gv,
    "natural": _timed,
    "random-uniform": _baseline("uniform"),
    "random-smooth": _baseline("smooth"),
    "energy-timed": _energy_timed,
    "mean-pose": _baseline("mean"),
}

#: Name -> :class:`SystemSpec` of every named system, in the order of the reports.
REGISTRY = {
    name: SystemSpec(name, label, description, _BUILDERS[name])
    for name, label, description in NAMED_SYSTEMS
}


@validate_params(
    {
        "name": [StrOptions(set(REGISTRY))],
        "random_state": ["random_state"],
        "n_jobs": N_JOBS,
        "quick": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def make_system(name, *, random_state=None, n_jobs=None, quick=False):
    """Build one of the named systems as an unfitted estimator.

    Parameters
    ----------
    name : str
        One of :data:`SYSTEMS`: ``"hmm-graf4"``, ``"hmm-fine6"``, ``"hmm-kmeans8"``
        (the paper's trajectory HMMs, with the recognition settings of
        :data:`RECOGNITION_SETTINGS`), ``"hmm-graf4-gv"``, ``"hmm-fine6-gv"``,
        ``"hmm-kmeans8-gv"`` (the same HMMs generating with global variance, as HTS
        does), ``"mlp-paper"`` (the paper's network), ``"mlp-context"`` (the network
        with context and trajectory output: the lowest MSE), ``"mlp-context-gv"`` (the
        same, generating with global variance), ``"natural"``
        (:class:`~sklearn_headmotion.TimedMotionRegressor`: speed timed by the speech,
        direction sampled; the configuration for avatars),
        ``"energy-timed"`` (the timing rule to beat), ``"random-uniform"``,
        ``"random-smooth"``, ``"mean-pose"`` (baselines).
    random_state : int, RandomState instance or None, default=None
        Seed of every random choice of the system.
    n_jobs : int, default=None
        Parallel jobs where the system has them (the HMMs train their classes in
        processes, the networks compute their epochs on threads).
    quick : bool, default=False
        Small settings for a fast check (fewer states, iterations and units).

    Returns
    -------
    estimator
        Unfitted; ``fit(X, y)`` takes :func:`make_features` output and head angles at
        100 frames/s.

    Examples
    --------
    >>> from sklearn_headmotion import make_system
    >>> make_system("mean-pose")
    RandomHeadRegressor(strategy='mean')
    """
    return REGISTRY[name].build(random_state, n_jobs, quick)


@validate_params(
    {
        "sr": [Interval(Integral, 1, None, closed="left")],
        "include_voicing": ["boolean"],
        "n_jobs": N_JOBS,
    },
    prefer_skip_nested_validation=True,
)
def make_features(*, sr=16000, include_voicing=False, n_jobs=None):
    """The paper's audio front end: 42 dimensions at 100 frames/s.

    Parameters
    ----------
    sr : int, default=16000
        Sampling rate of the waveforms.
    include_voicing : bool, default=False
        Add AudioFeatures' voicing probability after log F0 (45 dimensions), for
        voicing-aware F0 in :class:`~sklearn_headmotion.TrajectoryHMMRegressor` (see
        :func:`paper_voicing_columns`). The named systems take the 42 without it.
    n_jobs : int, default=None
        Utterances processed in parallel.

    Returns
    -------
    Pipeline
        ``AudioFeatures(sr=sr)`` followed by ``DeltaStacker(order=2)``.

    Examples
    --------
    >>> from sklearn_headmotion import make_features
    >>> [name for name, _ in make_features().steps]
    ['audiofeatures', 'deltastacker']
    """
    return make_pipeline(
        AudioFeatures(
            sr=sr, frame_rate=FRAME_RATE, include_voicing=include_voicing, n_jobs=n_jobs
        ),
        DeltaStacker(order=2),
    )


@validate_params(
    {
        "mfcc": [Interval(Real, 0, None, closed="left")],
        "energy": [Interval(Real, 0, None, closed="left")],
        "f0": [Interval(Real, 0, None, closed="left")],
        "voicing": [Interval(Real, 0, None, closed="left"), None],
        "n_mfcc": [Interval(Integral, 1, None, closed="left")],
    },
    prefer_skip_nested_validation=True,
)
def paper_stream_weights(*, mfcc=1.0, energy=1.0, f0=1.0, voicing=None, n_mfcc=12):
    """Per-column recognition weights for the features of :func:`make_features`.

    The columns are the ``n_mfcc`` cepstra, log energy and log F0 (and the voicing
    probability with ``include_voicing``), followed by their deltas and delta-deltas;
    each stream (MFCC, energy, F0, voicing, each with its dynamic features) gets one
    weight, as in an HTS recognizer's stream weights.

    Parameters
    ----------
    mfcc, energy, f0 : float, default=1.0
        Weight of each stream's log-likelihood.
    voicing : float, default=None
        Weight of the voicing stream, for ``make_features(include_voicing=True)``; None
        for the 42 features without it.
    n_mfcc : int, default=12
        Number of cepstra (AudioFeatures' ``n_mfcc``).

    Returns
    -------
    ndarray of shape (3 * (n_mfcc + 2),) or (3 * (n_mfcc + 3),)
        For ``TrajectoryHMMRegressor(stream_weights=...)``.

    Examples
    --------
    >>> from sklearn_headmotion import paper_stream_weights
    >>> paper_stream_weights(mfcc=0.1, energy=1.0, f0=2.0, n_mfcc=2).tolist()
    [0.1, 0.1, 1.0, 2.0, 0.1, 0.1, 1.0, 2.0, 0.1, 0.1, 1.0, 2.0]
    """
    static = [mfcc] * n_mfcc + [energy, f0] + ([] if voicing is None else [voicing])
    return np.tile(np.array(static, dtype=np.float64), 3)


@validate_params(
    {"n_mfcc": [Interval(Integral, 1, None, closed="left")]}, prefer_skip_nested_validation=True
)
def paper_voicing_columns(*, n_mfcc=12):
    """The F0 and voicing columns of ``make_features(include_voicing=True)``.

    Parameters
    ----------
    n_mfcc : int, default=12
        Number of cepstra (AudioFeatures' ``n_mfcc``).

    Returns
    -------
    dict
        ``f0_columns`` (log F0 and its two deltas) and ``voicing_column``, for
        ``TrajectoryHMMRegressor(**paper_voicing_columns())``.

    Examples
    --------
    >>> from sklearn_headmotion import paper_voicing_columns
    >>> paper_voicing_columns()
    {'f0_columns': [13, 28, 43], 'voicing_column': 14}
    """
    n_static = n_mfcc + 3
    f0 = n_mfcc + 1
    return {"f0_columns": [f0, f0 + n_static, f0 + 2 * n_static], "voicing_column": f0 + 1}
