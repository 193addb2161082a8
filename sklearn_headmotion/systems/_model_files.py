"""Model files: what a ``.skops`` file may contain, and pickles only when asked.

A ``.skops`` file is read in two steps: skops lists the types that its schema names
without building any object; every name must be one of :data:`TRUSTED_TYPES` (exact
names, never prefixes: the trusted packages also hold functions that run code, such as
``numpy.testing._private.utils.runstring``); only then are the objects built. Types that
skops trusts on its own (scikit-learn's estimators, NumPy arrays, builtins) need no
entry. Any other file is a joblib pickle, which runs code as it loads: it is read only
with ``trust_pickle=True`` (``--trust-pickle`` on the command line).
"""

import os

from .._files import atomic_output
from ..exceptions import ModelFileError

__all__ = [
    "FORMER_TYPES",
    "SKOPS_SUFFIX",
    "TRUSTED_TYPES",
    "TYPE_ALIASES",
    "read_model_file",
    "write_model_file",
]

SKOPS_SUFFIX = ".skops"

#: Type paths of classes that have moved, as model files written before the move name
#: them -> where they are now (the old module keeps the names importable).
TYPE_ALIASES = {
    # 0.1.0.dev0: the rule and the learned timing model shared models/_timed.py.
    "sklearn_headmotion.models._timed.EnergyTimedRegressor": (
        "sklearn_headmotion.models._energy_timed.EnergyTimedRegressor"
    ),
    "sklearn_headmotion.models._timed.TimedMotionRegressor": (
        "sklearn_headmotion.models._timed_motion.TimedMotionRegressor"
    ),
}

#: Types that model files of earlier versions hold and today's no longer write (read as
#: they are): single-Gaussian HMM states were hmmlearn's own class before the E-step over
#: all segments at once (0.1.0.dev0, 2026-12-22).
FORMER_TYPES = frozenset({"hmmlearn.hmm.GaussianHMM"})

#: The types, beyond those skops trusts itself, that the package's model files hold:
#: what ``headmotion train`` writes for every named system (and the alternatives of
#: their parameters: single- and multi-Gaussian HMM states, the network's other
#: activations), and a ContextWindow before the network, as older files of mlp-context.
#: ``tests/systems/test_model_files.py`` checks the list against what is written.
TRUSTED_TYPES = frozenset(
    {
        "collections.deque",  # hmmlearn's convergence history
        "hmmlearn.base.ConvergenceMonitor",
        "sklearn_headmotion.features._audio.AudioFeatures",
        "sklearn_headmotion.features._context.ContextWindow",
        "sklearn_headmotion.features._deltas.DeltaStacker",
        "sklearn_headmotion.labelling.HeadMotionLabeller",
        "sklearn_headmotion.models._adam.Adam",  # a mini-batch network's optimizer state
        "sklearn_headmotion.models._hmm.TrajectoryHMMRegressor",
        "sklearn_headmotion.models._hmm_engine.CompositeHMM",
        "sklearn_headmotion.models._hmm_engine.FastGMMHMM",
        "sklearn_headmotion.models._hmm_engine.FastGaussianHMM",
        "sklearn_headmotion.models._mlp.MLPHeadRegressor",
        "sklearn_headmotion.models._network.ContextNetwork",
        "sklearn_headmotion.models._network.Network",
        "sklearn_headmotion.models._network._logistic",
        "sklearn_headmotion.models._network._logistic_derivative",
        "sklearn_headmotion.models._network._relu",
        "sklearn_headmotion.models._network._relu_derivative",
        "sklearn_headmotion.models._network._tanh",
        "sklearn_headmotion.models._network._tanh_derivative",
        "sklearn_headmotion.models._energy_timed.EnergyTimedRegressor",
        "sklearn_headmotion.models._timed_motion.TimedMotionRegressor",
        "sklearn_headmotion.models._random.RandomHeadRegressor",
    }
    | set(TYPE_ALIASES)
    | FORMER_TYPES
)


def _skops():
    try:
        import skops.io as sio
    except ImportError as err:
        raise ImportError(
            "reading and writing .skops model files needs skops: pip install "
            "'sklearn-headmotion[secure]'"
        ) from err
    return sio


def write_model_file(content, path, *, overwrite=False):
    """Write ``content`` as a model file, whole or not at all.

    Parameters
    ----------
    content : dict
        The model file's fields.
    path : str or path-like
        ``*.skops`` for a file others can load safely; any other name is a joblib pickle.
    overwrite : bool, default=False
        Replace an existing file.
    """
    sio = _skops() if os.fspath(path).endswith(SKOPS_SUFFIX) else None
    with atomic_output(path, overwrite=overwrite) as temporary:
        if sio is not None:
            sio.dump(content, temporary)
        else:
            import joblib

            joblib.dump(content, temporary)


def _read_skops(path):
    sio = _skops()
    try:
        named = sio.get_untrusted_types(file=path)
    except Exception as err:  # any failure to parse the schema: not a skops file
        raise ModelFileError(
            f"{path} is not a sklearn_headmotion model file ({err})", path=path
        ) from err
    refused = sorted(set(named) - TRUSTED_TYPES)
    if refused:
        raise ModelFileError(
            f"{path} names types that sklearn_headmotion's model files never contain: "
            f"{refused}; it is refused and nothing in it was loaded. Load it with "
            "skops.io.load(..., trusted=[...]) yourself only if you trust its source.",
            path=path,
        )
    try:
        return sio.load(path, trusted=named)
    except Exception as err:  # a damaged file whose schema parsed
        raise ModelFileError(
            f"{path} is a damaged model file ({type(err).__name__}: {err})", path=path
        ) from err


def read_model_file(path, *, trust_pickle=False):
    """Read a model file's content, refusing anything that could run code.

    Parameters
    ----------
    path : str or path-like
        A ``.skops`` file, or (with ``trust_pickle``) a joblib pickle.
    trust_pickle : bool, default=False
        Read a pickle, which runs code when loaded: only for files you made.

    Returns
    -------
    object
        The file's content (a dict for the package's model files).

    Raises
    ------
    ModelFileError
        A skops file naming an untrusted type, a pickle without ``trust_pickle``, or a
        file that is not a model file (a ``ValueError``, with the file's ``path``).
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"model file not found: {path}")
    if path.endswith(SKOPS_SUFFIX):
        return _read_skops(path)
    if not trust_pickle:
        raise ModelFileError(
            f"{path} is not a .skops file, so it is read as a pickle, which can run any "
            "code while it loads. Pass trust_pickle=True only for a file "
            "you made yourself; files to share should be .skops (headmotion train -o "
            "NAME.skops).",
            path=path,
        )
    import joblib

    try:
        return joblib.load(path)
    except Exception as err:  # any unpickling failure means: not one of our files
        raise ModelFileError(
            f"{path} is not a sklearn_headmotion model file ({err})", path=path
        ) from err
