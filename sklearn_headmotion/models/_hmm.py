"""Trajectory HMMs: per-class joint audio+head HMMs, audio-only recognition, MLPG synthesis."""

import warnings
from numbers import Integral, Real

import numpy as np
from joblib import delayed
from sklearn.base import BaseEstimator, clone
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted

from .._buffers import frame_buffer
from .._compat import HasMethods, Interval, StrOptions, _fit_context
from .._docstrings import Substitution
from .._sequences import (
    SequenceEstimatorMixin,
    SequenceRegressorMixin,
    check_label_sequences,
    concat_sequences,
    runs,
    validate_fit_sequences,
    validate_sequences,
)
from ..features._windows import HTS_WINDOWS, apply_window
from ..labelling import HeadMotionLabeller
from ..utils._parallel import N_JOBS, run_parallel
from ._hmm_engine import (
    CompositeHMM,
    FastGMMHMM,
    audio_mixtures,
    column_mean_std,
    left_to_right_viterbi,
    marginal_log_likelihood,
    state_gaussians,
    train_class,
)
from ._mlpg import (
    GLOBAL_VARIANCE_DOC,
    GLOBAL_VARIANCE_METHODS,
    generate_trajectory,
    global_variance_statistics,
)
from ._sampling import TrajectorySamplingMixin

__all__ = ["TrajectoryHMMRegressor"]

# Voicing probability from which a frame's F0 counts as observed pitch.
_VOICED = 0.5

# Probability floor of the class bigram, so that no class sequence is impossible.
_BIGRAM_PSEUDOCOUNT = 0.5


def _head_observations(y):
    """Head angles with their delta and delta-delta (9 columns for 3 angles)."""
    return np.hstack([y] + [apply_window(y, w) for w in HTS_WINDOWS])


@Substitution(global_variance_doc=GLOBAL_VARIANCE_DOC)
class TrajectoryHMMRegressor(
    TrajectorySamplingMixin, SequenceEstimatorMixin, SequenceRegressorMixin, BaseEstimator
):
    """Head motion from speech with per-class trajectory HMMs and parameter generation.

    Training: the head motion ``y`` is labeled into classes (by a clone of
    ``labeller``, unless ``labels`` are given). The head observation is the angles with
    their delta and delta-delta (HTS windows, 9 dimensions for 3 angles); joined with the
    audio features ``X`` it forms the joint observation of one left-to-right HMM per
    class (``n_states`` states, diagonal covariances, ``n_mix`` Gaussians per state),
    trained with EM (hmmlearn) on that class's segments from a flat start: every segment
    cut into ``n_states`` equal chunks. Observations are standardized internally (per
    dimension, over the training frames), so ``min_covar`` is a floor relative to each
    dimension's spread. The class bigram comes from the order of the training segments
    (with a pseudo-count of 0.5), and each class's exit probability from the mean time
    its training segments spend in their last state.

    Recognition: the audio parts of the class HMMs (head dimensions dropped: the
    marginal of a diagonal Gaussian) are joined into one composite HMM, each class's
    last state leading to the first states of the others by the bigram; Viterbi decoding
    of the audio gives the class and state of every frame.

    Synthesis: the head means and variances (static, delta, delta-delta) of the decoded
    states drive :func:`~sklearn_headmotion.models.mlpg`, which returns the smooth
    trajectory of maximum likelihood. With ``labels`` (the paper's oracle condition)
    each labeled segment is instead aligned to its own class's states. A GMM state is
    moment-matched to one Gaussian for synthesis. ``global_variance`` restores the
    amplitude that the states' averaged means take away, from the within-utterance
    variance of the training utterances (per angle).

    Parameters
    ----------
    labeller : estimator, default=None
        Head-motion labeller with ``fit``/``transform`` and ``classes_``; None means
        ``HeadMotionLabeller(scheme="graf4")``. It is cloned in ``fit``; its
        ``frame_rate`` must match the data.
    n_states : int, default=7
        States per class HMM.
    n_mix : int, default=1
        Gaussians per state; above 1, hmmlearn's GMMHMM.
    max_iter : int, default=10
        Maximum number of EM iterations per class.
    tol : float, default=1e-2
        EM stops for a class when an iteration raises the training log-likelihood by
        less than ``tol`` (hmmlearn's convergence threshold).
    min_covar : float, default=1e-3
        Variance floor in standardized units.
    audio_weight : float, default=1.0
        Scale of the audio log-likelihoods against the class transition probabilities
        in recognition (as the grammar scale of speech recognizers). Below 1 the class
        bigram and the durations count more, so classes switch less often.
    stream_weights : array-like of shape (n_features,), default=None
        Weight of every audio column's log-likelihood in recognition, as HTK/HTS
        stream weights (a stream of columns with weight ``w`` counts ``w`` times);
        None weighs all columns 1. For the 42 features of
        :func:`~sklearn_headmotion.make_features`,
        :func:`~sklearn_headmotion.paper_stream_weights` builds them from one weight
        per stream (MFCC, energy, F0, each with its deltas). Like ``audio_weight``, it
        acts at recognition time only (training is unweighted), so changing either on
        a fitted model with ``set_params`` changes recognition without refitting.
    f0_columns : array-like of int, default=None
        Columns of ``X`` holding log F0 and its deltas. With ``voicing_column``, they
        are unobserved in unvoiced frames (voicing below 0.5): their Gaussians are
        marginalised out there, in training (E- and M-step) and in recognition, so the
        interpolated F0 of unvoiced frames never counts as pitch; the voicing column
        itself, a per-state Gaussian on the voicing probability, plays the part of
        HTS's multi-space distribution weights. For
        ``make_features(include_voicing=True)``,
        :func:`~sklearn_headmotion.paper_voicing_columns` gives both. Implies
        mixture states (one component for ``n_mix=1``).
    voicing_column : int, default=None
        Column of ``X`` holding the voicing probability (AudioFeatures'
        ``include_voicing``).
    {global_variance_doc}
    drop_empty_classes : bool, default=False
        A class without any segment of at least ``n_states`` frames is an error; True
        drops it with a warning instead (it can then never be recognized).
    n_jobs : int, default=None
        Classes trained in parallel (joblib). None means 1 unless in a
        :func:`joblib.parallel_backend` context.
    random_state : int, RandomState instance or None, default=None
        Seeds the mixture initialization and hmmlearn.
    verbose : int, default=0
        Above 0, hmmlearn reports every EM iteration's log-likelihood on stderr.

    Attributes
    ----------
    labeller_ : estimator or None
        The fitted labeller (None when labels were given to ``fit``).
    classes_ : ndarray
        Class names (from the labeller) or the label values given to ``fit``.
    class_models_ : dict
        Fitted hmmlearn model per class index, in standardized units.
    class_log_prior_ : ndarray of shape (n_classes,)
        Log-probability of each class starting an utterance.
    class_log_transitions_ : ndarray of shape (n_classes, n_classes)
        Log bigram of consecutive segments' classes.
    exit_probability_ : ndarray of shape (n_classes,)
        Probability of leaving a class's last state per frame.
    recognizer_ : hmmlearn model
        The audio-only composite HMM used by ``recognize`` (standardized units).
    n_iter_ : ndarray of shape (n_classes,)
        EM iterations run for each class (0 for a dropped class).
    converged_ : ndarray of shape (n_classes,)
        Whether EM met ``tol`` for each class before ``max_iter`` (False for a dropped
        class).
    dropped_classes_ : list of str
        Names of the classes dropped for lack of training segments
        (``drop_empty_classes=True``).
    gv_mean_, gv_variance_ : ndarray of shape (n_outputs,)
        Mean and variance over the training utterances of each angle's
        within-utterance variance: the global-variance model.
    skipped_segments_ : dict
        Class name -> number of training segments left out for being shorter than
        ``n_states`` frames.
    n_features_in_ : int
        Number of audio features.

    References
    ----------
    .. [1] "Head motion generation for speech-driven talking avatar", Journal of
           Tsinghua University (Science and Technology) 53(6), 2013.
    .. [2] K. Tokuda, T. Yoshimura, T. Masuko, T. Kobayashi and T. Kitamura, "Speech
           parameter generation algorithms for HMM-based speech synthesis", ICASSP 2000.
    .. [3] T. Toda and K. Tokuda, "A speech parameter generation algorithm considering
           global variance for HMM-based speech synthesis", IEICE Trans. Inf. & Syst.
           E90-D(5), 2007.

    Examples
    --------
    >>> from sklearn_headmotion import (TrajectoryHMMRegressor, AudioFeatures,
    ...     DeltaStacker, Resampler, make_talking_head_corpus)
    >>> corpus = make_talking_head_corpus(n_utterances=8, duration=(4, 5), random_state=0)
    >>> X = DeltaStacker().fit_transform(AudioFeatures().fit_transform(corpus.audio))
    >>> y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
    >>> model = TrajectoryHMMRegressor(n_states=3, random_state=0).fit(X, y)
    >>> model.predict(X[:1])[0].shape == y[0].shape
    True
    """

    _parameter_constraints = {
        "labeller": [HasMethods(["fit", "transform"]), None],
        "n_states": [Interval(Integral, 1, None, closed="left")],
        "n_mix": [Interval(Integral, 1, None, closed="left")],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "tol": [Interval(Real, 0, None, closed="left")],
        "min_covar": [Interval(Real, 0, None, closed="neither")],
        "audio_weight": [Interval(Real, 0, None, closed="neither")],
        "stream_weights": ["array-like", None],
        "f0_columns": ["array-like", None],
        "voicing_column": [Interval(Integral, 0, None, closed="left"), None],
        "global_variance": [StrOptions(set(GLOBAL_VARIANCE_METHODS)), None],
        "gv_weight": [Interval(Real, 0, None, closed="left")],
        "drop_empty_classes": ["boolean"],
        "n_jobs": N_JOBS,
        "random_state": ["random_state"],
        "verbose": ["verbose"],
    }

    def __init__(
        self,
        *,
        labeller=None,
        n_states=7,
        n_mix=1,
        max_iter=10,
        tol=1e-2,
        min_covar=1e-3,
        audio_weight=1.0,
        stream_weights=None,
        f0_columns=None,
        voicing_column=None,
        global_variance=None,
        gv_weight=1.0,
        drop_empty_classes=False,
        n_jobs=None,
        random_state=None,
        verbose=0,
    ):
        self.labeller = labeller
        self.n_states = n_states
        self.n_mix = n_mix
        self.max_iter = max_iter
        self.tol = tol
        self.min_covar = min_covar
        self.audio_weight = audio_weight
        self.stream_weights = stream_weights
        self.f0_columns = f0_columns
        self.voicing_column = voicing_column
        self.global_variance = global_variance
        self.gv_weight = gv_weight
        self.drop_empty_classes = drop_empty_classes
        self.n_jobs = n_jobs
        self.random_state = random_state
        self.verbose = verbose

    # ------------------------------------------------------------------ training
    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y, labels=None):
        """Label the head motion and train one joint HMM per class.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Audio features per utterance.
        y : list of array-like of shape (n_frames_i, n_angles)
            Head motion at the frame rate of ``X``.
        labels : list of array-like of shape (n_frames_i,), default=None
            Per-frame class labels; None labels ``y`` with ``labeller``.

        Returns
        -------
        self : TrajectoryHMMRegressor
            The fitted model.
        """
        X, y = validate_fit_sequences(self, X, y)
        if labels is None:
            labeller = (
                HeadMotionLabeller(scheme="graf4") if self.labeller is None else self.labeller
            )
            self.labeller_ = clone(labeller).fit(y)
            labels = self.labeller_.transform(y)
            self.classes_ = np.asarray(self.labeller_.classes_)
            n_classes = len(self.classes_)
        else:
            self.labeller_ = None
            labels = check_label_sequences(labels, lengths=[len(x) for x in X])
            labels = [lab[: len(x)] for lab, x in zip(labels, X)]
            if min(lab.min() for lab in labels) < 0:
                raise ValueError("labels must be non-negative class indices.")
            n_classes = int(max(lab.max() for lab in labels)) + 1
            used = np.unique(np.concatenate(labels))
            if n_classes > max(2 * len(used), 64):
                raise ValueError(
                    f"labels use {len(used)} distinct classes but go up to "
                    f"{n_classes - 1}: give class indices 0 .. n_classes - 1 (e.g. "
                    "from numpy.unique(..., return_inverse=True)); the class bigram "
                    "has one row per index."
                )
            self.classes_ = np.arange(n_classes)
        self.n_outputs_ = y[0].shape[1]
        self._n_audio = X[0].shape[1]

        # The joint observations are made one utterance at a time, never all at once:
        # two passes for their scaling, a third writes them into each class's training
        # matrix, the only copy of the frames this fit keeps.
        def joint():
            return (np.hstack([x, _head_observations(y_)]) for x, y_ in zip(X, y))

        self._offset, spread = column_mean_std(joint)
        if not np.all(np.isfinite(spread)):
            column = int(np.flatnonzero(~np.isfinite(spread))[0])
            what = f"X column {column}" if column < self._n_audio else "y (head motion)"
            largest = max(np.abs(j[:, column]).max() for j in joint())
            raise ValueError(
                f"{what} has values up to {largest:.3g}, too large "
                "for their variance to be computed; rescale the features (e.g. with "
                "FrameWise(StandardScaler()))."
            )
        self._scale = np.where(spread > 0, spread, 1.0)
        self._unvoiced_f0 = self._check_voicing_columns()
        self.gv_mean_, self.gv_variance_ = global_variance_statistics(y)
        self._motion_range = float(np.ptp(concat_sequences(y)[0]))

        # A large class's training matrix is a file mapped into memory (frame_buffer),
        # so that a long corpus's frames need not fit.
        class_data, class_lengths, too_short, sequences_of_classes = self._class_frames(
            joint(), labels, n_classes
        )
        self._select_classes(class_lengths, too_short)
        self._train_classes(class_data, class_lengths, n_classes)
        self._estimate_exits(class_data, class_lengths)
        del class_data
        for model in self.class_models_.values():
            if isinstance(model, FastGMMHMM):
                model.forget_density_cache()
        self._estimate_bigram(sequences_of_classes, n_classes)
        self.recognizer_ = self._composite()
        if self.stream_weights is not None:
            self._check_stream_weights()
        return self

    def _train_classes(self, class_data, class_lengths, n_classes):
        """One HMM per trained class (in parallel), its iterations and convergence."""
        seeds = check_random_state(self.random_state).randint(2**31 - 1, size=n_classes)
        trained = run_parallel(
            (
                delayed(train_class)(
                    class_data[k],
                    class_lengths[k],
                    self.n_states,
                    self.n_mix,
                    self.max_iter,
                    self.tol,
                    self.min_covar,
                    int(seeds[k]),
                    self.verbose,
                    self._unvoiced_f0,
                )
                for k in self._trained_classes
            ),
            n_jobs=self.n_jobs,
        )
        self.class_models_ = dict(zip(self._trained_classes, trained))
        self.n_iter_ = np.zeros(n_classes, dtype=np.int64)
        self.converged_ = np.zeros(n_classes, dtype=bool)
        for k, model in self.class_models_.items():
            history = list(model.monitor_.history)
            self.n_iter_[k] = model.monitor_.iter
            # hmmlearn's own `converged` is also True when max_iter is reached.
            self.converged_[k] = len(history) >= 2 and history[-1] - history[-2] < self.tol
        for k, model in self.class_models_.items():
            if not all(np.all(np.isfinite(a)) for a in state_gaussians(model)):
                raise ValueError(
                    f"The HMM of class {self.classes_[k]!r} has non-finite parameters after "
                    "training; raise min_covar or give that class more data."
                )

    def _class_frames(self, joint, labels, n_classes):
        """Each class's training frames (scaled) in one matrix, with its segments' lengths.

        Runs of a class shorter than ``n_states`` frames are left out and counted.
        """
        tables = [runs(lab) for lab in labels]
        lengths = {k: [] for k in range(n_classes)}
        too_short = dict.fromkeys(range(n_classes), 0)
        for table in tables:
            for start, end, k in table:
                if end - start >= self.n_states:
                    lengths[k].append(int(end - start))
                else:
                    too_short[k] += 1
        n_dims = len(self._offset)
        data = {k: frame_buffer((sum(lengths[k]), n_dims)) for k in range(n_classes)}
        cursor = dict.fromkeys(range(n_classes), 0)
        for j, table in zip(joint, tables):
            j -= self._offset
            j /= self._scale
            for start, end, k in table:
                if end - start >= self.n_states:
                    data[k][cursor[k] : cursor[k] + end - start] = j[start:end]
                    cursor[k] += end - start
        return data, lengths, too_short, [table[:, 2] for table in tables]

    def _select_classes(self, segments, too_short):
        empty = [k for k, segs in segments.items() if not segs]
        self.dropped_classes_ = [str(self.classes_[k]) for k in empty]
        self.skipped_segments_ = {
            str(self.classes_[k]): n for k, n in too_short.items() if n and segments[k]
        }
        if empty:
            names = self.dropped_classes_
            message = (
                f"Class(es) {names} have no segment of at least n_states={self.n_states} "
                "frames to train an HMM on."
            )
            if self.labeller_ is not None and self._motion_range < 2 * np.pi:
                message += (
                    f" The head motion spans only {self._motion_range:.3g} units: angles must "
                    "be degrees (radians? use numpy.degrees)."
                )
            if not self.drop_empty_classes:
                raise ValueError(
                    message + " Give more data, lower n_states, or set drop_empty_classes=True."
                )
            warnings.warn(message + " They are dropped.", UserWarning, stacklevel=3)
        skipped = self.skipped_segments_
        if skipped:
            warnings.warn(
                f"Segments shorter than n_states={self.n_states} frames were left out of "
                f"training: {skipped} (class: count).",
                UserWarning,
                stacklevel=3,
            )
        self._trained_classes = [k for k, segs in segments.items() if segs]

    def _estimate_exits(self, class_data, class_lengths):
        n_classes = len(self.classes_)
        self.exit_probability_ = np.zeros(n_classes)
        for k, model in self.class_models_.items():
            _, states = model.decode(class_data[k], class_lengths[k])
            ends = np.cumsum(class_lengths[k])
            last = np.split(states == self.n_states - 1, ends[:-1])
            frames_in_last = np.mean([max(int(m.sum()), 1) for m in last])
            self.exit_probability_[k] = 1.0 / frames_in_last

    def _estimate_bigram(self, sequences_of_classes, n_classes):
        usable = np.zeros(n_classes, dtype=bool)
        usable[self._trained_classes] = True
        prior = np.zeros(n_classes)
        counts = np.zeros((n_classes, n_classes))
        for seq in sequences_of_classes:
            seq = seq[usable[seq]]
            if len(seq):
                prior[seq[0]] += 1
            for a, b in zip(seq[:-1], seq[1:]):
                if a != b:
                    counts[a, b] += 1
        prior = (prior + _BIGRAM_PSEUDOCOUNT) * usable
        counts = (counts + _BIGRAM_PSEUDOCOUNT) * np.outer(usable, usable)
        np.fill_diagonal(counts, 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            self.class_log_prior_ = np.log(prior / prior.sum())
            rows = counts.sum(axis=1, keepdims=True)
            self.class_log_transitions_ = np.log(np.where(rows > 0, counts / rows, 0.0))

    def motion_labels(self, y):
        """Label head motion by the fitted labeller: the oracle's labels.

        Parameters
        ----------
        y : list of array-like of shape (n_frames_i, n_angles)
            Head motion at the frame rate of the features.

        Returns
        -------
        list of ndarray of shape (n_frames_i,)
            Class indices into ``classes_``, for ``predict(X, labels=...)`` and
            :func:`~sklearn_headmotion.recognition_rate`.
        """
        check_is_fitted(self)
        if self.labeller_ is None:
            raise ValueError(
                "This model was fitted with explicit labels, so it has no labeller to "
                "label head motion with; label it the way the training labels were made."
            )
        return self.labeller_.transform(y)

    # ----------------------------------------------------------- recognition
    def _composite(self):
        """Audio-only composite HMM over all trained classes (standardized units)."""
        n_audio, S = self._n_audio, self.n_states
        classes = self._trained_classes
        n = len(classes) * S
        startprob = np.zeros(n)
        transmat = np.zeros((n, n))
        bigram = np.exp(self.class_log_transitions_)
        for ci, k in enumerate(classes):
            block = slice(ci * S, (ci + 1) * S)
            startprob[ci * S] = np.exp(self.class_log_prior_[k])
            transmat[block, block] = self.class_models_[k].transmat_
            last = ci * S + S - 1
            exit_p = self.exit_probability_[k] if len(classes) > 1 else 0.0
            transmat[last, last] = 1.0 - exit_p
            for cj, k2 in enumerate(classes):
                if k2 != k:
                    transmat[last, cj * S] = exit_p * bigram[k, k2]
        transmat /= transmat.sum(axis=1, keepdims=True)
        models = [self.class_models_[k] for k in classes]
        composite = CompositeHMM(n_components=n, covariance_type="diag", init_params="", params="")
        parts = [audio_mixtures(m, n_audio) for m in models]
        composite.mixture_means = np.concatenate([p[0] for p in parts])
        composite.mixture_variances = np.concatenate([p[1] for p in parts])
        composite.mixture_log_weights = np.concatenate([p[2] for p in parts])
        gaussians = [state_gaussians(m) for m in models]
        composite.means_ = np.concatenate([g[0][:, :n_audio] for g in gaussians])
        composite.covars_ = np.concatenate([g[1][:, :n_audio] for g in gaussians])
        composite.startprob_, composite.transmat_ = startprob, transmat
        composite.n_features = n_audio
        composite.unvoiced_f0 = self._unvoiced_f0
        return composite

    def _check_voicing_columns(self):
        """The F0 masking of the standardized observations, or None."""
        if self.f0_columns is None and self.voicing_column is None:
            return None
        if self.f0_columns is None or self.voicing_column is None:
            raise ValueError(
                "f0_columns and voicing_column go together: give both (the F0 columns are "
                "unobserved where the voicing column is below 0.5), or neither."
            )
        f0 = np.asarray(self.f0_columns, dtype=np.int64).reshape(-1)
        columns = np.append(f0, self.voicing_column)
        if f0.size == 0 or np.any(columns < 0) or np.any(columns >= self._n_audio):
            raise ValueError(
                f"f0_columns {f0.tolist()} and voicing_column {self.voicing_column} must be "
                f"columns of X, which has {self._n_audio}."
            )
        if self.voicing_column in f0:
            raise ValueError("voicing_column cannot also be one of the f0_columns.")
        v = int(self.voicing_column)
        threshold = (_VOICED - self._offset[v]) / self._scale[v]
        return (v, float(threshold), f0)

    def _check_stream_weights(self):
        weights = np.asarray(self.stream_weights, dtype=np.float64).reshape(-1)
        if weights.shape != (self._n_audio,):
            raise ValueError(
                f"stream_weights has {weights.size} values but the model has "
                f"{self._n_audio} audio features; give one weight per feature column."
            )
        if not np.all(np.isfinite(weights)) or np.any(weights < 0):
            raise ValueError(f"stream_weights must be finite and non-negative, got {weights}.")
        return weights

    def _validated_audio(self, X):
        X = validate_sequences(self, X, reset=False, min_frames=1)
        for i, x in enumerate(X):
            if len(x) < self.n_states:
                raise ValueError(
                    f"X[{i}] has {len(x)} frames; the model needs at least "
                    f"n_states={self.n_states} to align a class's states."
                )
        return [(x - self._offset[: self._n_audio]) / self._scale[: self._n_audio] for x in X]

    def _decode(self, X_std):
        """Class and global state index of every frame, by Viterbi on the composite HMM."""
        # Recognition weights act at decoding time: set_params changes them without a refit.
        recognizer = self.recognizer_.weighted(
            self.audio_weight,
            None if self.stream_weights is None else self._check_stream_weights(),
        )
        out = []
        for x in X_std:
            _, states = recognizer.decode(x)
            class_pos, state = np.divmod(states, self.n_states)
            out.append((np.asarray(self._trained_classes)[class_pos], state))
        return out

    def recognize(self, X, return_states=False):
        """Recognize the head-motion class of every frame from the audio alone.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Audio features.
        return_states : bool, default=False
            Also return the state within the class of every frame.

        Returns
        -------
        labels : list of ndarray of shape (n_frames_i,)
            Class indices into ``classes_``.
        states : list of ndarray of shape (n_frames_i,)
            Only with ``return_states``: the state (0 .. n_states - 1) of every frame.
        """
        check_is_fitted(self)
        decoded = self._decode(self._validated_audio(X))
        labels = [lab for lab, _ in decoded]
        return (labels, [s for _, s in decoded]) if return_states else labels

    def _align(self, x_std, labels, i):
        """States of every frame given the class labels (forced alignment per segment)."""
        states = np.empty(len(x_std), dtype=np.int64)
        for start, end, k in runs(labels):
            if k not in self.class_models_:
                raise ValueError(
                    f"labels[{i}] uses class {k}, which the model has no HMM for "
                    f"(trained: {sorted(self.class_models_)})."
                )
            if end - start < self.n_states:
                raise ValueError(
                    f"labels[{i}]: the segment of class {self.classes_[k]!r} at frames "
                    f"{start}-{end} has {end - start} frames, fewer than n_states="
                    f"{self.n_states}; it cannot be aligned to the class's states."
                )
            model = self.class_models_[k]
            log_likelihood = marginal_log_likelihood(model, x_std[start:end], self._n_audio)
            with np.errstate(divide="ignore"):
                log_transmat = np.log(model.transmat_)
            states[start:end] = left_to_right_viterbi(log_likelihood, log_transmat)
        return states

    # ------------------------------------------------------------- synthesis
    def predict(self, X, labels=None):
        """Generate head motion for every utterance.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Audio features.
        labels : list of array-like of shape (n_frames_i,), default=None
            True class labels (oracle condition): each segment is aligned to its class's
            states instead of recognizing the classes.

        Returns
        -------
        list of ndarray of shape (n_frames_i, n_outputs)
            Head motion, in the units of ``y``.
        """
        return [
            generate_trajectory(
                means,
                variances,
                global_variance=self.global_variance,
                gv_mean=self.gv_mean_,
                gv_variance=self.gv_variance_,
                gv_weight=self.gv_weight,
            )
            for means, variances in self._trajectory_statistics(X, labels)
        ]

    def _trajectory_statistics(self, X, labels=None):
        """Per utterance, the head statistics of its decoded (or aligned) states."""
        check_is_fitted(self)
        X_std = self._validated_audio(X)
        if labels is None:
            decoded = self._decode(X_std)
        else:
            labels = check_label_sequences(labels, lengths=[len(x) for x in X_std])
            # Up to two frames of difference (framing edges): the last label is repeated.
            labels = [
                np.pad(lab[: len(x)], (0, max(len(x) - len(lab), 0)), mode="edge")
                for lab, x in zip(labels, X_std)
            ]
            decoded = [
                (lab, self._align(x, lab, i)) for i, (x, lab) in enumerate(zip(X_std, labels))
            ]
        return [self._state_statistics(classes, states) for classes, states in decoded]

    def _state_statistics(self, classes, states):
        n_audio, n_out = self._n_audio, self.n_outputs_
        head = slice(n_audio, n_audio + 3 * n_out)
        means = np.empty((len(classes), 3 * n_out))
        variances = np.empty_like(means)
        for k in np.unique(classes):
            mu, var = state_gaussians(self.class_models_[k])
            rows = classes == k
            means[rows] = mu[states[rows], head]
            variances[rows] = var[states[rows], head]
        scale = self._scale[head]
        means = means * scale + self._offset[head]
        return means, variances * scale**2
