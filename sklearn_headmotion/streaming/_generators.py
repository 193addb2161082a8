"""The model end of a stream: the poses of a fitted model, one frame at a time.

Each generator reproduces its estimator's offline generation incrementally: the random
draws come from the same generator in the same order, the filters carry their state
from one frame to the next, and a statistic of the whole utterance (a standardization,
a mean square) is the running one over the frames heard so far. Pose ``t`` is computed
from the inputs up to frame ``cut`` (the newest frame the look-ahead allows), so it is
the same however the audio was cut into chunks.
"""

import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.signal import lfilter

from ..models import (
    EnergyTimedRegressor,
    MLPHeadRegressor,
    RandomHeadRegressor,
    TimedMotionRegressor,
)
from ..models._loudness import _LOUDNESS_CLIP, pause_indicator, pause_window
from ..models._mlpg import mlpg
from ..models._rhythm import rhythm_velocity
from ..models._timed_motion import _WINDOW_STEP

#: Frames before the current one over which the network's trajectory is generated
#: (fixed-lag MLPG): the solution at a frame depends on frames this far away by less
#: than the tests' tolerance.
MLPG_HISTORY = 200

#: The intensity cues a stream computes (causal, from the loudness it hears).
STREAMED_CUES = ("pauses",)

#: Standard deviation (s) of the loudness smoothing of the timed models.
_LOUDNESS_SMOOTHING = 0.05


class RunningMoments:
    """Mean and standard deviation over committed values plus provisional ones."""

    def __init__(self):
        self.n, self.total, self.squares = 0, 0.0, 0.0

    def add(self, value):
        """Commit one value (a frame whose value is final)."""
        self.n += 1
        self.total += value
        self.squares += value * value

    def mean_std(self, provisional):
        """Mean and standard deviation of the committed values and ``provisional``."""
        n = self.n + len(provisional)
        mean = (self.total + provisional.sum()) / n
        variance = (self.squares + np.dot(provisional, provisional)) / n - mean * mean
        return mean, np.sqrt(max(variance, 0.0))


def _smoothing_radius(sigma):
    """Half-width of scipy's Gaussian filter of standard deviation ``sigma``."""
    return int(4.0 * sigma + 0.5)


class _Loudness:
    """The standardized, smoothed log energy of the timed models, as a stream knows it."""

    def __init__(self, frame_rate):
        self.sigma = _LOUDNESS_SMOOTHING * frame_rate
        self.radius = _smoothing_radius(self.sigma)
        self.moments = RunningMoments()

    def window(self, frontend, first, cut):
        """The smoothed log energy of frames ``first .. cut``, the recording cut there."""
        lo = max(0, first - self.radius)
        energy = gaussian_filter1d(frontend.energy(lo, cut), self.sigma, mode="nearest")
        return energy[first - lo :]

    def standardize(self, smoothed, provisional_from):
        """``z`` of the smoothed energy, rows from ``provisional_from`` not committed yet."""
        mean, spread = self.moments.mean_std(smoothed[provisional_from:])
        if spread <= 1e-9 * max(1.0, abs(mean)):
            return np.zeros(len(smoothed))
        return np.clip((smoothed - mean) / spread, -_LOUDNESS_CLIP, _LOUDNESS_CLIP)


class TimedMotionGenerator:
    """:class:`~sklearn_headmotion.TimedMotionRegressor`'s takes, frame by frame."""

    def __init__(self, model):
        cues = tuple(getattr(model, "intensity_cues", None) or ())
        unstreamed = [cue for cue in cues if cue not in STREAMED_CUES]
        if unstreamed:
            raise ValueError(
                f"a stream reads the loudness and its pauses; this model's intensity also "
                f"reads {unstreamed} (intensity_cues): fit it with intensity_cues=None or "
                "('pauses',) to stream it."
            )
        self.model = model
        fr = model.frame_rate
        low, high = (int(round(t * fr)) for t in model.intensity_window)
        self.offsets = np.arange(low, high + 1, max(int(round(_WINDOW_STEP * fr)), 1))
        self.low = min(low, 0)
        #: Frames before a window the pause indicator reads (its causal kernel).
        self.pause_frames = pause_window(fr) - 1 if "pauses" in cues else 0
        #: Frames after the current one the model reads (beyond: the utterance's edge).
        self.reach = max(high, 0) + _smoothing_radius(_LOUDNESS_SMOOTHING * fr) + 1
        self.history = (
            -self.low + 1 + _smoothing_radius(_LOUDNESS_SMOOTHING * fr) + self.pause_frames
        )

    def start(self, rng):
        """Begin a take: its posture, then the burn-in, drawn from ``rng`` as offline."""
        model = self.model
        self.rng = rng
        self.posture = rng.standard_normal(model.n_outputs_) * model.posture_std_
        self.loudness = _Loudness(model.frame_rate)
        self.change = RunningMoments()
        self.predicted = RunningMoments()
        self.moving = model.speed_scale_ > 0
        if not self.moving:
            return
        self.n_burn = model._burn_in_frames(model.leak_)
        self.state = [np.zeros(1) for _ in range(model.n_outputs_)]
        if model.rhythm == "ar":
            # The burn-in at mean intensity, as offline: innovations drawn frame by frame.
            noise = rng.standard_normal((self.n_burn, model.n_outputs_))
            burn, self.rhythm_state = rhythm_velocity(model, noise, np.ones(self.n_burn))
            self._integrate(burn)
            return
        sigma = model.direction_smoothing_ * model.frame_rate
        self.sigma, self.radius = sigma, _smoothing_radius(sigma)
        self.noise = rng.standard_normal((self.n_burn + self.radius, model.n_outputs_))
        self._integrate(self._directions(0, self.n_burn))

    def _directions(self, first, stop):
        """Normalized direction of absolute frames ``first .. stop - 1`` (burn-in first)."""
        model = self.model
        need = stop + self.radius - len(self.noise)
        if need > 0:
            self.noise = np.vstack(
                [self.noise, self.rng.standard_normal((need, model.n_outputs_))]
            )
        lo = max(0, first - self.radius)
        smoothed = gaussian_filter1d(self.noise[lo : stop + self.radius], self.sigma, axis=0)
        direction = smoothed[first - lo : stop - lo] * model.axis_weights_
        length = np.maximum(np.linalg.norm(direction, axis=1, keepdims=True), 1e-12)
        return direction / length**model.speed_regularity_

    def _integrate(self, velocity):
        """The angles: the velocity integrated with the pull back, the filters' state kept."""
        model = self.model
        out = np.empty_like(velocity)
        for d in range(model.n_outputs_):
            out[:, d], self.state[d] = lfilter(
                [1.0], [1.0, model.leak_[d] - 1.0], velocity[:, d], zi=self.state[d]
            )
        return out

    def intensity(self, frontend, t, cut):
        """``exp(contrast_ * z[t])`` with the loudness heard up to frame ``cut``."""
        model = self.model
        if cut < 0:
            return 1.0
        first = max(0, min(t + self.low - 1, cut))
        before = min(self.pause_frames, first)  # heard frames the pause kernel reads
        newest = min(t, cut) - first  # frame t, or the newest heard before it
        smoothed = self.loudness.window(frontend, first - before, cut)
        z = self.loudness.standardize(smoothed, newest + before)
        quiet = pause_indicator(z, model.frame_rate)[before:] if self.pause_frames else None
        smoothed, z = smoothed[before:], z[before:]
        change = np.abs(np.gradient(z)) if len(z) > 1 else np.zeros(1)
        mean, spread = self.change.mean_std(change[newest:])
        rows = np.arange(t, max(cut, t) + 1)
        index = np.clip(rows[:, None] + self.offsets, 0, cut) - first
        blocks = [z[index], (change[index] - mean) / max(spread, 1e-9)]
        if quiet is not None:
            blocks.append(quiet[index])
        context = np.hstack(blocks)
        predicted = context @ model.intensity_coef_
        mean, spread = self.predicted.mean_std(predicted)
        score = (predicted[0] - mean) / spread if spread > 1e-12 else 0.0
        self.loudness.moments.add(smoothed[newest])
        self.change.add(change[newest])
        self.predicted.add(predicted[0])
        return float(np.exp(model.contrast_ * np.clip(score, -_LOUDNESS_CLIP, _LOUDNESS_CLIP)))

    def poses(self, frontend, frames, cuts):
        """The poses of ``frames``, frame ``t`` read up to frame ``cuts[i]``."""
        model = self.model
        gains = np.array([self.intensity(frontend, t, c) for t, c in zip(frames, cuts)])
        motion = np.zeros((len(frames), model.n_outputs_))
        if self.moving and len(frames):
            gains = gains / model.intensity_mean_
            if model.rhythm == "ar":
                noise = self.rng.standard_normal((len(frames), model.n_outputs_))
                velocity, self.rhythm_state = rhythm_velocity(
                    model, noise, gains, self.rhythm_state
                )
            else:
                first = self.n_burn + frames[0]
                velocity = gains[:, None] * self._directions(first, first + len(frames))
            motion = model.speed_scale_ * self._integrate(velocity)
        return model.mean_ + model.motion_scale * (self.posture + motion)


class EnergyTimedGenerator:
    """:class:`~sklearn_headmotion.EnergyTimedRegressor`'s takes, frame by frame."""

    def __init__(self, model):
        self.model = model
        self.shift = int(round(model.lead * model.frame_rate))
        radius = _smoothing_radius(_LOUDNESS_SMOOTHING * model.frame_rate)
        self.reach = max(self.shift, 0) + radius
        self.history = max(-self.shift, 0) + radius

    def start(self, rng):
        self.rng = rng
        self.loudness = _Loudness(self.model.frame_rate)
        self.square = RunningMoments()
        self.state = None

    def gain(self, frontend, t, cut):
        """The innovation gain of frame ``t``: the loudness ``lead`` ahead, normalized."""
        if cut < 0:
            return 1.0
        first = max(0, min(t + self.shift, t, cut))
        newest = min(t, cut) - first
        smoothed = self.loudness.window(frontend, first, cut)
        z = self.loudness.standardize(smoothed, newest)
        rows = np.arange(t, max(cut, t) + 1)
        gains = np.exp(z[np.clip(rows + self.shift, 0, cut) - first])
        mean_square, _ = self.square.mean_std(gains**2)
        self.loudness.moments.add(smoothed[newest])
        self.square.add(gains[0] ** 2)
        return float(gains[0] / np.sqrt(mean_square))

    def poses(self, frontend, frames, cuts):
        model = self.model
        gains = np.array([self.gain(frontend, t, c) for t, c in zip(frames, cuts)])
        noise = self.rng.standard_normal((len(frames), model.n_outputs_)) * gains[:, None]
        return _ar1_step(self, noise, model)


def _ar1_step(generator, noise, model):
    """The next frames of :func:`~sklearn_headmotion.models._random.ar1_motion`, clipped."""
    rho = model.autocorrelation_
    innovation = np.sqrt(1.0 - rho**2) * noise
    if generator.state is None and len(noise):  # the first frame: the stationary draw
        innovation[:1] = noise[:1]
        generator.state = [np.zeros(1) for _ in rho]
    motion = np.empty_like(noise)
    for d, r in enumerate(rho):
        motion[:, d], generator.state[d] = lfilter(
            [1.0], [1.0, -r], innovation[:, d], zi=generator.state[d]
        )
    return np.clip(model.mean_ + model.std_ * motion, model.min_, model.max_)


class RandomGenerator:
    """:class:`~sklearn_headmotion.RandomHeadRegressor`'s takes, frame by frame."""

    reach = 0
    history = 0

    def __init__(self, model):
        self.model = model

    def start(self, rng):
        self.rng = rng
        self.state = None

    def poses(self, frontend, frames, cuts):
        model, n = self.model, len(frames)
        if model.strategy == "mean":
            return np.tile(model.mean_, (n, 1))
        if model.strategy == "uniform":
            return self.rng.uniform(model.min_, model.max_, size=(n, model.n_outputs_))
        return _ar1_step(self, self.rng.standard_normal((n, model.n_outputs_)), model)


class NetworkGenerator:
    """:class:`~sklearn_headmotion.MLPHeadRegressor`'s predictions, frame by frame.

    Angles are predicted from each frame's inputs; a trajectory network's statistics are
    turned into poses by MLPG over the last :data:`MLPG_HISTORY` frames and those the
    look-ahead allows (fixed-lag MLPG).
    """

    def __init__(self, model):
        if model.output == "trajectory" and model.global_variance is not None:
            raise ValueError(
                f'global_variance="{model.global_variance}" needs the whole utterance; '
                "a stream generates with global_variance=None"
            )
        self.model = model
        self.trajectory = model.output == "trajectory"
        self.mlpg_history = MLPG_HISTORY if self.trajectory else 0
        #: Frames the network's own context reads either side (``context_width``).
        self.reach = model.context_width * model.context_step if model._reads_context() else 0
        self.history = self.mlpg_history + self.reach

    def start(self, rng):
        pass

    def poses(self, frontend, frames, cuts):
        model = self.model
        out = []
        for t, cut in zip(frames, cuts):
            first = max(0, t - self.mlpg_history)
            last = max(cut, t)
            # Angles need frame t alone; a trajectory the whole MLPG window.
            means = self._held_predictions(frontend, first, cut, last if self.trajectory else t)
            if not self.trajectory:
                out.append(means[t - first])
                continue
            variances = np.broadcast_to(model.residual_variance_, means.shape)
            out.append(mlpg(means, variances)[t - first])
        return np.array(out).reshape(len(frames), -1)

    def _held_predictions(self, frontend, first, cut, last):
        """Network outputs of frames ``first .. last``; past ``cut`` the newest frame's.

        The network's own context reads ``reach`` frames before ``first`` (from the
        utterance's start, whose edge rule applies there) and ends at ``cut``, the newest
        frame heard, whose edge rule applies as for a recording ending there.
        """
        lo = max(0, min(first, cut) - self.reach)
        X = frontend.inputs(0, -1) if cut < 0 else frontend.inputs(lo, cut)
        lo = first if cut < 0 else lo
        # Frames past last's context change nothing: they are not predicted.
        out = self.model._predict_frames(X[: last - lo + 1 + self.reach])
        if len(out) < last - lo + 1:
            out = np.vstack([out, np.repeat(out[-1:], last - lo + 1 - len(out), axis=0)])
        return out[first - lo : last - lo + 1]


def make_generator(model):
    """The streaming generator of a fitted model, or a ValueError naming what cannot stream."""
    if isinstance(model, TimedMotionRegressor):
        return TimedMotionGenerator(model)
    if isinstance(model, EnergyTimedRegressor):
        return EnergyTimedGenerator(model)
    if isinstance(model, RandomHeadRegressor):
        return RandomGenerator(model)
    if isinstance(model, MLPHeadRegressor):
        return NetworkGenerator(model)
    raise ValueError(
        f"{type(model).__name__} cannot stream yet (its decoding looks at the whole "
        "utterance); systems that stream: natural, energy-timed, mlp-paper, mlp-context "
        "and the random baselines"
    )
