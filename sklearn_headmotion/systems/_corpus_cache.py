"""A corpus's features, head motion and speech onsets computed once, into a folder on disk.

:func:`cache_corpus` is what every command that reads a corpus works from: each
utterance is read (its audio file decoded, its pose file parsed) by one task on a
worker, which writes the utterance's features, its head motion at :data:`FRAME_RATE` and
its speech onsets as one entry of the package's cache (``sklearn_headmotion._disk_cache``: keyed by
what the utterance is made of and the settings, written whole or not at all). The
corpus's features and motion are then packed, one file each
(:meth:`~sklearn_headmotion._disk_cache.DiskCache.packed`): the corpus travels between
processes as those files' names and the utterances' bounds, and every process maps
each file once, however many utterances it reads.
"""

import os
import sys
import time
from pathlib import Path

import numpy as np
from joblib import delayed
from sklearn.utils import Bunch

from .._compat import HasMethods, validate_params
from .._disk_cache import (
    CACHE_ENV,
    DiskCache,
    check_cache_folder,
    default_cache_folder,
    entry_key,
    identity,
)
from .._sequences import LazyRecordings
from ..features import Resampler
from ..features._audio_files import read_audio
from ..features._cache import _source_id, computed_together, runs_by_input_size
from ..features._spectral import resample
from ..utils._parallel import N_JOBS, run_parallel
from ._registry import FRAME_RATE, make_features

__all__ = [
    "CACHE_ENV",
    "cache_corpus",
    "cache_summary",
    "check_cache_folder",
    "default_cache_folder",
]

#: The kinds of file of one cached utterance (the first is written last).
_KINDS = ("features", "motion", "onsets")

#: Seconds between two progress lines while features are computed.
_PROGRESS_EVERY = 5.0


def _settings(corpus, builtin):
    """What every entry of this corpus depends on besides its own inputs."""

    def described(pipeline):
        return sorted((k, repr(v)) for k, v in pipeline.get_params(deep=True).items())

    features = described(make_features(sr=corpus.sr))
    theirs = None if builtin is None else (builtin.sr, described(builtin.pipeline[:-1]))
    return repr((features, FRAME_RATE, float(corpus.frame_rate), theirs))


def _inputs_id(corpus, i):
    """What identifies utterance ``i``'s inputs: its audio and its pose track."""
    audio, head = corpus.audio, corpus.head
    if isinstance(audio, LazyRecordings):
        return _source_id(audio, i) + "||" + _source_id(head, i)
    return identity(audio[i]) + "||" + identity(head[i])


def _entries_of(some, sr, builtin):
    """The arrays of the entries of the utterances of the corpus ``some``, in order."""
    from ..metrics import speech_onsets

    items = [read_audio(x, sr) if isinstance(x, (str, os.PathLike)) else x for x in some.audio]
    waves = [np.asarray(item, dtype=np.float32) for item in items]
    heads = [np.asarray(head, dtype=float) for head in some.head]
    arrays = {
        "features": make_features(sr=sr).fit_transform(items),
        "motion": Resampler(source_rate=some.frame_rate, target_rate=FRAME_RATE).fit_transform(
            heads
        ),
        "onsets": speech_onsets(waves, sr=sr),
    }
    if builtin is not None:
        theirs = [resample(wave, sr, builtin.sr) for wave in waves]
        arrays["builtin"] = builtin.pipeline[:-1].transform(theirs)
    return [
        {kind: np.asarray(values[j], dtype=np.float64) for kind, values in arrays.items()}
        for j in range(len(items))
    ]


def _compute_entries(some, sr, builtin, cache, keys, names):
    """A worker's task: some utterances' features, motion and onsets into their entries.

    ``some`` is a corpus of those utterances (lazy items travel as file names and are
    read here); ``names`` name them in errors. Where they fail together, they are
    computed one by one, so that the error names the one that fails.
    """
    entries = computed_together(
        lambda part: _entries_of(part, sr, builtin), some, _utterances, names, (ValueError,)
    )
    for key, arrays in zip(keys, entries):
        cache.write(key, arrays)
    return len(keys)


def own_features(system, corpus):
    """Whether ``system``'s features differ from the corpus's (another sample rate)."""
    ours = make_features(sr=corpus.sr).get_params(deep=True)
    theirs = system.pipeline[:-1].get_params(deep=True)
    return not all(repr(ours[k]) == repr(theirs.get(k)) for k in ours if not k.endswith("n_jobs"))


def _utterances(corpus, indices):
    """The utterances ``indices`` of ``corpus``, as a corpus (lazy items stay lazy)."""

    def some(recordings):
        if isinstance(recordings, LazyRecordings):
            return recordings.subset(indices)
        return [recordings[i] for i in indices]

    return Bunch(audio=some(corpus.audio), head=some(corpus.head), frame_rate=corpus.frame_rate)


def _utterance_name(corpus, i):
    ids = corpus.get("utterance_ids")
    return f"utterance {i} ({ids[i]})" if ids is not None else f"utterance {i}"


class _Reporter:
    """Progress of the features: counts and an ETA, a line at most every few seconds."""

    def __init__(self, n_missing, n_reused, enabled):
        self.n_missing, self.n_reused, self.enabled = n_missing, n_reused, enabled
        self.done, self.start, self.last = 0, time.perf_counter(), 0.0

    def advance(self, count=1):
        self.done += count
        now = time.perf_counter()
        if not self.enabled or (now - self.last < _PROGRESS_EVERY and self.done < self.n_missing):
            return
        self.last = now
        elapsed = now - self.start
        left = elapsed / self.done * (self.n_missing - self.done)
        eta = f", about {left:.0f} s left" if self.done < self.n_missing else ""
        print(
            f"  features: {self.done}/{self.n_missing} utterances computed, "
            f"{self.n_reused} reused ({elapsed:.0f} s{eta})",
            file=sys.stderr,
            flush=True,
        )


@validate_params(
    {
        "corpus": [Bunch],
        "folder": [str, os.PathLike],
        "builtin": [HasMethods(["predict"]), None],
        "n_jobs": N_JOBS,
        "verbose": ["verbose"],
    },
    prefer_skip_nested_validation=True,
)
def cache_corpus(corpus, folder, *, builtin=None, n_jobs=None, verbose=0):
    """Every utterance's features, motion and onsets computed once into ``folder``.

    Parameters
    ----------
    corpus : Bunch
        ``audio``, ``sr``, ``head``, ``frame_rate`` (and ``utterance_ids``), as from
        :func:`~sklearn_headmotion.load_corpus` (``lazy=True`` reads each file in the
        task that needs it) or :func:`~sklearn_headmotion.make_talking_head_corpus`.
    folder : str or path-like
        The cache folder (created if missing). On a Dask cluster, a folder every worker
        sees at the same path (a shared file system).
    builtin : TrainedSystem, default=None
        A system (the built-in model) whose own features are cached too, where they
        differ from the corpus's (another sample rate).
    n_jobs : int, default=None
        Utterances computed in parallel (joblib, so on a Dask cluster inside
        :func:`~sklearn_headmotion.utils.dask_backend`).
    verbose : int, default=0
        Above 0, the count of utterances computed, with an ETA, on stderr.

    Returns
    -------
    Bunch
        ``X`` (features of :func:`~sklearn_headmotion.make_features` at 100 frames/s),
        ``y`` (head motion resampled to 100 frames/s), ``X_builtin`` (the built-in
        model's features, or None where they are ``X``): each a
        :class:`~sklearn_headmotion.datasets.LazyRecordings` whose items are read-only
        views of one memory-mapped file (one per kind, however many utterances);
        ``onsets`` (a list of arrays: speech onset times, s);
        ``folder``, ``computed`` and ``reused`` (counts of utterances), ``bytes_read``
        (the size of the cached files of the corpus).

    Raises
    ------
    OSError
        The folder cannot be written, or the disk is full (nothing half-written stays).
    ValueError
        An utterance cannot be read or featurised (named).

    Examples
    --------
    >>> import tempfile
    >>> from sklearn_headmotion import make_talking_head_corpus
    >>> from sklearn_headmotion.systems import cache_corpus
    >>> corpus = make_talking_head_corpus(n_utterances=3, duration=(2, 3), random_state=0)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     first = cache_corpus(corpus, folder)
    ...     again = cache_corpus(corpus, folder)
    ...     n_features = again.X[0].shape[1]  # read from the cache, memory-mapped
    >>> first.computed, again.reused, n_features
    (3, 3, 42)
    """
    folder = Path(folder)
    check_cache_folder(folder)
    if builtin is not None and not own_features(builtin, corpus):
        builtin = None
    settings = _settings(corpus, builtin)
    cache = DiskCache(folder, "an utterance's features")
    cache.remove_dead_writers_temporaries()
    kinds = _KINDS + (("builtin",) if builtin is not None else ())
    keys = [entry_key(settings, _inputs_id(corpus, i)) for i in range(len(corpus.audio))]
    missing = [i for i, key in enumerate(keys) if cache.missing(key, kinds)]
    reporter = _Reporter(len(missing), len(keys) - len(missing), verbose > 0)
    tasks = (
        delayed(_compute_entries)(
            _utterances(corpus, run),
            corpus.sr,
            builtin,
            cache,
            [keys[i] for i in run],
            [_utterance_name(corpus, i) for i in run],
        )
        for run in runs_by_input_size(corpus.audio, missing)  # short utterances share a task
    )
    for count in run_parallel(tasks, n_jobs=n_jobs, return_as="generator"):
        reporter.advance(count)
    onsets = [cache.read(key, ["onsets"])["onsets"] for key in keys]
    return Bunch(
        X=cache.packed(keys, "features"),
        y=cache.packed(keys, "motion"),
        X_builtin=cache.packed(keys, "builtin") if builtin is not None else None,
        onsets=onsets,
        folder=folder,
        computed=len(missing),
        reused=len(keys) - len(missing),
        bytes_read=sum(os.path.getsize(cache.path(key)) for key in keys),
    )


def cache_summary(cached):
    """What a command reports of :func:`cache_corpus`'s result: a dict of plain values."""
    return {
        "folder": os.fspath(cached.folder),
        "computed": cached.computed,
        "reused": cached.reused,
        "bytes": cached.bytes_read,
    }
