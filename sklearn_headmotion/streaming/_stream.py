"""HeadMotionStream: head motion from speech as it is spoken, with a fixed look-ahead."""

import math
from numbers import Integral, Real

import numpy as np
from sklearn import config_context
from sklearn.pipeline import Pipeline
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted

from ..features import AudioFeatures
from ..systems._trained import TrainedSystem, _final_steps
from ._frontend import AudioFrontEnd, transform_reach
from ._generators import make_generator

__all__ = ["DEFAULT_LOOKAHEAD", "HeadMotionStream"]

#: Seconds of speech a stream hears past each pose before it emits it, by default.
DEFAULT_LOOKAHEAD = 0.3


class HeadMotionStream:
    """Head motion predicted from speech while it is spoken, chunk by chunk.

    Audio goes in with :meth:`push` in chunks of any size; each call returns the poses
    that became final. The pose of frame ``t`` (time ``t / frame_rate``) is emitted as
    soon as the audio up to ``t / frame_rate + lookahead + 1 / frame_rate`` has been
    pushed, so an avatar driven by it lags the voice by :attr:`latency` =
    ``lookahead`` + one frame, whatever the chunk size. :meth:`flush` ends an utterance:
    it returns the remaining poses and starts the next utterance afresh.

    Every frame of speech is analysed once, with the same code as
    :class:`~sklearn_headmotion.AudioFeatures`, and the model's generation runs frame by
    frame, carrying its filters' state and drawing its random numbers in the offline
    order. The pose of frame ``t`` is computed from the features of the recording as
    heard up to its newest complete frame, ``t + lookahead`` (the edge rules of the
    deltas, context windows and the model's loudness context apply there, as at the
    end of a recording), so the poses do not depend on how the audio was cut into
    chunks: nothing jumps where one chunk joins the next.

    Where a system looks at its whole utterance, a stream cannot be equal to the
    offline prediction; it uses what it has heard:

    - the loudness standardizations of ``"natural"`` and ``"energy-timed"`` and the
      latter's mean-square normalization are running statistics over the frames heard;
    - the MFCC floor and the voicing threshold are relative to the loudest frame heard;
      the F0 of an unvoiced gap is interpolated to the next voiced frame only if it
      has been heard (else held), from a voiced frame at most 3 s back;
    - a trajectory network (``"mlp-context"``) generates by fixed-lag MLPG over the
      last 2 s and the look-ahead;
    - the context the models read beyond ``lookahead`` (``"natural"``'s loudness
      context reaches 0.6 s ahead) is the newest frame's.

    The user guide's "Driving a live avatar" states the measured differences.

    Parameters
    ----------
    system : TrainedSystem or Pipeline
        A trained system (:func:`~sklearn_headmotion.train_system`,
        :func:`~sklearn_headmotion.load_model`), or a fitted pipeline whose first step
        is :class:`~sklearn_headmotion.AudioFeatures` (then give ``sr`` and
        ``frame_rate``). Systems that stream: ``"natural"``, ``"energy-timed"``,
        ``"mlp-paper"``, ``"mlp-context"`` and the random baselines.
    lookahead : float, default=0.3
        Seconds of speech heard past a pose before it is emitted; rounded to whole
        frames.
    random_state : int, RandomState instance or None, default=None
        Seeds the takes of sampling systems: utterance ``k`` of a stream is the take
        that ``system.sample(recordings, random_state=random_state)`` draws for
        recording ``k`` (up to the differences above).
    sr : int, default=None
        Sampling rate of a pipeline's audio (a TrainedSystem has its own).
    frame_rate : float, default=None
        Frames per second of a pipeline's poses.

    Attributes
    ----------
    sr : int
        Samples per second of the audio pushed.
    frame_rate : float
        Poses per second.
    lookahead : float
        The look-ahead in seconds, a whole number of frames.
    latency : float
        Seconds from a pose's time to the moment it is emitted: ``lookahead`` plus one
        frame.
    exact_lookahead : float
        Look-ahead beyond which the model's reading of the future is complete: more
        changes nothing but the running statistics.
    n_utterances : int
        Utterances flushed so far.
    n_emitted : int
        Poses emitted in the current utterance.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import HeadMotionStream, make_talking_head_corpus
    >>> from sklearn_headmotion import train_system
    >>> corpus = make_talking_head_corpus(n_utterances=4, duration=(3, 4), random_state=0)
    >>> stream = HeadMotionStream(train_system("mean-pose", corpus), lookahead=0.1)
    >>> speech = corpus.audio[0]
    >>> chunks = [stream.push(speech[i : i + 320]) for i in range(0, len(speech), 320)]
    >>> poses = np.vstack(chunks + [stream.flush()])
    >>> poses.shape == (len(speech) // 160 + 1, 3), stream.latency
    (True, 0.11)
    """

    def __init__(
        self, system, *, lookahead=DEFAULT_LOOKAHEAD, random_state=None, sr=None, frame_rate=None
    ):
        pipeline, self.sr, self.frame_rate = _system_rates(system, sr, frame_rate)
        steps, model = _final_steps(pipeline)
        if not steps or not isinstance(steps[0], AudioFeatures):
            raise ValueError(
                "the pipeline must start with AudioFeatures, the speech front end a stream "
                f"runs incrementally; it starts with {type((steps or [model])[0]).__name__}"
            )
        features, transforms = steps[0], steps[1:]
        for step in transforms:
            if transform_reach(step) is None:
                raise ValueError(
                    f"{type(step).__name__} cannot stream; a stream supports DeltaStacker, "
                    "ContextWindow and FrameWise between the features and the model"
                )
        check_is_fitted(model)
        if features.sr != self.sr or features.frame_rate != self.frame_rate:
            raise ValueError(
                f"the system's AudioFeatures run at sr={features.sr}, frame_rate="
                f"{features.frame_rate:g}, not at sr={self.sr}, frame_rate={self.frame_rate:g}"
            )
        if isinstance(lookahead, bool) or not isinstance(lookahead, Real):
            raise ValueError(f"lookahead must be a number of seconds, got {lookahead!r}")
        if not math.isfinite(lookahead) or lookahead < 0:
            raise ValueError(f"lookahead must be >= 0 seconds, got {lookahead!r}")
        self._generator = make_generator(model)
        self._n_lookahead = int(round(lookahead * self.frame_rate))
        self._frontend = AudioFrontEnd(
            features,
            transforms,
            energy_column=getattr(model, "energy_column", None),
            n_inputs=model.n_features_in_,
            history=self._generator.history,
        )
        self.lookahead = self._n_lookahead / self.frame_rate
        self.latency = (self._n_lookahead + 1) / self.frame_rate
        hop = self._frontend.hop
        # Frames whose windows end within one frame of a pose's emission: the newest
        # frame a pose can read is `t + lookahead - _unheard`.
        self._unheard = max(math.ceil(self._frontend.reach / hop) - 1, 0)
        reach = self._generator.reach + sum(transform_reach(step) for step in transforms)
        self.exact_lookahead = (reach + self._unheard) / self.frame_rate
        self._rng = check_random_state(random_state)
        self.n_utterances = 0
        self._start_utterance()

    def __repr__(self):
        return (
            f"HeadMotionStream({type(self._generator.model).__name__}, sr={self.sr}, "
            f"frame_rate={self.frame_rate:g}, lookahead={self.lookahead:g})"
        )

    def _start_utterance(self):
        self._frontend.reset()
        seed = int(self._rng.randint(2**31 - 1))
        self._generator.start(np.random.default_rng(seed))
        self.n_emitted = 0
        self._n_chunks = 0

    def push(self, audio_chunk):
        """Add speech; return the poses that became final.

        Parameters
        ----------
        audio_chunk : array-like of shape (n_samples,)
            Mono samples at ``sr``: floats in [-1, 1] or integer PCM (scaled by its
            dtype's range). Any length, empty included.

        Returns
        -------
        ndarray of shape (n_poses, 3)
            Pitch, yaw, roll in degrees of the next ``n_poses`` frames.

        Raises
        ------
        ValueError
            A chunk that is not 1-D, holds NaN or infinite samples, or floats far
            outside [-1, 1] (named by its index in the utterance).
        """
        where = f"chunk {self._n_chunks} of utterance {self.n_utterances}"
        samples = self._frontend.check_chunk(audio_chunk, where)
        self._n_chunks += 1
        self._frontend.push(samples)
        ready = self._frontend.n_samples // self._frontend.hop - self._n_lookahead
        cuts = [t + self._n_lookahead - self._unheard for t in range(self.n_emitted, ready)]
        return self._emit(cuts)

    def flush(self):
        """End the utterance: its remaining poses, which see the whole of its end.

        Returns
        -------
        ndarray of shape (n_poses, 3)
            The poses up to the utterance's last frame (``1 + n_samples // hop`` frames
            in all, as offline). The next :meth:`push` starts a new utterance, with the
            next take of a sampling system.
        """
        n_frames = self._frontend.finish() if self._frontend.n_samples else 0
        poses = self._emit([n_frames - 1] * (n_frames - self.n_emitted))
        if n_frames:
            self.n_utterances += 1
            self._start_utterance()
        return poses

    def _emit(self, cuts):
        frames = np.arange(self.n_emitted, self.n_emitted + len(cuts))
        if not len(cuts):
            return np.zeros((0, self._n_outputs))
        # Inputs are checked once, in push: scikit-learn's checks of every frame's
        # scaler call would cost more than the model.
        with config_context(assume_finite=True, skip_parameter_validation=True):
            poses = self._generator.poses(self._frontend, frames, cuts)
        self.n_emitted += len(cuts)
        self._frontend.release(self.n_emitted)
        return poses

    @property
    def _n_outputs(self):
        return self._generator.model.n_outputs_


def _system_rates(system, sr, frame_rate):
    """The pipeline, sr and frame rate of a TrainedSystem or a fitted pipeline."""
    if isinstance(system, TrainedSystem):
        for name, given, own in (
            ("sr", sr, system.sr),
            ("frame_rate", frame_rate, system.frame_rate),
        ):
            if given is not None and given != own:
                raise ValueError(f"{name}={given} differs from the system's own {own}")
        return system.pipeline, system.sr, system.frame_rate
    if not isinstance(system, Pipeline):
        raise ValueError(
            f"system must be a TrainedSystem or a fitted Pipeline, got {type(system).__name__}"
        )
    if sr is None or frame_rate is None:
        raise ValueError("a pipeline carries no rates: give sr and frame_rate")
    if isinstance(sr, bool) or not isinstance(sr, Integral) or sr <= 0:
        raise ValueError(f"sr must be a positive whole number, got {sr!r}")
    if isinstance(frame_rate, bool) or not isinstance(frame_rate, Real) or not frame_rate > 0:
        raise ValueError(f"frame_rate must be a positive number, got {frame_rate!r}")
    return system, int(sr), float(frame_rate)
