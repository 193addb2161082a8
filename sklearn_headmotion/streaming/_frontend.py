"""The speech front end of a stream: audio in chunks -> the system's inputs, frame by frame.

Every frame is analysed once, as soon as its analysis windows have been heard, with the
same code as :class:`~sklearn_headmotion.AudioFeatures` (so the energy, the mel bands and
YIN's F0 of a frame are the offline ones). The features a model reads at frame ``t``
are those of the recording *cut off* at the newest frame heard: the steps that look at
the whole utterance (the mel floor and the voicing threshold, relative to its loudest
frame; the F0 interpolated across unvoiced gaps; the deltas and context windows at the
end) see the utterance heard so far, which is what a stream can know.
"""

import numpy as np

from ..features import ContextWindow, DeltaStacker, FrameWise
from ..features._audio import _ENERGY_FLOOR, _check_waveform

#: Frames of analyses kept before the oldest frame a model still reads: the F0 of an
#: unvoiced gap is interpolated from a voiced frame at most this far back.
F0_HISTORY = 300


def transform_reach(step):
    """Frames before and after a frame that a feature step reads (``None``: unknown)."""
    if isinstance(step, DeltaStacker):
        return max((len(w) // 2 for w in step.windows_), default=0)
    if isinstance(step, ContextWindow):
        return int(np.max(np.abs(step.offsets_))) if len(step.offsets_) else 0
    if isinstance(step, FrameWise):
        return 0
    return None


class AudioFrontEnd:
    """Per-frame analyses of a stream of speech and the model inputs computed from them.

    Parameters
    ----------
    features : AudioFeatures
        The system's front end (YIN F0 only: pYIN decodes whole utterances).
    transforms : list of transformers
        The fitted steps between the audio features and the model.
    energy_column : int or None
        The column of the model's inputs holding the log energy, when the model reads
        nothing else; None for others.
    n_inputs : int
        Number of model inputs per frame.
    history : int
        Frames before the current one the model reads.
    """

    def __init__(self, features, transforms, *, energy_column, n_inputs, history):
        if features.f0_method != "yin":
            raise ValueError(
                f'f0_method="{features.f0_method}" decodes whole utterances and cannot '
                'stream; train the system with f0_method="yin" (the default)'
            )
        self.features = features
        self.transforms = list(transforms)
        self.settings = features._analysis_settings()
        self.hop = self.settings["hop"]
        # The log energy passes DeltaStacker unchanged (static columns come first).
        self.energy_only = (
            energy_column is not None
            and all(isinstance(step, DeltaStacker) for step in self.transforms)
            and energy_column % n_inputs == features.n_mfcc
        )
        self.energy_column = energy_column
        lengths = [self.settings["n_fft"]]
        if not self.energy_only:
            lengths.append(self.settings["f0_frame_length"])
        self._lengths = lengths
        #: Samples past a frame's centre that its analysis windows reach.
        self.reach = max(n - n // 2 for n in lengths)
        self._back = sum(transform_reach(step) for step in self.transforms)
        self._keep = history + self._back + (0 if self.energy_only else F0_HISTORY) + 1
        self.reset()
        # The first analysis warms up the code and its caches: done here, so that the
        # first chunk of a live stream is not late.
        self._silent_inputs()

    def reset(self):
        """Forget the utterance: the next sample is its first."""
        self._samples = np.zeros(0, dtype=np.float32)
        self._sample_offset = 0  # absolute index of self._samples[0]
        self.n_samples = 0
        self._frames = {"energy": np.zeros(0, dtype=np.float32)}
        if not self.energy_only:
            n_mels = self.settings["mel_basis"].shape[0]
            self._frames.update(
                mel=np.zeros((n_mels, 0), dtype=np.float32),
                f0=np.zeros(0),
                aperiodicity=np.zeros(0),
                peaks=np.zeros((2, 0)),
            )
        self._frame_offset = 0  # absolute index of the first frame kept
        self.n_frames = 0  # frames analysed
        self.ended = False

    def check_chunk(self, chunk, where):
        """One chunk of audio as float32 samples, checked as offline waveforms are."""
        if np.ndim(chunk) == 1 and np.size(chunk) == 0:
            return np.zeros(0, dtype=np.float32)
        # The offline checks: 1-D, numeric, finite, integer PCM scaled, floats in range.
        return _check_waveform(chunk, where=where, sr=self.features.sr, min_samples=0)

    def push(self, samples):
        """Add samples; analyse every frame whose windows are now complete."""
        self._samples = np.concatenate([self._samples, samples])
        self.n_samples += len(samples)
        ready = (self.n_samples - self.reach) // self.hop + 1
        self._analyse(max(ready, 0))

    def finish(self):
        """End the utterance: its last frames are analysed with zeros past its end."""
        self.ended = True
        self._analyse(1 + self.n_samples // self.hop)
        return self.n_frames

    def _segment(self, first, stop, frame_length):
        """Samples of frames ``first .. stop - 1`` centred on ``t * hop``, zeros outside."""
        half = frame_length // 2
        begin, end = first * self.hop - half, (stop - 1) * self.hop - half + frame_length
        segment = np.zeros(end - begin, dtype=np.float32)
        lo, hi = max(begin, 0), min(end, self.n_samples)
        if hi > lo:
            offset = self._sample_offset
            segment[lo - begin : hi - begin] = self._samples[lo - offset : hi - offset]
        return segment

    def _analyse(self, stop):
        """Analyse frames ``n_frames .. stop - 1`` (energy; mel bands, F0 and peaks)."""
        first = self.n_frames
        if stop <= first:
            return
        features, settings = self.features, self.settings
        energy, mel = features._frame_spectra(
            self._segment(first, stop, settings["n_fft"]), settings
        )
        new = {"energy": energy.astype(np.float32)}
        if not self.energy_only:
            new["mel"] = mel.astype(np.float32)
            new["f0"], new["aperiodicity"] = features._frame_pitch(
                self._segment(first, stop, settings["f0_frame_length"]), settings
            )
            # The strongest band and frame heard up to each frame, that frame included.
            previous = self._frames["peaks"][:, -1:] if self.n_frames else np.zeros((2, 1))
            loudest = np.vstack([new["mel"].max(axis=0), new["energy"]])
            new["peaks"] = np.maximum.accumulate(np.hstack([previous, loudest]), axis=1)[:, 1:]
        for name, values in new.items():
            self._frames[name] = np.concatenate([self._frames[name], values], axis=-1)
        self.n_frames = stop
        # Samples that no later frame's window reaches are dropped.
        oldest = stop * self.hop - max(n // 2 for n in self._lengths)
        cut = max(0, oldest - self._sample_offset)
        self._samples = self._samples[cut:]
        self._sample_offset += cut

    def release(self, frame):
        """Forget the analyses that no pose from ``frame`` on reads."""
        drop = max(0, frame - self._keep - self._frame_offset)
        if drop:
            for name, values in self._frames.items():
                self._frames[name] = values[..., drop:]
            self._frame_offset += drop

    def energy(self, first, last):
        """The model's log-energy input of frames ``first .. last`` (``energy_column``)."""
        if not self.energy_only:
            return self.inputs(first, last)[:, self.energy_column]
        self._check_kept(first)
        energy = self._frames["energy"][first - self._frame_offset : last + 1 - self._frame_offset]
        return np.log(energy + _ENERGY_FLOOR).astype(np.float64)  # as the offline column

    def inputs(self, first, last):
        """The model's inputs for frames ``first .. last`` of the utterance heard so far.

        ``last`` is at most the newest frame analysed; the recording is taken to end
        there (its edge rules apply), and its whole-utterance statistics are those of
        the frames heard. Before any frame is heard, the inputs of one silent frame.
        """
        if last < 0:
            return self._silent_inputs()
        lo = max(0, first - self._back)
        return self._transformed(self._static(lo, last))[first - lo :]

    def _transformed(self, static):
        """The transform steps over one utterance's features (no validation per frame)."""
        x = static
        for step in self.transforms:
            x = step._stack(x) if hasattr(step, "_stack") else step.transform([x])[0]
        return x

    def _static(self, first, last):
        """The audio features of frames ``first .. last``, the utterance cut at ``last``.

        The cepstra are computed over those frames (and the smoothing's reach before
        them); the F0 over the last :data:`F0_HISTORY` frames, whose voiced frames its
        interpolation reads.
        """
        self._check_kept(first)
        features, offset = self.features, self._frame_offset
        mel_peak, energy_peak = self._frames["peaks"][:, last - offset]
        near = max(offset, first - features.smoothing // 2)
        mel = self._frames["mel"][:, near - offset : last + 1 - offset]
        mfcc = features._mfcc(mel, mel_peak)[first - near :]
        far = max(offset, first - F0_HISTORY)
        pitch = {
            name: self._frames[name][far - offset : last + 1 - offset]
            for name in ("energy", "f0", "aperiodicity")
        }
        log_f0, voicing = features._yin_log_f0(pitch, self.settings, energy_peak)
        log_energy = np.log(pitch["energy"] + _ENERGY_FLOOR)
        rows = slice(first - far, None)
        return features._stack_columns(mfcc, log_energy[rows], log_f0[rows], voicing[rows])

    def _silent_inputs(self):
        features, settings = self.features, self.settings
        energy, mel = features._frame_spectra(np.zeros(settings["n_fft"], np.float32), settings)
        frames = {"energy": energy, "mel": mel, "f0": np.zeros(1), "aperiodicity": np.ones(1)}
        return self._transformed(features._static_features(frames, settings, peaks=(1.0, 1.0)))

    def _check_kept(self, first):
        if first < self._frame_offset:
            raise RuntimeError(
                f"frame {first} is no longer kept (oldest {self._frame_offset}); the "
                "stream's history is too short for its model"
            )
