"""hmmlearn-engine code of the trajectory HMMs: training one class, fast densities, decoding.

Kept apart from the estimator (``_hmm.py``), as hmmlearn keeps its emissions apart from
its models: what is here works on standardized joint (audio + head) frames and knows
nothing of utterances, labels or scikit-learn.
"""

import contextlib
import copy
import logging

import numpy as np
from hmmlearn import _hmmc, hmm
from scipy.special import logsumexp


def flat_start(segments, n_states):
    """Per-state frames of a flat start (views): each segment cut into n_states chunks."""
    chunks = [[] for _ in range(n_states)]
    for seg in segments:
        edges = np.linspace(0, len(seg), n_states + 1).round().astype(int)
        for s in range(n_states):
            chunks[s].append(seg[edges[s] : edges[s + 1]])
    return chunks


def column_mean_std(sequences):
    """Mean and standard deviation of every column over all frames, without stacking them.

    ``sequences()`` gives the sequences anew for each of the two passes (the mean, then
    the squared deviations), as ``np.std`` of the stacked frames computes, so only one
    sequence's temporaries exist at a time.
    """
    n, total = 0, 0.0
    with np.errstate(over="ignore", invalid="ignore"):
        for seq in sequences():
            n += len(seq)
            total = total + seq.sum(axis=0)
        mean = total / n
        squares = sum(np.square(seq - mean).sum(axis=0) for seq in sequences())
    return mean, np.sqrt(squares / n)


def train_class(
    data, lengths, n_states, n_mix, max_iter, tol, min_covar, seed, verbose, unvoiced_f0=None
):
    """Train one left-to-right HMM (GaussianHMM or GMMHMM) from a flat start.

    With ``unvoiced_f0``, a mixture HMM (one component for ``n_mix=1``) whose F0 columns
    are unobserved in unvoiced frames, in the E- and the M-step.
    """
    segments = np.split(data, np.cumsum(lengths)[:-1])
    moments = [column_mean_std(lambda c=c: c) for c in flat_start(segments, n_states)]
    means = np.array([mean for mean, _ in moments])
    variances = np.array([std**2 for _, std in moments]) + min_covar
    # Left-to-right: stay or advance; the expected stay from the flat start's chunk length.
    mean_length = np.mean(lengths) / n_states
    stay = 1.0 - 1.0 / max(mean_length, 1.0 + 1e-6)
    transmat = np.diag(np.full(n_states, stay)) + np.diag(np.full(n_states - 1, 1 - stay), 1)
    transmat[-1, -1] = 1.0
    startprob = np.zeros(n_states)
    startprob[0] = 1.0
    common = {
        "n_components": n_states,
        "covariance_type": "diag",
        "min_covar": min_covar,
        "n_iter": max_iter,
        "tol": tol,
        "verbose": bool(verbose),
        "init_params": "",
        "random_state": seed,
    }
    if n_mix == 1 and unvoiced_f0 is None:
        model = FastGaussianHMM(params="tmc", **common)
        model.means_, model.covars_ = means, variances
    else:
        rng = np.random.RandomState(seed)
        model = FastGMMHMM(n_mix=n_mix, params="tmcw", **common)
        model.unvoiced_f0 = unvoiced_f0
        # Mixture components start around the state mean, spread along its deviation.
        spread = rng.uniform(-0.5, 0.5, size=(n_states, n_mix, means.shape[1]))
        offsets = spread if n_mix > 1 else np.zeros_like(spread)
        model.means_ = means[:, None, :] + offsets * np.sqrt(variances)[:, None, :]
        model.covars_ = np.repeat(variances[:, None, :], n_mix, axis=1)
        model.weights_ = np.full((n_states, n_mix), 1.0 / n_mix)
    model.startprob_, model.transmat_ = startprob, transmat
    mixture = isinstance(model, hmm.GMMHMM)
    start = {name: np.array(getattr(model, name), copy=True) for name in _STATE_PARAMS[mixture]}
    # Divisions by zero for states or mixture components without data are repaired below.
    with quiet_hmmlearn(), np.errstate(divide="ignore", invalid="ignore"):
        model.fit(data, lengths)
    if hasattr(model, "forget_density_cache"):  # the vectorized E-step's
        model.forget_density_cache()
    restore_unvisited_states(model, start, transmat)
    return model


@contextlib.contextmanager
def quiet_hmmlearn():
    """Silence hmmlearn's log line for EM steps that lose ~1e-7 to rounding."""
    logger = logging.getLogger("hmmlearn.base")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(level)


# Weight of a mixture component that EM left without data: out of use, log still finite.
_EMPTY_COMPONENT_WEIGHT = 1e-10

# Per-state parameters of the two model types, as hmmlearn stores them (a diagonal
# GaussianHMM keeps its variances in `_covars_`; `covars_` expands them to matrices).
_STATE_PARAMS = {False: ("means_", "_covars_"), True: ("means_", "covars_", "weights_")}


def restore_unvisited_states(model, start, transmat):
    """Repair what EM left without data, instead of letting NaN spread.

    With well-separated data a state, or one Gaussian of a state's mixture, can end up
    with no frames assigned; hmmlearn then divides zero by zero. A mixture component
    without data gets a negligible weight (1e-10, not 0, whose logarithm hmmlearn would
    warn about) and its start parameters, so it stays finite; a state
    without data keeps its flat-start parameters and transitions.
    """
    if "weights_" in start:
        means, covars = np.array(model.means_), np.array(model.covars_)
        weights = np.array(model.weights_)
        empty = ~(np.all(np.isfinite(means), axis=-1) & np.all(np.isfinite(covars), axis=-1))
        empty |= ~np.isfinite(weights)
        if empty.any():
            means[empty], covars[empty], weights[empty] = (
                start["means_"][empty],
                start["covars_"][empty],
                _EMPTY_COMPONENT_WEIGHT,
            )
            totals = weights.sum(axis=1, keepdims=True)
            weights = np.where(totals > 0, weights / np.where(totals > 0, totals, 1.0), weights)
            model.means_, model.covars_, model.weights_ = means, covars, weights
    unvisited = ~np.isclose(model.transmat_.sum(axis=1), 1.0)
    for name in start:
        values = getattr(model, name)
        unvisited |= ~np.all(np.isfinite(values), axis=tuple(range(1, values.ndim)))
    if "weights_" in start:
        unvisited |= ~np.isclose(model.weights_.sum(axis=1), 1.0)
    if not unvisited.any():
        return
    repaired = model.transmat_.copy()
    repaired[unvisited] = transmat[unvisited]
    model.transmat_ = repaired
    for name, initial in start.items():
        values = np.array(getattr(model, name), copy=True)
        values[unvisited] = initial[unvisited]
        setattr(model, name, values)


def state_gaussians(model):
    """Per-state mean and variance (a GMM state is moment-matched to one Gaussian)."""
    if isinstance(model, hmm.GMMHMM):
        w = model.weights_[:, :, None]
        means = np.sum(w * model.means_, axis=1)
        second = np.sum(w * (model.covars_ + model.means_**2), axis=1)
        return means, second - means**2
    return model.means_, np.array([np.diag(c) for c in model.covars_])


def audio_mixtures(model, n_audio):
    """Means, variances (n_states, n_mix, n_audio) and log mixture weights of the audio part.

    A single-Gaussian state is a mixture of one component.
    """
    if isinstance(model, hmm.GMMHMM):
        return (
            model.means_[:, :, :n_audio],
            model.covars_[:, :, :n_audio],
            np.log(model.weights_),
        )
    means, variances = state_gaussians(model)
    n_states = len(means)
    return (
        means[:, None, :n_audio],
        variances[:, None, :n_audio],
        np.zeros((n_states, 1)),
    )


def mixture_log_likelihood(
    X, means, variances, log_weights, column_weights=None, unvoiced_f0=None
):
    """Log-likelihood (n_frames, n_states) of frames under diagonal Gaussian mixtures.

    ``column_weights`` scales each column's log-density (HTK/HTS stream weights: a
    stream of columns with weight ``w`` counts as ``w`` times its log-likelihood).
    """
    n_states, n_mix, n_dims = means.shape
    per_component = diag_log_density(
        X,
        means.reshape(n_states * n_mix, n_dims),
        variances.reshape(n_states * n_mix, n_dims),
        column_weights,
        observed_columns(X, unvoiced_f0),
    ).reshape(len(X), n_states, n_mix)
    if n_mix == 1:
        return per_component[:, :, 0] + log_weights[None, :, 0]
    return logsumexp(per_component + log_weights[None], axis=-1)


def marginal_log_likelihood(model, X, n_audio):
    """Log-likelihood (n_frames, n_states) of audio frames under each state's audio part."""
    unvoiced_f0 = getattr(model, "unvoiced_f0", None)
    return mixture_log_likelihood(X, *audio_mixtures(model, n_audio), None, unvoiced_f0)


def diag_log_density(X, means, variances, column_weights=None, observed=None):
    """log N(x; mean_s, diag(var_s)) for every frame and state, with matrix products.

    With ``column_weights``, each column's term is multiplied by its weight; with
    ``observed`` (an (n_frames, n_columns) 0/1 array), a frame's unobserved columns add
    nothing (their Gaussian is marginalised out, as an MSD stream's absent space).
    """
    precision = 1.0 / variances
    log_norm = np.log(2 * np.pi * variances)
    if column_weights is not None:
        precision = precision * column_weights
        log_norm = log_norm * column_weights
    constant = means**2 * precision + log_norm
    if observed is None:
        return -0.5 * (
            (X**2) @ precision.T - 2.0 * X @ (means * precision).T + np.sum(constant, axis=1)
        )
    Xo = X * observed
    return -0.5 * (
        (Xo * X) @ precision.T - 2.0 * Xo @ (means * precision).T + observed @ constant.T
    )


def observed_columns(X, unvoiced_f0):
    """0/1 mask of the observed columns: F0 columns are unobserved in unvoiced frames.

    ``unvoiced_f0`` is ``(voicing column, threshold, F0 columns)`` in the units of ``X``,
    or None (everything observed).
    """
    if unvoiced_f0 is None:
        return None
    column, threshold, f0_columns = unvoiced_f0
    observed = np.ones(X.shape)
    observed[np.ix_(X[:, column] < threshold, f0_columns)] = 0.0
    return observed


#: Most frames of one E-step batch: a class's sequences are taken this many frames at a
#: time (its densities, lattices and posteriors exist for one batch only), so that the
#: memory of a fit does not grow with the corpus; a class of fewer frames runs in one
#: batch, as before (the sums of a larger one differ from before at rounding level).
ESTEP_FRAMES = 2**16


class _BatchedEStep:
    """An hmmlearn E-step over many sequences at once, but the forward-backward recursions.

    hmmlearn's runs sequence by sequence: the densities, two log-sum-exps and the
    statistics' products once per sequence (thousands per fit, a class's segments being
    short). Here the frame log-likelihoods (``_compute_log_likelihood``), the state
    posteriors and the emission statistics (``_accumulate_emissions``) are computed once
    over the frames of a batch of sequences (:data:`ESTEP_FRAMES` frames at most); only
    hmmlearn's compiled forward, backward and transition sums run per sequence. The same
    EM, to rounding.
    """

    def _do_estep(self, X, lengths):
        if self.implementation != "log":
            return super()._do_estep(X, lengths)
        stats = self._initialize_sufficient_statistics()
        bounds = np.concatenate([[0], np.cumsum([len(X)] if lengths is None else lengths)])
        log_prob = 0.0
        for first, last in _batches(bounds, ESTEP_FRAMES):
            log_prob += self._estep_batch(
                stats, X[bounds[first] : bounds[last]], bounds[first : last + 1] - bounds[first]
            )
        return stats, log_prob

    def _estep_batch(self, stats, X, bounds):
        """The E-step of consecutive sequences ``X`` (split at ``bounds``) into ``stats``."""
        log_frameprob = self._compute_log_likelihood(X)
        fwdlattice, bwdlattice = np.empty_like(log_frameprob), np.empty_like(log_frameprob)
        log_prob = 0.0
        for start, stop in zip(bounds[:-1], bounds[1:]):
            frames = log_frameprob[start:stop]
            sequence_log_prob, fwdlattice[start:stop] = _hmmc.forward_log(
                self.startprob_, self.transmat_, frames
            )
            bwdlattice[start:stop] = _hmmc.backward_log(self.startprob_, self.transmat_, frames)
            log_prob += sequence_log_prob
        log_gamma = fwdlattice + bwdlattice
        with np.errstate(under="ignore"):
            log_gamma -= logsumexp(log_gamma, axis=1, keepdims=True)
            posteriors = np.exp(log_gamma)
        for start, stop in zip(bounds[:-1], bounds[1:]):
            rows = slice(start, stop)
            self._accumulate_sufficient_statistics_log(
                stats=stats,
                X=X[rows],
                lattice=log_frameprob[rows],
                posteriors=posteriors[rows],
                fwdlattice=fwdlattice[rows],
                bwdlattice=bwdlattice[rows],
            )
        self._accumulate_emissions(stats, X, posteriors)
        return log_prob


def _batches(bounds, max_frames):
    """Runs ``(first, last)`` of sequences (``bounds``: their cumulative ends from 0) of
    at most ``max_frames`` frames each (a longer sequence alone); all of them in one run
    when they fit."""
    first, n = 0, len(bounds) - 1
    while first < n:
        last = first + 1
        while last < n and bounds[last + 1] - bounds[first] <= max_frames:
            last += 1
        yield first, last
        first = last


class FastGaussianHMM(_BatchedEStep, hmm.GaussianHMM):
    """hmmlearn's diagonal GaussianHMM with the E-step over all sequences at once.

    The densities come from matrix products (:func:`diag_log_density`) and the mean and
    variance statistics from one posterior-weighted product over all frames, as
    hmmlearn's ``_accumulate_sufficient_statistics`` computes them sequence by sequence.
    """

    def _compute_log_likelihood(self, X):
        return diag_log_density(X, self.means_, self._covars_)

    def _accumulate_emissions(self, stats, X, posteriors):
        """The means' and variances' statistics of frames ``X``."""
        if self._needs_sufficient_statistics_for_mean():
            stats["post"] += posteriors.sum(axis=0)
            stats["obs"] += posteriors.T @ X
        if self._needs_sufficient_statistics_for_covars():
            stats["obs**2"] += posteriors.T @ X**2


class FastGMMHMM(_BatchedEStep, hmm.GMMHMM):
    """hmmlearn's diagonal GMMHMM with its E-step vectorized over states and components.

    hmmlearn computes the component densities state by state with broadcast arrays of
    shape (n_frames, n_mix, n_features), twice per EM iteration, and the covariance
    statistics from an array of shape (n_frames, n_states, n_mix, n_features). Here
    the densities of all states and components come from three matrix products (and
    are computed once per sequence and iteration), and the statistics from the
    posterior-weighted sums of ``x`` and ``x**2``: the same EM, several times faster.
    Initialization is the flat start's alone (see ``_init``).
    """

    #: ``(voicing column, threshold, F0 columns)``: F0 unobserved in unvoiced frames.
    unvoiced_f0 = None

    def _init(self, X, lengths=None):
        # The flat start sets every parameter; hmmlearn's own _init would run K-means
        # on all frames anyway (most of the training time, and the global NumPy RNG in
        # one branch), then keep none of it.
        super(hmm.GMMHMM, self)._init(X, lengths)
        self._init_covar_priors()
        self._fix_priors_shape()

    def forget_density_cache(self):
        """Drop the densities kept for the E-step: a fitted model holds parameters only."""
        self.__dict__.pop("_density_cache", None)

    def __getstate__(self):
        state = dict(super().__getstate__())  # scikit-learn's, with its version tag
        state.pop("_density_cache", None)
        return state

    def _component_log_densities(self, X):
        """Weighted log-densities (n_frames, n_states, n_mix), cached for the E-step.

        The E-step of one sequence asks twice (its lattice, then its statistics); the
        cache holds the last sequence's, and is dropped after fitting and decoding.
        """
        cache = getattr(self, "_density_cache", None)
        if cache is not None and cache[0] is X and cache[1] is self.means_:
            return cache[2]
        n_states, n_mix, n_dims = self.means_.shape
        log_dens = diag_log_density(
            X,
            self.means_.reshape(n_states * n_mix, n_dims),
            self.covars_.reshape(n_states * n_mix, n_dims),
            observed=observed_columns(X, self.unvoiced_f0),
        ).reshape(len(X), n_states, n_mix)
        with np.errstate(divide="ignore"):
            log_dens += np.log(self.weights_)[None]
        self._density_cache = (X, self.means_, log_dens)
        return log_dens

    def _compute_log_likelihood(self, X):
        with np.errstate(under="ignore"):
            return logsumexp(self._component_log_densities(X), axis=-1)

    def _initialize_sufficient_statistics(self):
        stats = super()._initialize_sufficient_statistics()
        if self.unvoiced_f0 is not None:
            stats["observed_sum"] = np.zeros_like(self.means_)
        return stats

    def _do_mstep(self, stats):
        if self.unvoiced_f0 is None:
            super()._do_mstep(stats)
        else:
            # hmmlearn's updates (its default priors add nothing), with each column's
            # denominator the posterior mass of the frames where it was observed.
            super(hmm.GMMHMM, self)._do_mstep(stats)
            self.weights_ = stats["post_mix_sum"] / stats["post_sum"][:, None]
            seen = stats["observed_sum"] > 0
            denominator = np.where(seen, stats["observed_sum"], 1.0)
            means = np.where(seen, stats["m_n"] / denominator, self.means_)
            # c_n is centered on the previous means; re-center it on the new ones.
            shift = means - self.means_
            second = stats["c_n"] - 2 * shift * (stats["m_n"] - self.means_ * denominator)
            second += shift**2 * denominator
            self.covars_ = np.where(seen, second / denominator, self.covars_)
            self.means_ = means
        # The expanded sums of squares can round below zero for a component with almost
        # no data; floor the variances as GaussianHMM does with min_covar.
        self.covars_ = np.maximum(self.covars_, self.min_covar)

    def _accumulate_sufficient_statistics(
        self, stats, X, lattice, post_comp, fwdlattice, bwdlattice
    ):
        # Transitions and start probabilities: hmmlearn's own accumulation (the
        # emission statistics of GMMHMM's are replaced by the vectorized ones below).
        transitions = {
            "log": self._accumulate_sufficient_statistics_log,
            "scaling": self._accumulate_sufficient_statistics_scaling,
        }[self.implementation]
        transitions(
            stats=stats,
            X=X,
            lattice=lattice,
            posteriors=post_comp,
            fwdlattice=fwdlattice,
            bwdlattice=bwdlattice,
        )
        self._accumulate_emissions(stats, X, post_comp)

    def _accumulate_emissions(self, stats, X, post_comp):
        """The mixture weights', means' and variances' statistics of frames ``X``."""
        log_dens = self._component_log_densities(X)
        with np.errstate(under="ignore", invalid="ignore"):
            post_mix = np.exp(log_dens - logsumexp(log_dens, axis=-1, keepdims=True))
            post_comp_mix = post_comp[:, :, None] * np.nan_to_num(post_mix)
        n_states, n_mix, n_dims = self.means_.shape
        shape = (n_states, n_mix, n_dims)
        gamma = post_comp_mix.reshape(len(X), n_states * n_mix)
        stats["post_mix_sum"] += post_comp_mix.sum(axis=0)
        stats["post_sum"] += post_comp.sum(axis=0)
        observed = observed_columns(X, self.unvoiced_f0)
        Xo = X if observed is None else X * observed
        weighted_x = (gamma.T @ Xo).reshape(shape)
        if observed is None:
            total = post_comp_mix.sum(axis=0)[:, :, None]
        else:
            total = (gamma.T @ observed).reshape(shape)
            stats["observed_sum"] += total
        if "m" in self.params:
            stats["m_n"] += weighted_x
        if "c" in self.params:
            # sum_t g (x - mu)^2 = sum g x^2 - 2 mu sum g x + mu^2 sum g, mu the current means.
            weighted_x2 = (gamma.T @ (Xo * X)).reshape(shape)
            stats["c_n"] += weighted_x2 - 2 * self.means_ * weighted_x + self.means_**2 * total


class CompositeHMM(hmm.GaussianHMM):
    """Decoding-only HMM over the states of every class, audio part only.

    Frame log-likelihoods are those of the states' audio mixtures
    (``mixture_means``, ``mixture_variances``, ``mixture_log_weights``), each column
    weighted by ``column_weights`` and the whole scaled by ``audio_weight``; matrix
    products make them several times faster than hmmlearn's generic routines.
    ``means_`` and ``covars_`` hold moment-matched Gaussians only for hmmlearn's checks.
    """

    audio_weight = 1.0
    column_weights = None
    unvoiced_f0 = None

    def weighted(self, audio_weight, column_weights):
        """A copy (sharing the parameters) that decodes with these recognition weights.

        The fitted recognizer is never changed, so calls with different weights can
        run at once from several threads.
        """
        recognizer = copy.copy(self)
        recognizer.audio_weight, recognizer.column_weights = audio_weight, column_weights
        return recognizer

    def _compute_log_likelihood(self, X):
        return self.audio_weight * mixture_log_likelihood(
            X,
            self.mixture_means,
            self.mixture_variances,
            self.mixture_log_weights,
            self.column_weights,
            self.unvoiced_f0,
        )


def left_to_right_viterbi(log_likelihood, log_transmat):
    """Best state path from the first to the last state of a left-to-right HMM."""
    n_frames, n_states = log_likelihood.shape
    delta = np.full(n_states, -np.inf)
    delta[0] = log_likelihood[0, 0]
    back = np.zeros((n_frames, n_states), dtype=np.int64)
    stay, advance = np.diag(log_transmat), np.diag(log_transmat, 1)
    for t in range(1, n_frames):
        from_stay = delta + stay
        from_prev = np.concatenate([[-np.inf], delta[:-1] + advance])
        back[t] = np.where(from_prev > from_stay, np.arange(n_states) - 1, np.arange(n_states))
        delta = np.maximum(from_stay, from_prev) + log_likelihood[t]
    path = np.empty(n_frames, dtype=np.int64)
    path[-1] = n_states - 1
    for t in range(n_frames - 1, 0, -1):
        path[t - 1] = back[t, path[t]]
    return path
