"""Head motion timed by the speech: speed learned from the voice's loudness, direction sampled.

Speech tells when a head moves (its speed follows the loudness of the voice, leading it
by 150-300 ms) and not which way it turns. :class:`TimedMotionRegressor`, the avatar
configuration, models exactly that: it learns from the training utterances how the
head's speed follows the loudness just ahead of it (its intensity model), and generates
angles whose speed follows that predicted intensity while the direction and the posture
are sampled, calibrated to the training motion's amplitude and speed. The fixed rule it
has to beat is :class:`~sklearn_headmotion.EnergyTimedRegressor` (``_energy_timed``).
"""

from numbers import Integral, Real

import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.signal import lfilter
from sklearn.base import BaseEstimator
from sklearn.utils import check_random_state

from .._compat import Interval, StrOptions, _fit_context
from .._sequences import (
    SequenceEstimatorMixin,
    SequenceRegressorMixin,
    validate_fit_sequences,
)
from ..metrics._timing import head_speed
from ._loudness import (
    _LOUDNESS_CLIP,
    PAPER_ENERGY_COLUMN,
    PAPER_F0_COLUMN,
    _check_energy_column,
    _standardized_change,
    loudness,
    pause_indicator,
)
from ._random import TakesMixin
from ._rhythm import fit_velocity_rhythm, max_rhythm_order, rhythm_delay, rhythm_velocity
from ._ridge_moments import RidgeMoments, group_folds, pooled_std

__all__ = ["TimedMotionRegressor"]

#: Cues beyond loudness that the intensity model may read (``intensity_cues``).
INTENSITY_CUES = ("pitch", "pauses", "features")

#: Spacing (s) of the loudness context that predicts the head's speed.
_WINDOW_STEP = 0.05

#: Ridge penalties tried for the intensity model (on standardized loudness context).
_ALPHAS = tuple(10.0 ** np.arange(0, 7))

#: Longest time constant (s) of the pull back to the posture. A longer one would let a
#: take wander off over a long recording (the amplitude falls short instead).
_LONGEST_PULL = 5.0

#: Frames of takes, at least, on which the generation is calibrated.
_CALIBRATION_FRAMES = 30000
#: Most frames the calibration generates takes for (87 minutes at 100 frames/s): a
#: longer training set is calibrated on a seeded sample of its utterances, so that the
#: cost and memory of the calibration stop growing with the corpus.
_MAX_CALIBRATION_FRAMES = 2**19


def _frame_steps(y, order):
    """Norm over the angles of the ``order``-th frame difference, all utterances."""
    return np.concatenate([np.linalg.norm(np.diff(seq, n=order, axis=0), axis=1) for seq in y])


def _amplitude(y):
    """Per-angle spread around each utterance's own mean, pooled over utterances."""
    centred = np.concatenate([seq - seq.mean(axis=0) for seq in y])
    return np.sqrt(np.mean(centred**2, axis=0))


def _bisect(ratio, target, low, high, *, log=True, n_steps=14):
    """The ``p`` in [low, high] (per element) where ``ratio(p)`` meets ``target``.

    ``ratio`` is decreasing in every element of ``p`` and returns one ratio per element
    (element ``d`` depending on ``p[d]`` only); the search halves the interval
    ``n_steps`` times, on a log scale with ``log``. A target out of reach gives the
    nearest bound.
    """
    forward, back = (np.log, np.exp) if log else (np.asarray, np.asarray)
    low, high = forward(low), forward(high)
    for _ in range(n_steps):
        middle = (low + high) / 2
        above = ratio(back(middle)) > target
        low, high = np.where(above, middle, low), np.where(above, high, middle)
    return back((low + high) / 2)


class TimedMotionRegressor(
    TakesMixin, SequenceEstimatorMixin, SequenceRegressorMixin, BaseEstimator
):
    """Head motion whose speed follows the speech, in directions sampled take by take.

    The avatar configuration. Speech predicts when a head moves, not which way (see the
    user guide's "Timing, not direction"), so this model generates the two apart:

    - **intensity**: a ridge regression predicts the head's log speed from the
      utterance's loudness and its rate of change over ``intensity_window`` (by default
      from 100 ms before to 400 ms after each frame: the head leads the voice); the
      prediction, standardized per utterance, sets the speed
      ``speed_scale_ * exp(contrast_ * z[t]) / intensity_mean_``;
    - **direction and rhythm**: with ``rhythm="ar"`` (the default), each angle's
      velocity is an autoregression fitted to the training motion's velocity (its order
      by BIC, at most 200 ms of memory), driven by innovations that the intensity scales
      and that are correlated across angles as the training residuals are: the takes
      have the training motion's velocity spectrum (a person's nods and turns swing at
      0.8-2.3 Hz) and its coupling of the angles, and every take moves its own way. With
      ``rhythm="smooth"`` (the earlier model) the velocity is Gaussian noise smoothed
      over ``direction_smoothing_`` seconds, weighted per angle as the training motion's
      frame steps are, and ``speed_regularity_`` sets how much of its own length is
      kept;
    - **posture**: the angles integrate the velocity with a slow pull back to the mean
      posture (``leak_`` per angle, per frame), and each take starts from a posture drawn
      from the spread of the training utterances' mean postures.

    ``fit`` learns all of it from the training utterances only: the ridge penalty by
    cross-validation over whole utterances; the contrast as the spread of the training
    motion's log speed; the autoregression of the velocity; then, on takes of the
    training speech, the pull and the scale that give those takes the training motion's
    amplitude per angle and mean speed (with ``rhythm="smooth"`` also the direction
    smoothing and the regularity, from its acceleration per speed and speed spread).
    So the amplitude comes from the model, not from rescaling an average; ``predict``
    is one take, not a mean, and scores a mean-squared error near twice the motion's
    variance by design (use ``"mlp-context"`` for the lowest MSE).

    Parameters
    ----------
    energy_column : int, default=12
        Column of ``X`` holding the log energy (12 for
        :func:`~sklearn_headmotion.make_features` output).
    intensity_window : tuple of (float, float), default=(-0.1, 0.4)
        Seconds before (negative) and after each frame of the loudness context that
        predicts its speed, every 50 ms.
    contrast : "auto" or float, default="auto"
        How strongly the speed varies with the predicted intensity (the exponent per
        standard deviation); "auto": the standard deviation of the training motion's
        log speed.
    motion_scale : float, default=1.0
        Multiplies the motion (speed and amplitude) of every take; 1 is the training
        motion's, 0 the still posture. It acts at generation: no refit needed.
    rhythm : {"ar", "smooth"}, default="ar"
        How the velocity moves between the intensity's beats: an autoregression fitted
        to the training velocity (its spectrum and the angles' coupling), or smoothed
        noise with one time constant (flat spectrum to several Hz: a trembling head).
    intensity_cues : tuple of str, default=None
        Cues beyond loudness for the intensity model: any of ``"pitch"`` (log F0 and
        its rate of change over the window), ``"pauses"`` (quiet stretches over the
        window, a causal indicator) and ``"features"`` (every feature column at the
        frame). None: the loudness alone, which nested cross-validation over speakers
        chose on the real development clips (``benchmarks/bench_cues.py``). A stream
        computes the loudness and the pauses; a model with the other cues does not
        stream.
    f0_column : int, default=13
        Column of ``X`` holding the log F0 (for ``"pitch"``).
    frame_rate : float, default=100.0
        Frames per second of ``X`` and ``y``.
    random_state : int, RandomState instance or None, default=None
        Seeds the calibration and the takes of :meth:`predict`.

    Attributes
    ----------
    intensity_coef_ : ndarray of shape (2 * n_offsets,)
        Ridge weights of the loudness, then of its rate of change, at each offset.
    intensity_intercept_ : float
        Ridge intercept.
    intensity_alpha_ : float
        Ridge penalty chosen.
    contrast_ : float
        Learned (or given) contrast.
    intensity_mean_ : float
        Mean of ``exp(contrast_ * z)`` over the training frames.
    speed_scale_ : float
        Mean speed of a take, degrees per frame.
    training_speed_ : float
        Mean frame speed (degrees per frame) of the training motion.
    amplitude_per_speed_ : ndarray of shape (n_outputs,) or None
        Amplitude of every angle of the training motion over its mean speed (None for
        heads that never move): with ``training_speed_``, what the takes are calibrated
        to, and what :meth:`adapt` shrinks towards.
    leak_ : ndarray of shape (n_outputs,)
        Pull back to the posture per frame, per angle.
    rhythm_coef_ : ndarray of shape (n_outputs, n_lags) or None
        Autoregression of each angle's velocity (``rhythm="ar"``), zeros past its order.
    rhythm_mixing_ : ndarray of shape (n_outputs, n_outputs) or None
        Lower Cholesky factor of the innovations' covariance (unit trace).
    rhythm_delay_ : int
        Frames by which the autoregression's speed follows its innovations' scale (the
        centroid of its squared impulse response; 0 with ``rhythm="smooth"``): the
        intensity model predicts the speed that many frames ahead.
    direction_smoothing_ : float or None
        Standard deviation (s) of the Gaussian smoothing the direction noise
        (``rhythm="smooth"``).
    speed_regularity_ : float or None
        In [0, 1] (``rhythm="smooth"``); see above.
    axis_weights_ : ndarray of shape (n_outputs,)
        Share of the motion per angle (unit norm).
    mean_ : ndarray of shape (n_outputs,)
        Mean posture.
    posture_std_ : ndarray of shape (n_outputs,)
        Spread of the utterances' mean postures around it.
    n_outputs_ : int
        Number of angles.
    seed_ : int
        Seed of the takes of :meth:`predict`.

    See Also
    --------
    EnergyTimedRegressor : The fixed rule this model has to beat.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import TimedMotionRegressor
    >>> rng = np.random.default_rng(0)
    >>> X = [rng.normal(size=(400, 1)) for _ in range(4)]
    >>> y = [np.cumsum(rng.normal(size=(400, 3)), axis=0) * 0.05 for _ in range(4)]
    >>> model = TimedMotionRegressor(energy_column=0, random_state=0).fit(X, y)
    >>> takes = model.sample(X[:1], n_samples=3, random_state=0)[0]
    >>> takes.shape
    (3, 400, 3)
    """

    _parameter_constraints = {
        "energy_column": [Integral],
        "intensity_window": [tuple, list],
        "contrast": [StrOptions({"auto"}), Interval(Real, 0, None, closed="left")],
        "motion_scale": [Interval(Real, 0, None, closed="left")],
        "rhythm": [StrOptions({"ar", "smooth"})],
        "intensity_cues": [tuple, list, None],
        "f0_column": [Integral],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "random_state": ["random_state"],
    }

    def __init__(
        self,
        *,
        energy_column=PAPER_ENERGY_COLUMN,
        intensity_window=(-0.1, 0.4),
        contrast="auto",
        motion_scale=1.0,
        rhythm="ar",
        intensity_cues=None,
        f0_column=PAPER_F0_COLUMN,
        frame_rate=100.0,
        random_state=None,
    ):
        self.energy_column = energy_column
        self.intensity_cues = intensity_cues
        self.f0_column = f0_column
        self.intensity_window = intensity_window
        self.contrast = contrast
        self.motion_scale = motion_scale
        self.rhythm = rhythm
        self.frame_rate = frame_rate
        self.random_state = random_state

    def __setstate__(self, state):
        # Model files written before ``rhythm`` existed hold the smoothed-noise model,
        # and those before ``intensity_cues`` read the loudness alone.
        state.setdefault("rhythm", "smooth")
        state.setdefault("intensity_cues", None)
        state.setdefault("f0_column", PAPER_F0_COLUMN)
        super().__setstate__(state)

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y):
        """Learn the timing, the contrast and the motion statistics.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            Audio features (the energy column is read).
        y : list of array-like of shape (n_frames_i, n_outputs)
            Training head motion, in degrees.

        Returns
        -------
        self : TimedMotionRegressor
            The fitted model.
        """
        X, y = validate_fit_sequences(self, X, y)
        _check_energy_column(self, self.n_features_in_)
        unknown = sorted(set(self.intensity_cues or ()) - set(INTENSITY_CUES))
        if unknown:
            raise ValueError(
                f"intensity_cues {unknown} are not cues; choose from {list(INTENSITY_CUES)}."
            )
        if "pitch" in (self.intensity_cues or ()) and not (
            -self.n_features_in_ <= self.f0_column < self.n_features_in_
        ):
            raise ValueError(
                f"f0_column={self.f0_column} is not a column of X, which has "
                f"{self.n_features_in_} features."
            )
        window = self.intensity_window
        if (
            len(window) != 2
            or not all(isinstance(t, Real) for t in window)
            or window[0] > window[1]
        ):
            raise ValueError(
                f"intensity_window must be (start, end) in seconds with start <= end, got "
                f"{window!r}."
            )
        short = [i for i, seq in enumerate(y) if len(seq) < 3]
        if short:
            raise ValueError(
                f"y[{short[0]}] has {len(y[short[0]])} frames; the motion statistics need "
                "at least 3 frames per utterance."
            )
        rng = check_random_state(self.random_state)
        self.seed_ = int(rng.randint(2**31 - 1))
        self.n_outputs_ = y[0].shape[1]
        means = np.array([seq.mean(axis=0) for seq in y])
        weights = np.array([len(seq) for seq in y], dtype=np.float64)
        self.mean_ = np.average(means, axis=0, weights=weights)
        self.posture_std_ = np.sqrt(np.average((means - self.mean_) ** 2, axis=0, weights=weights))
        self.rhythm_coef_ = self.rhythm_mixing_ = None
        self.rhythm_delay_ = 0
        if self.rhythm == "ar":
            self.rhythm_coef_, self.rhythm_mixing_ = fit_velocity_rhythm(
                y, max_rhythm_order(self.frame_rate)
            )
            self.rhythm_delay_ = rhythm_delay(self.rhythm_coef_, self.rhythm_mixing_)
        self._learn_intensity(X, y)
        steps = np.concatenate([np.diff(seq, axis=0) for seq in y])
        spread = steps.std(axis=0)
        norm = np.linalg.norm(spread)
        self.axis_weights_ = spread / norm if norm > 0 else np.full(self.n_outputs_, 1.0)
        intensity = [self._intensity(x) for x in X]
        self.intensity_mean_ = float(np.mean(np.concatenate(intensity)))
        self.training_speed_, targets = self.calibration_targets(y)
        self.amplitude_per_speed_ = None if targets is None else targets["leak"]
        generation, self.speed_scale_ = self._calibrate(
            intensity, (self.training_speed_, targets), rng
        )
        self.leak_ = generation["leak"]
        self.direction_smoothing_ = self.speed_regularity_ = None
        if self.rhythm == "smooth":
            self.direction_smoothing_ = generation["smoothing"] / self.frame_rate
            self.speed_regularity_ = generation["regularity"]
        return self

    def adapt(self, X, y, *, prior_seconds=30.0, random_state=None):
        """A new model moved towards one speaker: this fitted model is the prior.

        Fits the speaker's own model on ``X`` and ``y``, then shrinks every fitted
        quantity towards this model's: the intensity model's coefficients and contrast,
        the rhythm (each angle's autoregression and the innovations' covariance), the
        posture and its drift, the amplitude per angle and the mean speed, each
        ``w * speaker + (1 - w) * prior`` with ``w = n / (n + prior_seconds)``, ``n`` the
        seconds of ``y``. The takes are then calibrated on the adaptation speech to the
        shrunk amplitude and speed. With little data the model stays near the prior;
        with minutes of it, near the speaker's own fit. This model is not changed.

        Parameters
        ----------
        X : list of array-like of shape (n_frames_i, n_features)
            The speaker's audio features, as this model was fitted on.
        y : list of array-like of shape (n_frames_i, n_outputs)
            The speaker's head motion at ``frame_rate``, in degrees.
        prior_seconds : float, default=30.0
            The prior's strength, in seconds of adaptation data: 30 s of the speaker
            weigh as much as the prior.
        random_state : int, RandomState instance or None, default=None
            Seeds the speaker's fit, the calibration and the adapted model's takes.

        Returns
        -------
        TimedMotionRegressor
            The adapted model, with ``adaptation_seconds_`` and ``adaptation_weight_``.

        Raises
        ------
        ValueError
            Under 5 s of speech, an utterance shorter than the rhythm's memory, other
            features or angles than the model's, or a model with ``rhythm="smooth"``.

        Examples
        --------
        >>> import numpy as np
        >>> from sklearn_headmotion import TimedMotionRegressor
        >>> rng = np.random.default_rng(0)
        >>> X = [rng.normal(size=(1000, 1)) for _ in range(6)]
        >>> y = [np.cumsum(rng.normal(size=(1000, 3)), axis=0) * 0.05 for _ in range(6)]
        >>> prior = TimedMotionRegressor(energy_column=0, random_state=0).fit(X[:4], y[:4])
        >>> me = prior.adapt(X[4:], [2 * h for h in y[4:]], random_state=0)
        >>> round(me.adaptation_weight_, 2)  # 20 s of data against a prior of 30 s
        0.4
        """
        from ._adaptation import adapt_timed_motion

        return adapt_timed_motion(
            self, X, y, prior_seconds=prior_seconds, random_state=random_state
        )

    def _loudness_context(self, x):
        """Loudness and its rate of change at the offsets of ``intensity_window``.

        With ``intensity_cues``, then: the standardized log F0 and its rate of change
        (``"pitch"``), a pause indicator (``"pauses"``: the loudness more than one
        standard deviation below its mean, smoothed causally over the last 100 ms:
        :func:`~sklearn_headmotion.models._loudness.pause_indicator`) at the same offsets,
        and every feature column standardized per utterance at the frame itself
        (``"features"``).
        """
        z = loudness(x, column=self.energy_column, frame_rate=self.frame_rate)
        low, high = (int(round(t * self.frame_rate)) for t in self.intensity_window)
        offsets = np.arange(low, high + 1, max(int(round(_WINDOW_STEP * self.frame_rate)), 1))
        index = np.clip(np.arange(len(x))[:, None] + offsets, 0, len(x) - 1)
        blocks = [z[index], _standardized_change(z)[index]]
        cues = self.intensity_cues or ()
        if "pitch" in cues:
            pitch = loudness(x, column=self.f0_column, frame_rate=self.frame_rate)
            blocks += [pitch[index], _standardized_change(pitch)[index]]
        if "pauses" in cues:
            blocks.append(pause_indicator(z, self.frame_rate)[index])
        if "features" in cues:
            spread = np.maximum(x.std(axis=0), 1e-9)
            blocks.append(np.clip((x - x.mean(axis=0)) / spread, -_LOUDNESS_CLIP, _LOUDNESS_CLIP))
        return np.hstack(blocks)

    def _log_speed(self, y):
        """Each utterance's log head speed, centred and scaled to unit variance."""
        out = []
        for speed in head_speed(y, frame_rate=self.frame_rate):
            log_speed = np.log(speed + 0.01 * speed.mean() + 1e-12)  # still frames stay finite
            out.append(log_speed - log_speed.mean())
        return out

    def _learn_intensity(self, X, y):
        """Ridge regression of the log head speed on the loudness context.

        The ridge penalty is chosen among ``_ALPHAS`` by cross-validation over whole
        utterances (up to 5 folds, as ``GroupKFold`` makes them), never over frames,
        whose neighbours are nearly the same. Each utterance's context is built once and
        reduced to its sums and cross-products (:class:`RidgeMoments`), so that no
        matrix of the whole corpus's frames is ever built: the fits and their
        validation errors are those of ``Ridge(alpha)`` on the stacked frames, from the
        moments.
        """
        # The autoregression answers a change of its innovations' scale some frames
        # later (its rhythm delay): the intensity predicts the speed that far ahead.
        delay = self.rhythm_delay_
        targets = [
            np.concatenate([t[delay:], np.full(min(delay, len(t)), t[-1])])[: len(t)]
            for t in self._log_speed(y)
        ]
        n_utterances = len(targets)
        spread = pooled_std(targets)
        self.contrast_ = float(spread) if self.contrast == "auto" else self.contrast
        scale = max(spread, 1e-12)
        n_folds = min(5, n_utterances) if n_utterances >= 3 else 1
        fold_of = group_folds([len(t) for t in targets], n_folds)
        moments = [RidgeMoments() for _ in range(n_folds)]
        for x, t, fold in zip(X, targets, fold_of):
            moments[fold].add(self._loudness_context(x), t / scale)
        total = sum(moments[1:], moments[0])
        alpha = _ALPHAS[len(_ALPHAS) // 2]
        if n_folds > 1:
            errors = [
                sum(held.mean_squared_error(*(total - held).ridge(a)) for held in moments)
                for a in _ALPHAS
            ]
            alpha = _ALPHAS[int(np.argmin(errors))]
        self.intensity_alpha_ = float(alpha)
        self.intensity_coef_, self.intensity_intercept_ = total.ridge(alpha)

    def _intensity(self, x, context=None):
        """``exp(contrast_ * z)``, ``z`` the predicted log speed standardized per utterance.

        ``context`` is ``x``'s loudness context when it is already built.
        """
        context = self._loudness_context(x) if context is None else context
        predicted = context @ self.intensity_coef_
        spread = predicted.std()
        z = (predicted - predicted.mean()) / spread if spread > 1e-12 else np.zeros(len(x))
        return np.exp(self.contrast_ * np.clip(z, -_LOUDNESS_CLIP, _LOUDNESS_CLIP))

    def _motion(self, intensity, rng, generation):
        """Angles around the posture whose speed follows ``intensity``.

        ``generation`` holds ``leak`` (per angle), ``smoothing`` (frames) and
        ``regularity``; the speed scale is applied by the caller. A burn-in of three of
        the slowest pull's time constants at mean intensity is generated first and
        dropped, so a take starts from a typical posture.
        """
        leak = generation["leak"]
        n_burn = self._burn_in_frames(leak)
        n_frames = n_burn + len(intensity)
        gain = np.concatenate([np.full(n_burn, self.intensity_mean_), intensity])
        gain = gain / self.intensity_mean_
        if self.rhythm == "ar":
            noise = rng.standard_normal((n_frames, self.n_outputs_))
            velocity, _ = rhythm_velocity(self, noise, gain)
        else:
            velocity = gain[:, None] * self._smoothed_directions(n_frames, rng, generation)
        angles = np.column_stack(
            [lfilter([1.0], [1.0, leak[d] - 1.0], velocity[:, d]) for d in range(self.n_outputs_)]
        )
        return angles[n_burn:]

    def _smoothed_directions(self, n_frames, rng, generation):
        """``rhythm="smooth"``: Gaussian-smoothed noise, its length partly normalized."""
        # The noise runs past the end by the filter's radius, so that the last frames
        # are smoothed as every other (not mirrored), as a stream generates them.
        tail = int(4.0 * generation["smoothing"] + 0.5)
        noise = rng.standard_normal((n_frames + tail, self.n_outputs_))
        direction = gaussian_filter1d(noise, generation["smoothing"], axis=0)[:n_frames]
        direction *= self.axis_weights_
        # |direction| ** (1 - regularity) is the speed's own random part: 1 gives a speed
        # that is exactly the intensity, 0 a Gaussian velocity's chi-distributed speed.
        length = np.maximum(np.linalg.norm(direction, axis=1, keepdims=True), 1e-12)
        return direction / length ** generation["regularity"]

    @staticmethod
    def _burn_in_frames(leak):
        """Frames generated before a take: three of the slowest pull's time constants."""
        return int(np.ceil(3.0 / leak.min()))

    def calibration_targets(self, y):
        """Measure the training motion's mean frame speed and the ratios takes must match.

        Parameters
        ----------
        y : list of ndarray of shape (n_frames_i, 3)
            The training motion.

        Returns
        -------
        speed : float
            The mean frame speed (degrees per frame).
        targets : dict or None
            ``leak`` (amplitude per speed of every angle) and, with
            ``rhythm="smooth"``, ``smoothing`` (acceleration per speed) and
            ``regularity`` (spread of the frame speeds per mean); None for heads that
            never move.
        """
        steps = _frame_steps(y, 1)
        speed = float(steps.mean())
        if speed <= 1e-12:
            return speed, None
        targets = {"leak": _amplitude(y) / speed}
        if self.rhythm == "smooth":  # the autoregression has the velocity's own dynamics
            targets["smoothing"] = _frame_steps(y, 2).mean() / speed
            targets["regularity"] = steps.std() / speed
        return speed, targets

    def _calibrate(self, intensity, goal, rng):
        """Generation settings that give takes of the training speech the training motion.

        ``goal`` is :meth:`calibration_targets`' pair. Matched on the training
        utterances, with the same draws at every trial: the acceleration per speed
        (direction smoothing), the spread of the frame speeds relative to their mean
        (regularity), the amplitude per speed of every angle (the pull back to the
        posture), then the mean speed itself (the scale).
        """
        speed, targets = goal
        generation = {"leak": np.full(self.n_outputs_, 0.01), "smoothing": 3.0, "regularity": 0.5}
        if targets is None:  # the training heads never move
            return generation, 0.0
        if sum(map(len, intensity)) > _MAX_CALIBRATION_FRAMES:
            intensity = _sampled_utterances(intensity, _MAX_CALIBRATION_FRAMES, rng)
        # Several takes of short training sets: one take's amplitude varies by +-20%.
        n_copies = int(min(np.ceil(_CALIBRATION_FRAMES / sum(map(len, intensity))), 8))
        intensity = intensity * n_copies
        seeds = rng.randint(2**31 - 1, size=len(intensity))

        def takes(**changed):
            settings = {**generation, **changed}
            return [
                self._motion(z, np.random.default_rng(seed), settings)
                for z, seed in zip(intensity, seeds)
            ]

        # Each ratio falls as its setting grows (smoother directions accelerate less,
        # a more regular speed spreads less, a stronger pull reaches less far).
        ratios = {
            "smoothing": lambda m: _frame_steps(m, 2).mean() / _frame_steps(m, 1).mean(),
            "regularity": lambda m: _frame_steps(m, 1).std() / _frame_steps(m, 1).mean(),
            "leak": lambda m: _amplitude(m) / _frame_steps(m, 1).mean(),
        }
        bounds = {
            "smoothing": (np.array([0.5]), np.array([0.5 * self.frame_rate]), True),
            "regularity": (np.array([0.0]), np.array([1.0]), False),
            "leak": (
                np.full(self.n_outputs_, 1.0 / (_LONGEST_PULL * self.frame_rate)),
                np.full(self.n_outputs_, 0.5),
                True,
            ),
        }
        for _ in range(3 if len(targets) > 1 else 1):  # a few alternations converge
            for name in targets:
                ratio = ratios[name]
                low, high, log = bounds[name]
                found = _bisect(
                    lambda v, n=name, r=ratio: np.atleast_1d(r(takes(**{n: _unwrap(n, v)}))),
                    targets[name],
                    low,
                    high,
                    log=log,
                )
                generation[name] = _unwrap(name, found)
        return generation, float(speed / _frame_steps(takes(), 1).mean())

    def _take(self, x, rng):
        posture = rng.standard_normal(self.n_outputs_) * self.posture_std_
        motion = np.zeros((len(x), self.n_outputs_))
        if self.speed_scale_ > 0:
            generation = {"leak": self.leak_}
            if self.rhythm == "smooth":
                generation["smoothing"] = self.direction_smoothing_ * self.frame_rate
                generation["regularity"] = self.speed_regularity_
            motion = self.speed_scale_ * self._motion(self._intensity(x), rng, generation)
        return self.mean_ + self.motion_scale * (posture + motion)


def _sampled_utterances(sequences, max_frames, rng):
    """Utterances of ``sequences`` in a seeded random order, up to ``max_frames`` frames."""
    chosen, total = [], 0
    for i in rng.permutation(len(sequences)):
        if total + len(sequences[i]) > max_frames and chosen:
            break
        chosen.append(sequences[i])
        total += len(sequences[i])
    return chosen


def _unwrap(name, values):
    """A setting from the bisection's array: the pull stays per angle, others scalars."""
    return values if name == "leak" else float(values[0])
