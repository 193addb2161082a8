"""Features computed file by file, in parallel, into entries of the package's cache."""

import functools
import os
from pathlib import Path

import joblib
import numpy as np
from joblib import delayed
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.pipeline import Pipeline
from sklearn.utils.validation import check_is_fitted

from .._compat import HasMethods, validate_params
from .._disk_cache import DiskCache, entry_key, identity
from .._sequences import LazyRecordings
from ..utils._parallel import N_JOBS, run_parallel
from ._audio import AudioFeatures
from ._context import ContextWindow
from ._deltas import DeltaStacker
from ._resample import Resampler

# Transformers that treat every utterance on its own, with nothing learned in fit: they
# may be fitted on one utterance as well as on all.
_PER_UTTERANCE = (AudioFeatures, DeltaStacker, ContextWindow, Resampler)


def _steps(transformer):
    """The transformer's steps, nested pipelines flattened."""
    if isinstance(transformer, Pipeline):
        return [
            inner
            for _, step in transformer.steps
            if step not in (None, "passthrough")
            for inner in _steps(step)
        ]
    return [transformer]


def _ready(transformer, first):
    """The transformer fitted: as given, or fitted on one utterance if that is all it needs."""
    try:
        check_is_fitted(transformer)
        return transformer
    except NotFittedError:
        pass
    stateful = [type(s).__name__ for s in _steps(transformer) if not isinstance(s, _PER_UTTERANCE)]
    if stateful:
        raise ValueError(
            f"cached_features computes every utterance on its own, and {stateful} would "
            "learn from the data in fit: fit the transformer on the corpus first, or cache "
            "only the per-utterance steps (AudioFeatures, DeltaStacker, ContextWindow, "
            "Resampler) and apply the others afterwards."
        )
    return clone(transformer).fit(first)


def _loader_id(loader):
    """A loader by its function's name and its options: the same in every process.

    (A function's ``repr`` holds its address in memory, which differs from run to run.)
    """
    if isinstance(loader, functools.partial):
        options = repr((loader.args, sorted(loader.keywords.items())))
        return f"{_loader_id(loader.func)}{options}"
    name = getattr(loader, "__qualname__", type(loader).__qualname__)
    return f"{getattr(loader, '__module__', '')}.{name}"


def _source_id(X, i):
    """What identifies utterance ``i``'s input (its files, or its data) for the cache."""
    if isinstance(X, LazyRecordings):
        key = X.keys[i]
        parts = key if isinstance(key, tuple) else (key,)
        return _loader_id(X.loader) + "|".join(identity(part) for part in parts)
    item = X[i]
    if isinstance(item, (str, os.PathLike)) and not os.path.isfile(item):
        raise FileNotFoundError(f"X[{i}]: audio file not found: {os.fspath(item)!r}.")
    return identity(item)


#: Bytes of input (audio files or arrays) computed by one task: many short utterances
#: share a task, so that what every call costs besides the features themselves
#: (validating the parameters, limiting the threads, a task's dispatch) is paid once
#: for them; a long one has a task of its own.
_TASK_BYTES = 4 * 2**20


def _input_bytes(X, i):
    """The size of utterance ``i``'s input: its files (the parts of its key that are
    files), or its array."""
    item = X.keys[i] if isinstance(X, LazyRecordings) else X[i]
    parts = item if isinstance(item, tuple) else (item,)
    return sum(_file_size(p) if isinstance(p, (str, os.PathLike)) else np.asarray(p).nbytes
               for p in parts)  # fmt: skip


def _file_size(path):
    """The size of the file ``path``; 0 for a name that is not a file (an id)."""
    try:
        return os.path.getsize(path)
    except OSError:
        return 0


def runs_by_input_size(X, indices):
    """``indices`` in runs of at most :data:`_TASK_BYTES` of input (one at least)."""
    runs, size = [], 0
    for i in indices:
        n_bytes = _input_bytes(X, i)
        if not runs or size + n_bytes > _TASK_BYTES:
            runs.append([])
            size = 0
        runs[-1].append(i)
        size += n_bytes
    return runs


def _some(X, indices):
    return X.subset(indices) if isinstance(X, LazyRecordings) else [X[i] for i in indices]


def computed_together(compute, collection, subset, names, errors):
    """``compute(collection)`` (a list, one result per item) in one call; where it
    raises one of ``errors``, each item on its own, so that the error names the item
    that fails (``names[j]``, the item ``subset(collection, [j])``).
    """
    try:
        return compute(collection)
    except errors:
        results = []
        for j, name in enumerate(names):
            try:
                results += compute(subset(collection, [j]))
            except errors as err:
                raise type(err)(f"{name}: {err}") from err
        return results


def _compute_some(transformer, items, cache, keys, indices):
    """Features of some utterances (a collection; ``indices`` their places in ``X``)
    into their entries of ``cache`` (an error names the utterance by its place)."""
    names = [f"utterance X[{i}]" for i in indices]
    features = computed_together(
        transformer.transform, items, _some, names, (ValueError, TypeError, OSError)
    )
    for key, one in zip(keys, features):
        cache.write(key, {"features": np.asarray(one, dtype=np.float64)})
    return len(keys)


def _settings_key(transformer):
    """The parameters of every step, and the fitted state of the steps that learn.

    A per-utterance step is what its parameters say; any other step (a fitted scaler, a
    PCA) is keyed by its fitted state too, so that refitting it gives new cache files.
    """
    key = repr(sorted(transformer.get_params(deep=True).items()))
    learned = [joblib.hash(s) for s in _steps(transformer) if not isinstance(s, _PER_UTTERANCE)]
    return key + "|" + ",".join(learned)


def _not_features(array):
    """None for a feature matrix, else what the array is."""
    if array.ndim == 2 and array.dtype == np.float64 and len(array):
        return None
    return f"an array of shape {array.shape} and dtype {array.dtype}"


@validate_params(
    {
        "transformer": [HasMethods(["transform"])],
        "X": ["array-like", LazyRecordings],
        "directory": [str, os.PathLike],
        "n_jobs": N_JOBS,
        "verbose": ["verbose"],
    },
    prefer_skip_nested_validation=True,
)
def cached_features(transformer, X, directory, *, n_jobs=None, verbose=0):
    """Compute features utterance by utterance into a cache, and read them lazily.

    Each utterance's features are computed on its own, in parallel (joblib, so on a Dask
    cluster inside :func:`~sklearn_headmotion.utils.dask_backend`), and saved as one
    entry of the cache (a file) named by a hash of the input (a file's content, or an
    array's bytes),
    of the transformer's parameters and of the fitted state of its steps that learn in
    fit; files already in the cache are not computed again, and a damaged one
    (truncated, empty, not a feature matrix, data that fail its checksum) is computed
    again with a warning. What comes back reads each utterance's features (packed into
    one file, memory-mapped) only when indexed, so a corpus larger than memory can be
    featurised once and trained on in chunks (``MLPHeadRegressor(solver="adam")
    .partial_fit``). Cache files are written whole or not at all; a parallel run needs
    the cache folder and the audio files on a file system every worker sees.

    Parameters
    ----------
    transformer : transformer
        Per-utterance features, e.g. :func:`~sklearn_headmotion.make_features`'s
        pipeline. Unfitted, it may only hold steps that learn nothing in fit
        (AudioFeatures, DeltaStacker, ContextWindow, Resampler); fit any other step on
        the corpus first.
    X : list of waveforms or paths, or LazyRecordings
        The utterances' audio, e.g. ``load_corpus(..., lazy=True).audio`` or file paths.
    directory : str or path-like
        Cache folder, created if missing.
    n_jobs : int, default=None
        Parallel jobs (None: one, unless inside a joblib ``parallel_config``).
    verbose : int, default=0
        The verbosity of joblib's progress messages.

    Returns
    -------
    LazyRecordings
        The features of every utterance, in order, each a read-only
        (n_frames_i, n_features) view of one memory-mapped file (the utterances' features
        packed into one cache file, so a process holds one mapping however many it reads).

    Examples
    --------
    >>> from sklearn_headmotion import make_features
    >>> from sklearn_headmotion.datasets import load_corpus
    >>> from sklearn_headmotion.features import cached_features
    >>> corpus = load_corpus("my_data/", lazy=True, frame_rate=25)  # doctest: +SKIP
    >>> X = cached_features(make_features(), corpus.audio, "cache/", n_jobs=2)  # doctest: +SKIP
    """
    if len(X) == 0:
        raise ValueError("X is an empty collection; at least one utterance needed.")
    folder = Path(directory)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"{os.fspath(folder)!r} is a file, not a folder.")
    folder.mkdir(parents=True, exist_ok=True)
    settings = _settings_key(transformer)
    cache = DiskCache(folder, "an utterance's features")
    cache.remove_dead_writers_temporaries()
    keys = [entry_key(settings, _source_id(X, i)) for i in range(len(X))]
    missing = [
        i for i, key in enumerate(keys) if cache.missing(key, ["features"], check=_not_features)
    ]
    if missing:
        fitted = _ready(transformer, _some(X, missing[:1]))
        run_parallel(
            # A lazy item travels as its file names: the worker reads the file itself.
            (
                delayed(_compute_some)(fitted, _some(X, run), cache, [keys[i] for i in run], run)
                for run in runs_by_input_size(X, missing)
            ),
            n_jobs=n_jobs,
            verbose=verbose,
        )
    return cache.packed(keys, "features")
