"""The paper's BP network: audio features -> tanh hidden layer -> linear head angles."""

import warnings
from collections.abc import Iterator
from numbers import Integral, Real

import numpy as np
from joblib import effective_n_jobs
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.preprocessing import MinMaxScaler, StandardScaler
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted, validate_data

from .._compat import Interval, StrOptions, _fit_context, available_if
from .._docstrings import Substitution
from .._sequences import (
    SequenceRegressorMixin,
    is_sequence_collection,
    validate_fit_sequences,
    validate_sequences,
)
from ..features import ContextWindow, DeltaStacker
from ..utils._parallel import N_JOBS, one_blas_thread
from ._adam import Adam, adam_epoch
from ._hmm_engine import column_mean_std
from ._mlpg import (
    GLOBAL_VARIANCE_DOC,
    GLOBAL_VARIANCE_METHODS,
    generate_trajectory,
    global_variance_statistics,
)
from ._network import (
    ACTIVATIONS,
    ContextFrames,
    ContextNetwork,
    Network,
    fit_scaler,
    scaled,
)
from ._sampling import TrajectorySamplingMixin
from ._training import train_network


class _WithDeltas(list):
    """Trajectories read with their deltas (``DeltaStacker(order=2)``), computed when read.

    A list (the network's code takes lists of utterances) of the plain angles whose
    items come out delta-stacked, so that the nine-column targets of the whole corpus
    are never held at once.
    """

    def __getitem__(self, index):
        return DeltaStacker(order=2).fit_transform([super().__getitem__(index)])[0]

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def taken(self, indices):
        """The utterances at ``indices``, still read with their deltas."""
        return _WithDeltas(super(_WithDeltas, self).__getitem__(int(i)) for i in indices)


class _Residuals:
    """The fitted network's residuals on the training utterances, one at a time."""

    def __init__(self, network, X, y):
        self.network, self.X, self.y = network, X, y

    def __iter__(self):
        return (self.network._predict_frames(x) - t for x, t in zip(self.X, self.y))


def _uses_minibatches(estimator):
    if estimator.solver != "adam":
        raise AttributeError(
            f'partial_fit trains with mini-batches: it needs solver="adam", not '
            f'solver="{estimator.solver}".'
        )
    return True


@Substitution(global_variance_doc=GLOBAL_VARIANCE_DOC)
class MLPHeadRegressor(SequenceRegressorMixin, BaseEstimator):
    """The paper's BP network: speech features to head angles, frame by frame.

    A three-layer perceptron (``n_features`` inputs, ``hidden_layer_size`` tanh units,
    one linear output per angle) trained on all frames with scaled conjugate gradient
    (:func:`~sklearn_headmotion.models.scg_minimize`, Møller 1993), as MATLAB's
    ``trainscg`` with its defaults: inputs and outputs scaled to [-1, 1], up to 3000
    epochs, early stopping after 6 consecutive epochs without a better loss on a 15%
    validation split, and the best validation weights restored. One epoch is one SCG
    iteration over the whole training set (full batch).

    Two input modes:

    - sequence mode: ``X`` a list of (n_frames_i, n_features) arrays and ``y`` a list of
      (n_frames_i, n_outputs) arrays; the validation split takes whole utterances, never
      frames; ``predict`` returns a list.
    - frame mode: ``X`` a 2-D array whose rows are independent frames; ``y`` 1-D or 2-D;
      the validation split takes random rows.

    Parameters
    ----------
    hidden_layer_size : int, default=80
        Number of hidden units.
    activation : {"tanh", "logistic", "relu"}, default="tanh"
        Hidden activation.
    solver : {"scg", "lbfgs", "adam"}, default="scg"
        ``"scg"``: scaled conjugate gradient; ``"lbfgs"``: scipy's L-BFGS-B (both full
        batch, one iteration an epoch); ``"adam"``: Adam over mini-batches of
        ``batch_size`` frames in a random order, one pass over the frames an epoch, for
        corpora whose full-batch epochs are too slow; with it, :meth:`partial_fit`
        trains on one chunk of utterances at a time.
    max_iter : int, default=3000
        Maximum number of epochs (iterations).
    tol : float, default=1e-6
        SCG and L-BFGS stop when the gradient norm falls below ``tol`` (``trainscg``'s
        ``min_grad``); Adam without early stopping stops when the training loss has not
        improved by ``tol`` for ``n_iter_no_change`` epochs.
    alpha : float, default=0.0
        L2 penalty on the weights.
    scaling : {"minmax", "standard"} or None, default="minmax"
        Scaling of inputs and outputs learned on the training frames: ``"minmax"`` maps
        each column to [-1, 1] (MATLAB's ``mapminmax``), ``"standard"`` to zero mean
        and unit variance; predictions are mapped back.
    early_stopping : bool, default=True
        Hold out ``validation_fraction`` of the data and stop when its loss has not
        improved for ``n_iter_no_change`` epochs.
    validation_fraction : float, default=0.15
        Fraction of utterances (sequence mode) or frames (frame mode) held out.
    n_iter_no_change : int, default=6
        Consecutive validation failures allowed (``trainscg``'s ``max_fail``).
    scg_sigma : float, default=5e-5
        SCG's finite-difference step (``trainscg``'s ``sigma``).
    scg_lambda : float, default=5e-7
        SCG's initial scale parameter (``trainscg``'s ``lambda``).
    batch_size : int, default=256
        Frames per mini-batch (``solver="adam"``).
    learning_rate_init : float, default=0.001
        Adam's step size.
    random_state : int, RandomState instance or None, default=None
        Seeds the weight initialization and the validation split.
    verbose : int, default=0
        Print the losses every ``max(1, 100 // verbose)`` epochs.
    output : {"angles", "trajectory"}, default="angles"
        ``"angles"``: the network predicts the angles of every frame (the paper).
        ``"trajectory"``: it predicts the angles with their delta and delta-delta (the
        windows of :class:`~sklearn_headmotion.DeltaStacker`), and the trajectory is
        generated from them by :func:`~sklearn_headmotion.mlpg`, with per-column
        variances estimated from the training residuals: smooth output by construction,
        as in DNN speech synthesis. Sequence mode only.
    {global_variance_doc}
        It needs ``output="trajectory"``.
    context_width : int, default=0
        Context frames read on each side of every frame (sequence mode only): the
        network's inputs at frame ``t`` are the features of frames ``t + k *
        context_step`` for ``k = -context_width .. context_width``, the first and last
        frames repeated outside the utterance, as after a
        :class:`~sklearn_headmotion.ContextWindow` with these settings (and with the same
        weights, the same predictions to float tolerance). The first layer sums over the
        offsets, so the stacked inputs are never built: training holds the features
        once. 0 reads each frame alone (the paper).
    context_step : int, default=5
        Frames between two context frames; at 100 frames/s, ``context_width=5`` and the
        default step see 250 ms either side.
    context_components : int or None, default=None
        Reduce each frame to this many principal components of the standardized
        training features before its context is read (fitted on the training frames),
        which divides the cost of the first layer by ``n_features / context_components``.
        None reads the features themselves.
    n_jobs : int, default=None
        Threads that compute the loss and gradient of an epoch (or mini-batch) over
        fixed blocks of 4096 frames, each block's products on one BLAS thread; the
        blocks' sums are added in block order, so the fit is the same, bit for bit,
        for every ``n_jobs``. None means 1 unless in a joblib backend context, -1 all
        cores (joblib's convention). It pays for full-batch training (``"scg"``,
        ``"lbfgs"``) and Adam mini-batches of several blocks.

    Attributes
    ----------
    coefs_ : list of ndarray
        Weight matrices, shapes (n_features, hidden_layer_size) and
        (hidden_layer_size, n_outputs), in the scaled space.
    intercepts_ : list of ndarray
        Bias vectors.
    loss_curve_ : list of float
        Training objective after every epoch.
    validation_scores_ : list of float or None
        R² on the validation data after every epoch (None without early stopping).
    best_validation_score_ : float or None
        The best of ``validation_scores_``; its weights are the ones kept.
    n_iter_ : int
        Epochs run.
    stop_reason_ : str
        Why training stopped.
    n_features_in_ : int
        Number of input features.
    n_outputs_ : int
        Number of outputs (angles).
    residual_variance_ : ndarray of shape (3 * n_outputs,) or None
        With ``output="trajectory"``: variance of the training residuals of every
        network output (angles, deltas, delta-deltas), the variances of parameter
        generation.
    gv_mean_, gv_variance_ : ndarray of shape (n_outputs,) or None
        Global-variance statistics of the training utterances (with
        ``output="trajectory"``). ``global_variance`` and ``gv_weight`` act at generation
        time, so changing them on a fitted model with ``set_params`` changes
        ``predict`` without refitting.

    References
    ----------
    .. [1] "Head motion generation for speech-driven talking avatar", Journal of
           Tsinghua University (Science and Technology) 53(6), 2013.
    .. [2] M. F. Moller, "A scaled conjugate gradient algorithm for fast supervised
           learning", Neural Networks 6(4), 1993.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import MLPHeadRegressor
    >>> rng = np.random.default_rng(0)
    >>> X = [rng.normal(size=(200, 4)) for _ in range(10)]
    >>> y = [np.tanh(x[:, :3]) * 10 for x in X]
    >>> model = MLPHeadRegressor(hidden_layer_size=10, max_iter=200, random_state=0)
    >>> pred = model.fit(X, y).predict(X[:2])
    >>> [p.shape for p in pred]
    [(200, 3), (200, 3)]
    """

    _parameter_constraints = {
        "hidden_layer_size": [Interval(Integral, 1, None, closed="left")],
        "activation": [StrOptions(set(ACTIVATIONS))],
        "solver": [StrOptions({"scg", "lbfgs", "adam"})],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "tol": [Interval(Real, 0, None, closed="left")],
        "alpha": [Interval(Real, 0, None, closed="left")],
        "scaling": [StrOptions({"minmax", "standard"}), None],
        "early_stopping": ["boolean"],
        "validation_fraction": [Interval(Real, 0, 1, closed="neither")],
        "n_iter_no_change": [Interval(Integral, 1, None, closed="left")],
        "scg_sigma": [Interval(Real, 0, None, closed="neither")],
        "scg_lambda": [Interval(Real, 0, None, closed="neither")],
        "batch_size": [Interval(Integral, 1, None, closed="left")],
        "learning_rate_init": [Interval(Real, 0, None, closed="neither")],
        "random_state": ["random_state"],
        "verbose": ["verbose"],
        "output": [StrOptions({"angles", "trajectory"})],
        "global_variance": [StrOptions(set(GLOBAL_VARIANCE_METHODS)), None],
        "gv_weight": [Interval(Real, 0, None, closed="left")],
        "context_width": [Interval(Integral, 0, None, closed="left")],
        "context_step": [Interval(Integral, 1, None, closed="left")],
        "context_components": [Interval(Integral, 1, None, closed="left"), None],
        "n_jobs": N_JOBS,
    }

    def __init__(
        self,
        *,
        hidden_layer_size=80,
        activation="tanh",
        solver="scg",
        max_iter=3000,
        tol=1e-6,
        alpha=0.0,
        scaling="minmax",
        early_stopping=True,
        validation_fraction=0.15,
        n_iter_no_change=6,
        scg_sigma=5e-5,
        scg_lambda=5e-7,
        batch_size=256,
        learning_rate_init=0.001,
        random_state=None,
        verbose=0,
        output="angles",
        global_variance=None,
        gv_weight=1.0,
        context_width=0,
        context_step=5,
        context_components=None,
        n_jobs=None,
    ):
        self.hidden_layer_size = hidden_layer_size
        self.activation = activation
        self.solver = solver
        self.max_iter = max_iter
        self.tol = tol
        self.alpha = alpha
        self.scaling = scaling
        self.early_stopping = early_stopping
        self.validation_fraction = validation_fraction
        self.n_iter_no_change = n_iter_no_change
        self.scg_sigma = scg_sigma
        self.scg_lambda = scg_lambda
        self.batch_size = batch_size
        self.learning_rate_init = learning_rate_init
        self.random_state = random_state
        self.verbose = verbose
        self.output = output
        self.global_variance = global_variance
        self.gv_weight = gv_weight
        self.context_width = context_width
        self.context_step = context_step
        self.context_components = context_components
        self.n_jobs = n_jobs

    @_fit_context(prefer_skip_nested_validation=True)
    @one_blas_thread
    def fit(self, X, y):
        """Train the network.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features) or array-like of shape \
                (n_frames, n_features)
            Audio features per utterance (sequence mode) or per frame (frame mode).
        y : list of array-like of shape (n_frames_i, n_outputs) or array-like of shape \
                (n_frames,) or (n_frames, n_outputs)
            Head angles, matching ``X``.

        Returns
        -------
        self : MLPHeadRegressor
            The fitted network.
        """
        self._check_global_variance()
        X, y, y_1d = self._validated_training_data(X, y, reset=True)
        rng = check_random_state(self.random_state)
        trajectory = self.output == "trajectory"
        self.residual_variance_ = self.gv_mean_ = self.gv_variance_ = None
        self._optimizer = None
        n_outputs = y[0].shape[1] if isinstance(y, list) else y.shape[1]
        if isinstance(X, list):
            if trajectory:
                # Kept whatever global_variance says: it acts at generation time.
                self.gv_mean_, self.gv_variance_ = global_variance_statistics(y)
                y = _WithDeltas(y)
            train, valid = self._split(len(X), rng, unit="utterances")
            # Lists, not concatenated copies: the scaled float32 matrices below are the
            # only copies of the training frames.
            X_train, y_train = (
                [X[i] for i in train],
                y.taken(train) if trajectory else [y[i] for i in train],
            )
            if valid is not None:
                X_valid = [X[i] for i in valid]
                y_valid = y.taken(valid) if trajectory else [y[i] for i in valid]
        else:
            train, valid = self._split(len(X), rng, unit="frames")
            X_train, y_train = X[train], y[train]
            if valid is not None:
                X_valid, y_valid = X[valid], y[valid]
        network = self._start_network(X_train, y_train, n_outputs, y_1d)
        Xs, ys = self._network_inputs(X_train), scaled(self._y_scaler, y_train)
        validation = None
        if valid is not None:
            validation = (self._network_inputs(X_valid), scaled(self._y_scaler, y_valid))
        theta = train_network(self, network, network.init_params(rng), Xs, ys, validation, rng)
        W1, b1, W2, b2 = network.unpack(theta, dtype=np.float64)
        self.coefs_, self.intercepts_ = [W1, W2], [b1, b2]
        self._network = network
        if trajectory:
            _, spread = column_mean_std(_Residuals(self, X_train, y_train).__iter__)
            self.residual_variance_ = np.maximum(spread**2, 1e-12)
        return self

    @available_if(_uses_minibatches)
    @_fit_context(prefer_skip_nested_validation=True)
    @one_blas_thread
    def partial_fit(self, X, y):
        """Train for one epoch of Adam on a chunk of the data, as scikit-learn's MLPs do.

        The first call (or the first after ``fit`` with another solver) starts the
        network: it fits the input and output scaling on this chunk (so make the first
        chunk representative, e.g. utterances drawn across the corpus) and initializes
        the weights from ``random_state``; every call then makes one pass of mini-batch
        Adam steps over the chunk's frames, continuing the optimizer's state. There is no
        early stopping: hold utterances out yourself and stop when their score stops
        improving. A corpus larger than memory trains this way chunk by chunk, e.g. from
        :func:`~sklearn_headmotion.features.cached_features`. Only with ``solver="adam"``
        (as scikit-learn's MLPs, the method exists for the stochastic solver only), and
        ``output="angles"``.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features) or array-like of shape \
                (n_frames, n_features)
            Audio features of the chunk's utterances or frames.
        y : list of array-like of shape (n_frames_i, n_outputs) or array-like
            Their head angles.

        Returns
        -------
        self : MLPHeadRegressor
            The network after one more epoch.
        """
        if self.output != "angles":
            raise ValueError(
                'partial_fit supports output="angles" only: the trajectory output needs '
                "statistics of the whole training set (use fit)."
            )
        first = getattr(self, "_optimizer", None) is None or not hasattr(self, "_network")
        X_train, y_train, y_1d = self._validated_training_data(X, y, reset=first)
        n_outputs = y_train[0].shape[1] if isinstance(y_train, list) else y_train.shape[1]
        if first:
            self._start_partial_fit(X_train, y_train, n_outputs, y_1d)
        elif n_outputs != self.n_outputs_:
            raise ValueError(
                f"y has {n_outputs} outputs, but the network was started with {self.n_outputs_}."
            )
        network = self._network
        theta = network.pack(
            [self.coefs_[0], self.intercepts_[0], self.coefs_[1], self.intercepts_[1]]
        )
        Xs, ys = self._network_inputs(X_train), scaled(self._y_scaler, y_train)
        with network.threads(effective_n_jobs(self.n_jobs)):
            loss = adam_epoch(
                network.loss_and_grad, theta, Xs, ys, self._optimizer, self.batch_size, self._rng
            )
        W1, b1, W2, b2 = network.unpack(theta, dtype=np.float64)
        self.coefs_, self.intercepts_ = [W1, W2], [b1, b2]
        self.loss_curve_.append(loss)
        self.n_iter_ += 1
        return self

    def _check_global_variance(self):
        if self.global_variance is not None and self.output != "trajectory":
            raise ValueError(
                f'global_variance="{self.global_variance}" needs output="trajectory": the '
                "global variance belongs to parameter generation, which frame-wise angles "
                "skip."
            )

    def _validated_training_data(self, X, y, reset):
        """Training sequences (lists) or frames (arrays, 2-D y), and whether y was 1-D."""
        for name, value in (("X", X), ("y", y)):
            if isinstance(value, Iterator):
                raise TypeError(
                    f"{name} must be a list (one sequence per utterance) or an array, not "
                    f"{type(value).__name__}; pass list(...)."
                )
        y_is_sequences = isinstance(y, (list, tuple)) and any(
            isinstance(t, np.ndarray) and t.ndim == 2 for t in y
        )
        if y_is_sequences and not is_sequence_collection(X):
            raise ValueError(
                "X is one frame matrix but y is a list of sequences: give both as lists "
                "(one array per utterance) or both as frame arrays."
            )
        if is_sequence_collection(X):
            X, y = validate_fit_sequences(self, X, y, reset=reset)
            return list(X), list(y), False
        self._check_frame_mode("X and y as lists")
        X, y = validate_data(self, X, y, reset=reset, multi_output=True, y_numeric=True)
        return X, y.reshape(len(y), -1).astype(np.float64), y.ndim == 1

    def _check_frame_mode(self, given):
        """A ValueError for frame-mode data when the settings need whole utterances."""
        for needs, why in (
            (self.output == "trajectory", 'output="trajectory" generates whole utterances'),
            (self._reads_context(), "the context of a frame is read in its utterance"),
        ):
            if needs:
                raise ValueError(
                    f"{why}: give {given} of sequences, one per utterance, not a frame matrix."
                )

    def _reads_context(self):
        return self.context_width > 0 or self.context_components is not None

    def _start_network(self, X_train, y_train, n_outputs, y_1d):
        """Scaling fitted on the training frames and a network of the right shape.

        The start-up that ``fit`` and ``partial_fit`` share; ``y_train`` may hold more
        columns than ``n_outputs`` (the deltas of the trajectory output).
        """
        self._y_1d = y_1d
        self.n_outputs_ = n_outputs
        self._y_scaler = fit_scaler(self._make_scaler(), y_train)
        n_targets = y_train[0].shape[1] if isinstance(y_train, list) else y_train.shape[1]
        if not self._reads_context():
            self._x_scaler = fit_scaler(self._make_scaler(), X_train)
            self._network = Network(
                self.n_features_in_,
                self.hidden_layer_size,
                n_targets,
                self.activation,
                self.alpha,
            )
            return self._network
        self._network = self._start_context_network(X_train, n_targets)
        return self._network

    def _start_context_network(self, X_train, n_targets):
        """The network reading its own context, its inputs' scaling fitted as stacked."""
        self._fit_projection(X_train)
        window = ContextWindow(width=self.context_width, step=self.context_step)
        self._context_offsets = window.fit(X_train[:1]).offsets_
        # The scaling of every stacked column, fitted one utterance's context at a time.
        stacked = (window._stack(self._project(x)) for x in X_train)
        self._x_scaler = fit_scaler(self._make_scaler(), stacked)
        n_columns = len(self._context_offsets) * self._n_reduced
        shift = self._x_scaler.transform(np.zeros((1, n_columns)))[0]
        scale = self._x_scaler.transform(np.ones((1, n_columns)))[0] - shift
        scale = scale.reshape(len(self._context_offsets), -1)
        shift = shift.reshape(scale.shape)
        # The frames are stored scaled as the centre offset's columns (well within
        # float32's range); the other offsets' scalings are relative to it.
        centre = self.context_width
        self._frame_scaling = (scale[centre], shift[centre])
        relative = scale / scale[centre]
        return ContextNetwork(
            self.hidden_layer_size,
            n_targets,
            self.activation,
            self.alpha,
            scale=relative,
            shift=shift - relative * shift[centre],
        )

    def _fit_projection(self, X):
        """Principal axes of the standardized training frames (``context_components``)."""
        self._n_reduced = self.n_features_in_
        self._projection = None
        if self.context_components is None:
            return
        if self.context_components > self.n_features_in_:
            raise ValueError(
                f"context_components={self.context_components} is more than the "
                f"{self.n_features_in_} input features."
            )
        # Moments utterance by utterance: no concatenated copy of the frames.
        n = sum(len(x) for x in X)
        mean = sum(x.sum(axis=0) for x in X) / n
        std = np.sqrt(sum(np.square(x - mean).sum(axis=0) for x in X) / n)
        std[std < 1e-12] = 1.0  # a constant feature adds nothing, and no NaN
        standardized = ((x - mean) / std for x in X)
        covariance = sum(z.T @ z for z in standardized) / n
        _, vectors = np.linalg.eigh(covariance)
        axes = vectors[:, ::-1][:, : self.context_components]
        # A sign per axis that does not depend on the eigensolver: largest loading > 0.
        axes *= np.sign(axes[np.argmax(np.abs(axes), axis=0), np.arange(axes.shape[1])])
        self._projection = (mean, std, axes)
        self._n_reduced = self.context_components

    def _project(self, x):
        if self._projection is None:
            return x
        mean, std, axes = self._projection
        return ((x - mean) / std) @ axes

    def _network_inputs(self, X, dtype=np.float32):
        """What the network reads for a list of utterances (or a frame matrix).

        Without context: the scaled frames as one matrix. With context: the frames
        projected, scaled and edge-padded (:class:`ContextFrames`).
        """
        if not self._reads_context():
            if isinstance(X, np.ndarray):
                return self._x_scaler.transform(X).astype(dtype)
            return scaled(self._x_scaler, X)
        scale, shift = self._frame_scaling
        return ContextFrames(
            X,
            self._context_offsets,
            transform=lambda x: self._project(x) * scale + shift,
            dtype=dtype,
        )

    def _start_partial_fit(self, X_train, y_train, n_outputs, y_1d):
        """Scaling, weights and optimizer of a network that partial_fit starts."""
        self._rng = check_random_state(self.random_state)
        network = self._start_network(X_train, y_train, n_outputs, y_1d)
        W1, b1, W2, b2 = network.unpack(network.init_params(self._rng), dtype=np.float64)
        self.coefs_, self.intercepts_ = [W1, W2], [b1, b2]
        self._optimizer = Adam(network.n_params, self.learning_rate_init)
        self.loss_curve_, self.validation_scores_, self.best_validation_score_ = [], None, None
        self.n_iter_, self.stop_reason_ = 0, "partial_fit"
        self.residual_variance_ = self.gv_mean_ = self.gv_variance_ = None

    def _make_scaler(self):
        if self.scaling == "minmax":
            return MinMaxScaler(feature_range=(-1, 1), clip=False)
        if self.scaling == "standard":
            return StandardScaler()
        return StandardScaler(with_mean=False, with_std=False)

    def _split(self, n, rng, unit):
        if not self.early_stopping:
            return np.arange(n), None
        n_valid = int(round(self.validation_fraction * n))
        if n_valid < 1 or n - n_valid < 1:
            # A small corpus (a few clips of one's own) still trains: without the split.
            side = "validation" if n_valid < 1 else "training"
            warnings.warn(
                f"early_stopping holds out validation_fraction={self.validation_fraction} "
                f"of the {unit}, but with {n} {unit} no {side} {unit[:-1]} would be left: "
                f"early stopping is off for this fit, which runs max_iter={self.max_iter} "
                "epochs on all of them.",
                UserWarning,
                stacklevel=4,
            )
            return np.arange(n), None
        order = rng.permutation(n)
        return np.sort(order[n_valid:]), np.sort(order[:n_valid])

    @one_blas_thread
    def predict(self, X):
        """Predict head angles frame by frame.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features) or array-like of shape \
                (n_frames, n_features)
            Audio features, in the mode used for ``fit`` or the other one.

        Returns
        -------
        list of ndarray of shape (n_frames_i, n_outputs) or ndarray
            Predictions: a list in sequence mode (generated trajectories with
            ``output="trajectory"``), an array in frame mode (1-D if ``y`` was 1-D in
            ``fit``).
        """
        check_is_fitted(self)
        self._check_global_variance()  # set_params after fit must not be ignored
        if is_sequence_collection(X):
            # Utterance by utterance: no copy of all frames, nor of all hidden activations.
            outputs = [self._predict_frames(x) for x in validate_sequences(self, X, reset=False)]
            if self.output == "angles":
                return outputs
            return [self._generate(out) for out in outputs]
        self._check_frame_mode("X as a list")
        frames = validate_data(self, X, reset=False)
        out = self._predict_frames(frames)
        return out[:, 0] if self._y_1d else out

    @one_blas_thread
    def _trajectory_statistics(self, X):
        """Per utterance, the predicted means and residual variances of its features."""
        outputs = [self._predict_frames(x) for x in validate_sequences(self, X, reset=False)]
        return [(out, np.broadcast_to(self.residual_variance_, out.shape)) for out in outputs]

    sample = available_if(lambda self: self.output == "trajectory")(TrajectorySamplingMixin.sample)

    def _generate(self, out):
        """The smooth trajectory of one utterance from the predicted dynamic features."""
        variances = np.broadcast_to(self.residual_variance_, out.shape)
        return generate_trajectory(
            out,
            variances,
            global_variance=self.global_variance,
            gv_mean=self.gv_mean_,
            gv_variance=self.gv_variance_,
            gv_weight=self.gv_weight,
        )

    def _predict_frames(self, frames):
        # float64 here: predictions must not depend on how frames are batched.
        Xs = self._network_inputs([frames] if self._reads_context() else frames, np.float64)
        theta = self._network.pack(
            [self.coefs_[0], self.intercepts_[0], self.coefs_[1], self.intercepts_[1]]
        )
        out = self._network.forward(theta, Xs)
        return self._y_scaler.inverse_transform(out)

    def score(self, X, y, sample_weight=None):
        """R² of the predictions: pooled over frames in sequence mode.

        Parameters
        ----------
        X : list of array-like or array-like of shape (n_frames, n_features)
            Audio features.
        y : list of array-like or array-like
            True head angles.
        sample_weight : array-like of shape (n_frames,), default=None
            Frame weights (frame mode only).

        Returns
        -------
        float
            Coefficient of determination.
        """
        if is_sequence_collection(X):
            return SequenceRegressorMixin.score(self, X, y, sample_weight)
        return RegressorMixin.score(self, X, y, sample_weight=sample_weight)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.three_d_array = True  # sequence collections too
        tags.target_tags.multi_output = True
        return tags
