"""Validation and bookkeeping of sequence collections.

A collection holds one sequence per utterance. It is a list (or tuple, or 1-D object
array) of arrays, or a 3-D array of equal-length sequences. Every estimator of the
package validates its input here, so that every error names the utterance that caused it.
"""

from collections.abc import Sequence

import numpy as np
from sklearn.base import RegressorMixin
from sklearn.metrics import r2_score

__all__ = [
    "MAX_LENGTH_MISMATCH",
    "align_lengths",
    "check_label_sequences",
    "check_sequences",
    "concat_sequences",
    "is_sequence_collection",
    "runs",
    "split_sequences",
    "validate_fit_sequences",
    "validate_sequences",
]

#: Largest difference in frame counts between ``X[i]`` and ``y[i]`` that is trimmed away
#: silently; it comes from framing edge effects (a window that does or does not fit at
#: the end of the signal). Anything larger is an error.
MAX_LENGTH_MISMATCH = 2


class LazyRecordings(Sequence):
    """A read-only list of recordings, each loaded from its files when indexed.

    Every ``recordings[i]`` calls ``loader(keys[i])`` anew (nothing is kept in memory), so
    a corpus larger than memory can be passed around, sliced, pickled to parallel workers
    (which then read the files themselves) and consumed one utterance at a time.
    Estimators of the package accept it wherever they accept a list of sequences.

    Parameters
    ----------
    loader : callable
        ``loader(key) -> ndarray``; picklable (a module-level function or a
        :func:`functools.partial` of one) to cross process boundaries.
    keys : sequence
        One key per recording (e.g. its file paths).

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion.datasets import LazyRecordings
    >>> recordings = LazyRecordings(np.zeros, [(3, 2), (5, 2)])  # loader(key) per item
    >>> len(recordings), recordings[1].shape
    (2, (5, 2))
    """

    def __init__(self, loader, keys):
        self.loader = loader
        self.keys = list(keys)

    def __len__(self):
        return len(self.keys)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return LazyRecordings(self.loader, self.keys[index])
        return self.loader(self.keys[index])

    def subset(self, indices):
        """The recordings at ``indices``, still lazy (as a cross-validation split takes).

        Parameters
        ----------
        indices : sequence of int
            Positions to keep, in order.

        Returns
        -------
        LazyRecordings
            The selected recordings.
        """
        return LazyRecordings(self.loader, [self.keys[int(i)] for i in indices])

    def __repr__(self):
        return f"LazyRecordings({len(self)} recordings, loader={self.loader!r})"


def is_sequence_collection(X):
    """Tell whether ``X`` is a collection of sequences rather than one frame matrix.

    Parameters
    ----------
    X : object
        Candidate input.

    Returns
    -------
    bool
        True for a list, tuple or 1-D object array whose elements are arrays of at least
        one dimension, and for a 3-D array; False for a 2-D array or a list of scalars or
        of flat lists of numbers (the rows of one frame matrix).

    Examples
    --------
    >>> import numpy as np
    >>> is_sequence_collection([np.zeros((5, 2)), np.zeros((3, 2))])
    True
    >>> is_sequence_collection(np.zeros((5, 2)))
    False
    """
    if isinstance(X, LazyRecordings):
        return True
    if isinstance(X, np.ndarray):
        if X.dtype == object:
            return X.ndim == 1
        return X.ndim == 3
    if isinstance(X, (list, tuple)):
        # A list of lists of numbers is the rows of a frame matrix, as in sklearn; a list
        # of arrays, or of nested lists (one frame matrix each), is a collection.
        return len(X) == 0 or any(
            isinstance(x, np.ndarray)
            or (hasattr(x, "__array__") and np.ndim(x) >= 1)
            or (isinstance(x, (list, tuple)) and _nesting_depth(x) >= 2)
            for x in X
        )
    return False


def _nesting_depth(x):
    """How deep lists nest at their first element: 1 for [1, 2], 2 for [[1, 2]]."""
    depth = 0
    while isinstance(x, (list, tuple)) and len(x):
        depth, x = depth + 1, x[0]
    return depth


def as_collection(X, input_name):
    """Return the elements of a collection as a list, or raise a TypeError or ValueError."""
    if isinstance(X, np.ndarray):
        if X.dtype == object and X.ndim == 1:
            return list(X)
        if X.ndim == 3:
            return list(X)
        raise ValueError(
            f"{input_name} must be a collection of sequences (a list of arrays, one per "
            f"utterance, or a 3-D array), got an array of shape {X.shape}. For a single "
            f"utterance pass [{input_name}]."
        )
    if isinstance(X, (list, tuple)):
        return list(X)
    if isinstance(X, (str, bytes)) or not hasattr(X, "__len__"):
        raise TypeError(
            f"{input_name} must be a list of arrays, one per utterance, got {type(X).__name__}."
        )
    return list(X)


def _check_one(x, *, where, ndim, min_frames, dtype, ensure_all_finite, copy):
    """Validate one sequence, prefixing every error with its position ``where``."""
    if isinstance(x, (str, bytes)):
        raise TypeError(f"{where} is a {type(x).__name__}, expected a numeric array.")
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{where} cannot be read as an array: {err}") from err
    if arr.dtype == object:
        try:
            arr = arr.astype(np.float64)
        except (TypeError, ValueError) as err:
            raise TypeError(f"{where} holds non-numeric values ({err}).") from err
    if arr.dtype.kind not in "biuf":
        raise TypeError(f"{where} has dtype {arr.dtype}, expected real numbers.")
    if arr.ndim != ndim:
        shape_doc = "(n_frames, n_features)" if ndim == 2 else "(n_frames,)"
        raise ValueError(
            f"{where} has {arr.ndim} dimension(s) (shape {arr.shape}); expected a "
            f"{ndim}-D array of shape {shape_doc}."
        )
    n_frames = arr.shape[0]
    if n_frames < min_frames:
        raise ValueError(f"{where} has {n_frames} frame(s); at least {min_frames} required.")
    if ndim == 2 and arr.shape[1] == 0:
        raise ValueError(f"{where} has 0 features; at least 1 required.")
    if ensure_all_finite and arr.dtype.kind == "f" and not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))
        position = ", column ".join(str(int(v)) for v in bad[0])
        kind = "NaN" if np.isnan(arr[tuple(bad[0])]) else "an infinite value"
        raise ValueError(
            f"{where} contains {kind} at frame {position} ({len(bad)} non-finite value(s) in all)."
        )
    # Everything check_array would check is checked above, with the sequence's name; a
    # plain conversion is all that is left (check_array costs more than most metrics).
    if dtype is not None and not isinstance(dtype, (str, type, np.dtype)):
        raise TypeError(f"dtype must be one dtype or None, got {dtype!r}.")
    if copy:
        return np.array(arr, dtype=dtype, order="C")
    return np.asarray(arr, dtype=dtype)


def check_sequences(
    X,
    *,
    input_name="X",
    min_frames=1,
    n_features=None,
    reference="the model",
    dtype=np.float64,
    ensure_all_finite=True,
    copy=False,
):
    """Validate a collection of 2-D sequences.

    Parameters
    ----------
    X : list of array-like of shape (n_frames_i, n_features) or ndarray of shape \
            (n_sequences, n_frames, n_features)
        One sequence per utterance.
    input_name : str, default="X"
        Name used in error messages, e.g. ``"X[3] contains NaN"``.
    min_frames : int, default=1
        Minimum number of frames of every sequence.
    n_features : int, default=None
        Required number of columns; by default every sequence must have as many as the
        first one.
    reference : str, default="the model"
        What ``n_features`` comes from, for error messages.
    dtype : dtype, default=np.float64
        Dtype of the returned arrays.
    ensure_all_finite : bool, default=True
        Reject NaN and infinite values.
    copy : bool, default=False
        Return copies even where the input needs no conversion.

    Returns
    -------
    sequences : list of ndarray of shape (n_frames_i, n_features)
        The validated sequences.

    Raises
    ------
    TypeError
        If ``X`` is not a collection, or a sequence is not numeric.
    ValueError
        If the collection is empty, or a sequence has the wrong number of dimensions or
        columns, too few frames, or non-finite values. The message names the sequence.

    Examples
    --------
    >>> import numpy as np
    >>> seqs = check_sequences([np.zeros((4, 2)), np.ones((3, 2))])
    >>> [s.shape for s in seqs]
    [(4, 2), (3, 2)]
    >>> check_sequences([np.zeros((4, 2)), np.ones((3, 5))])
    Traceback (most recent call last):
    ...
    ValueError: X[1] has 5 features but X[0] has 2; every sequence needs the same columns.
    """
    return _check_collection(
        X,
        input_name=input_name,
        ndim=2,
        min_frames=min_frames,
        n_features=n_features,
        reference=reference,
        dtype=dtype,
        ensure_all_finite=ensure_all_finite,
        copy=copy,
    )


def _check_collection(
    X, *, input_name, ndim, min_frames, n_features, dtype, reference="the model", **kwargs
):
    elements = as_collection(X, input_name)
    if len(elements) == 0:
        raise ValueError(f"{input_name} is an empty collection; at least one sequence needed.")
    sequences = []
    for i, x in enumerate(elements):
        seq = _check_one(
            x, where=f"{input_name}[{i}]", ndim=ndim, min_frames=min_frames, dtype=dtype, **kwargs
        )
        if ndim == 2:
            if n_features is None:
                n_features, reference = seq.shape[1], f"{input_name}[0]"
            elif seq.shape[1] != n_features:
                raise ValueError(
                    f"{input_name}[{i}] has {seq.shape[1]} features but {reference} has "
                    f"{n_features}; every sequence needs the same columns."
                )
        sequences.append(seq)
    return sequences


def check_label_sequences(labels, *, input_name="labels", lengths=None):
    """Validate a collection of per-frame integer label sequences.

    Parameters
    ----------
    labels : list of array-like of shape (n_frames_i,)
        One label sequence per utterance; values must be whole numbers.
    input_name : str, default="labels"
        Name used in error messages.
    lengths : sequence of int, default=None
        Expected number of frames of each sequence (see :func:`align_lengths` for the
        tolerance); also fixes the number of sequences.

    Returns
    -------
    labels : list of ndarray of shape (n_frames_i,) and dtype int64
        The validated labels.

    Examples
    --------
    >>> check_label_sequences([[0, 0, 1], [2, 2]])
    [array([0, 0, 1]), array([2, 2])]
    """
    sequences = _check_collection(
        labels,
        input_name=input_name,
        ndim=1,
        min_frames=1,
        n_features=None,
        dtype=None,
        ensure_all_finite=True,
        copy=False,
    )
    out = []
    for i, seq in enumerate(sequences):
        if seq.dtype.kind == "f" and not np.all(seq == np.round(seq)):
            raise ValueError(f"{input_name}[{i}] holds non-integer labels.")
        out.append(seq.astype(np.int64, copy=False))
    if lengths is not None:
        if len(lengths) != len(out):
            raise ValueError(
                f"{input_name} has {len(out)} sequences but {len(lengths)} were expected."
            )
        for i, (seq, n) in enumerate(zip(out, lengths)):
            if abs(len(seq) - n) > MAX_LENGTH_MISMATCH:
                raise ValueError(
                    f"{input_name}[{i}] has {len(seq)} frames but the matching sequence has {n}."
                )
    return out


def validate_sequences(estimator, X, *, reset, input_name="X", min_frames=1, **kwargs):
    """Validate ``X`` for ``estimator`` and set or check ``n_features_in_``.

    The sequence counterpart of :func:`sklearn.utils.validation.validate_data`.

    Parameters
    ----------
    estimator : estimator instance
        The estimator being fitted or applied.
    X : collection of sequences
        Input to validate with :func:`check_sequences`.
    reset : bool
        True in ``fit`` (store ``n_features_in_``), False afterwards (check it).
    input_name : str, default="X"
        Name used in error messages.
    min_frames : int, default=1
        Minimum number of frames of every sequence.
    **kwargs : dict
        Passed to :func:`check_sequences`.

    Returns
    -------
    sequences : list of ndarray
        The validated sequences.
    """
    if reset:
        sequences = check_sequences(X, input_name=input_name, min_frames=min_frames, **kwargs)
        estimator.n_features_in_ = sequences[0].shape[1]
        return sequences
    return check_sequences(
        X,
        input_name=input_name,
        min_frames=min_frames,
        n_features=getattr(estimator, "n_features_in_", None),
        reference=f"the data {type(estimator).__name__} was fitted on",
        **kwargs,
    )


def align_lengths(X, y, *, x_name="X", y_name="y", max_mismatch=MAX_LENGTH_MISMATCH):
    """Trim paired sequences to common lengths, tolerating framing edge effects.

    Parameters
    ----------
    X, y : list of ndarray
        Validated collections with one sequence per utterance each.
    x_name, y_name : str
        Names used in error messages.
    max_mismatch : int, default=2
        Largest difference in frame counts that is trimmed; the longer sequence loses its
        last frames.

    Returns
    -------
    X_aligned, y_aligned : list of ndarray
        Sequences of equal lengths (views of the inputs).

    Raises
    ------
    ValueError
        If the collections differ in length, or a pair differs by more than
        ``max_mismatch`` frames (the message names the utterance and both lengths).

    Examples
    --------
    >>> import numpy as np
    >>> Xa, ya = align_lengths([np.zeros((10, 2))], [np.zeros((9, 3))])
    >>> Xa[0].shape, ya[0].shape
    ((9, 2), (9, 3))
    """
    if len(X) != len(y):
        raise ValueError(
            f"{x_name} has {len(X)} sequences but {y_name} has {len(y)}; one per "
            "utterance is needed in both."
        )
    X_out, y_out = [], []
    for i, (xi, yi) in enumerate(zip(X, y)):
        nx, ny = len(xi), len(yi)
        if abs(nx - ny) > max_mismatch:
            raise ValueError(
                f"Utterance {i}: {x_name}[{i}] has {nx} frames but {y_name}[{i}] has {ny}. "
                f"Differences of up to {max_mismatch} frames are trimmed; a larger one "
                "usually means different frame rates: bring both to the same rate with "
                "sklearn_headmotion.Resampler."
            )
        n = min(nx, ny)
        X_out.append(xi[:n])
        y_out.append(yi[:n])
    return X_out, y_out


def validate_fit_sequences(estimator, X, y, *, reset=True):
    """The opening of every sequence estimator's ``fit``: check ``X`` and ``y``, pair them.

    Validates ``X`` (setting ``n_features_in_``, or checking it with ``reset=False`` as a
    later ``partial_fit`` does) and ``y`` utterance by utterance and trims each pair to a
    common length with :func:`align_lengths`.

    Parameters
    ----------
    estimator : estimator instance
        The estimator being fitted.
    X : collection of sequences
        Input sequences, one per utterance.
    y : collection of sequences
        Target sequences, one per utterance.
    reset : bool, default=True
        Set ``n_features_in_`` (True) or check ``X`` against it (False).

    Returns
    -------
    X, y : list of ndarray
        Validated sequences of equal lengths, pair by pair.
    """
    if y is None:
        raise ValueError(
            f"{type(estimator).__name__} needs targets: y is None, but one target sequence "
            "per utterance is required."
        )
    X = validate_sequences(estimator, X, reset=reset)
    y = check_sequences(y, input_name="y")
    return align_lengths(X, y)


def runs(labels):
    """Runs of equal labels as ``(start, end, label)`` rows, ``end`` exclusive.

    Parameters
    ----------
    labels : ndarray of shape (n_frames,)
        Integer labels.

    Returns
    -------
    ndarray of shape (n_runs, 3)
        Start, end and label of every run.

    Examples
    --------
    >>> import numpy as np
    >>> runs(np.array([0, 0, 1, 1, 1, 0])).tolist()
    [[0, 2, 0], [2, 5, 1], [5, 6, 0]]
    """
    labels = np.asarray(labels)
    change = np.flatnonzero(np.diff(labels)) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(labels)]])
    return np.column_stack([starts, ends, labels[starts]]).astype(np.int64)


def concat_sequences(sequences):
    """Stack sequences into one frame matrix and remember their lengths.

    Parameters
    ----------
    sequences : list of ndarray of shape (n_frames_i, ...)
        Validated sequences.

    Returns
    -------
    frames : ndarray of shape (sum(n_frames_i), ...)
        All frames, utterance after utterance.
    lengths : ndarray of shape (n_sequences,)
        Number of frames of each sequence.

    Examples
    --------
    >>> import numpy as np
    >>> frames, lengths = concat_sequences([np.zeros((2, 3)), np.ones((4, 3))])
    >>> frames.shape, lengths.tolist()
    ((6, 3), [2, 4])
    """
    lengths = np.array([len(s) for s in sequences], dtype=np.int64)
    return np.concatenate(sequences, axis=0), lengths


def split_sequences(frames, lengths):
    """Split a frame matrix back into sequences; the inverse of :func:`concat_sequences`.

    Parameters
    ----------
    frames : ndarray of shape (sum(lengths), ...)
        Stacked frames.
    lengths : array-like of int
        Number of frames of each sequence.

    Returns
    -------
    sequences : list of ndarray
        Views into ``frames``.

    Examples
    --------
    >>> import numpy as np
    >>> [s.shape for s in split_sequences(np.zeros((6, 3)), [2, 4])]
    [(2, 3), (4, 3)]
    """
    lengths = np.asarray(lengths, dtype=np.int64)
    if lengths.sum() != len(frames):
        raise ValueError(
            f"The lengths add up to {lengths.sum()} frames but {len(frames)} were given."
        )
    return np.split(frames, np.cumsum(lengths)[:-1])


class SequenceEstimatorMixin:
    """Mixin for estimators whose samples are whole sequences (utterances).

    Sets the tags that tell scikit-learn not to feed the estimator plain 2-D arrays in its
    data checks; :mod:`sklearn_headmotion.utils.estimator_checks` runs sequence versions
    of those checks instead.
    """

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.two_d_array = False
        tags.input_tags.three_d_array = True
        return tags


def feature_names_out(estimator, input_features):
    """Return the input feature names of ``estimator`` (``x0``, ``x1``, ... by default).

    Parameters
    ----------
    estimator : fitted estimator with ``n_features_in_``
        The transformer asked for its names.
    input_features : array-like of str or None
        Names given by the caller.

    Returns
    -------
    ndarray of str
        ``n_features_in_`` names.
    """
    n = estimator.n_features_in_
    if input_features is None:
        return np.array([f"x{i}" for i in range(n)], dtype=object)
    input_features = np.asarray(input_features, dtype=object)
    if input_features.ndim != 1 or len(input_features) != n:
        raise ValueError(
            f"input_features has {input_features.size} names but "
            f"{type(estimator).__name__} was fitted on {n} features."
        )
    return input_features


class SequenceRegressorMixin(RegressorMixin):
    """Regressor mixin whose ``score`` works on ragged sequence collections.

    :meth:`sklearn.base.RegressorMixin.score` cannot stack ragged predictions; this
    ``score`` pools the frames of all utterances instead.
    """

    def score(self, X, y, sample_weight=None):
        """Coefficient of determination R² over the frames of all utterances.

        Parameters
        ----------
        X : list of array-like
            Input sequences (or waveforms), one per utterance.
        y : list of array-like of shape (n_frames_i, n_outputs)
            True target sequences.
        sample_weight : None
            Not supported; must be None.

        Returns
        -------
        float
            R² of the pooled frames, averaged uniformly over outputs. For the metrics
            of the paper use :func:`~sklearn_headmotion.canonical_correlation` or
            :func:`~sklearn_headmotion.sequence_mse`.
        """
        if sample_weight is not None:
            raise ValueError("sample_weight is not supported for sequence scores.")
        y_true = check_sequences(y, input_name="y")
        y_pred = check_sequences(
            self.predict(X),
            input_name="y_pred",
            n_features=y_true[0].shape[1],
            reference="y",
        )
        y_true, y_pred = align_lengths(y_true, y_pred, x_name="y", y_name="y_pred")
        return r2_score(concat_sequences(y_true)[0], concat_sequences(y_pred)[0])


#: An output this many times its input's size, and above _LARGE_OUTPUT elements, is
#: refused: it is a parameter's typo, and would exhaust memory before it failed.
_GROWTH_LIMIT = 1000
_LARGE_OUTPUT = 2**27  # 1 GiB of float64


def check_output_size(n_in, n_out, where, cause):
    """Refuse an output far past its input's size before allocating it.

    Parameters
    ----------
    n_in, n_out : int
        Elements of the input and of the output about to be made.
    where : str
        The input, for the message (``"X[3]"``).
    cause : str
        The parameters that set the size, for the message.

    Raises
    ------
    ValueError
        ``n_out`` is more than 1000 times ``n_in`` and above 2**27 elements.
    """
    if n_out > _GROWTH_LIMIT * max(n_in, 1) and n_out > _LARGE_OUTPUT:
        raise ValueError(
            f"{where}: the output would hold {n_out:.3g} values ({n_out * 8 / 2**30:.3g} GiB "
            f"as float64), {n_out / max(n_in, 1):.3g} times its input's {n_in}; {cause} "
            "looks wrong."
        )
