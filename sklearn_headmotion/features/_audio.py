"""The speech front end: smoothed MFCC, log energy and log F0 per frame."""

import os
from numbers import Integral, Real

import numpy as np
import scipy.fft
from joblib import delayed
from scipy.ndimage import median_filter, uniform_filter1d
from sklearn.base import BaseEstimator, TransformerMixin

from .._compat import Interval, StrOptions, _fit_context, validate_params
from .._files import raise_if_unreadable
from .._sequences import LazyRecordings
from ..utils._parallel import N_JOBS, one_blas_thread, run_parallel
from . import _spectral
from ._audio_files import read_audio
from ._numba_cache import numba_cache_lock

# Frames analyzed at once by the F0 tracker; bounds its memory on long recordings.
_F0_BLOCK_FRAMES = 1024
# Floor of the frame energy before the logarithm (an all-zero frame stays finite).
_ENERGY_FLOOR = 1e-10
# Dynamic range kept in the mel spectrum: 80 dB.
_MEL_DYNAMIC_RANGE = 1e-8
# Frames quieter than this (dBFS) are never voiced, whatever their periodicity.
_ABSOLUTE_SILENCE_DB = -80.0


@validate_params(
    {
        "n_samples": [Interval(Integral, 0, None, closed="left")],
        "sr": [Interval(Integral, 1, None, closed="left")],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
    },
    prefer_skip_nested_validation=True,
)
def n_feature_frames(n_samples, sr, frame_rate=100.0):
    """Number of feature frames :class:`AudioFeatures` returns for a waveform.

    Frame ``i`` is centered on sample ``i * hop`` with ``hop = sr / frame_rate``, i.e. at
    ``t = i / frame_rate``; frames run while their center is inside the signal:
    ``1 + n_samples // hop``.

    Parameters
    ----------
    n_samples : int
        Length of the waveform at ``sr``.
    sr : int
        Sampling rate of the analysis.
    frame_rate : float, default=100.0
        Feature frames per second.

    Returns
    -------
    int
        Number of frames.

    Examples
    --------
    >>> n_feature_frames(16000, sr=16000)  # one second
    101
    """
    return 1 + int(n_samples) // _hop_length(sr, frame_rate)


def _pyin(y, **options):
    """``librosa.pyin``, the one numba-compiled function the features can reach.

    Every call holds the inter-process lock of numba's cache (see ``_numba_cache``).
    """
    with numba_cache_lock():
        import librosa

        return librosa.pyin(y, **options)


def _hop_length(sr, frame_rate):
    hop = sr / frame_rate
    if abs(hop - round(hop)) > 1e-9:
        raise ValueError(
            f"sr / frame_rate must be a whole number of samples so that frame i lies at "
            f"i / frame_rate exactly; sr={sr} and frame_rate={frame_rate} give {hop}."
        )
    return int(round(hop))


def _pcm_to_float(x):
    """Scale integer PCM by its dtype's range; pass floats through."""
    if x.dtype.kind == "i":
        return x.astype(np.float32) / np.float32(2 ** (8 * x.dtype.itemsize - 1))
    if x.dtype.kind == "u":
        half = 2 ** (8 * x.dtype.itemsize - 1)
        return (x.astype(np.float32) - half) / np.float32(half)
    return x


def _centered_segments(y, frame_length, hop, n_frames, block_frames=None):
    """The samples of frames ``t = 0 .. n_frames - 1`` centered on ``t * hop``, in blocks.

    Framing a block's segment (``center=False``) gives the same frames as framing ``y``
    zero-padded by ``frame_length // 2`` on each side, without that padded copy: each
    block of ``block_frames`` frames is cut from ``y`` (zeros past its ends), so a long
    recording costs one block at a time.

    Yields
    ------
    start : int
        Index of the block's first frame.
    segment : ndarray of shape ((n_block_frames - 1) * hop + frame_length,)
        The block's samples.
    """
    block_frames = _F0_BLOCK_FRAMES if block_frames is None else block_frames
    half = frame_length // 2
    for start in range(0, n_frames, block_frames):
        stop = min(start + block_frames, n_frames)
        first, last = start * hop - half, (stop - 1) * hop - half + frame_length
        segment = np.zeros(last - first, dtype=y.dtype)
        lo, hi = max(first, 0), min(last, len(y))
        if hi > lo:
            segment[lo - first : hi - first] = y[lo:hi]
        yield start, segment


def _check_waveform(x, *, where, sr, min_samples):
    """Return one validated mono waveform, read from disk if ``x`` is a path."""
    if isinstance(x, (str, os.PathLike)):
        y = read_audio(x, sr)
        where = f"{where} ({os.fspath(x)!r})"
    else:
        if isinstance(x, bytes):
            raise TypeError(f"{where} is bytes; pass a waveform array or a file path.")
        y = np.asarray(x)
        if y.dtype == bool:
            raise TypeError(f"{where} is a boolean array; expected a numeric waveform.")
        if y.dtype == object or y.dtype.kind not in "biuf":
            raise TypeError(f"{where} has dtype {y.dtype}; expected a numeric waveform.")
        if y.ndim != 1:
            raise ValueError(
                f"{where} has shape {y.shape}; expected a 1-D mono waveform (average "
                "the channels first, e.g. x.mean(axis=0) for librosa's channel-first "
                "layout)."
            )
        y = _pcm_to_float(y)
    if len(y) < min_samples:
        raise ValueError(
            f"{where} has {len(y)} samples; at least one analysis window "
            f"({min_samples} samples at sr={sr}) is needed."
        )
    if not np.isfinite(y.sum(dtype=np.float64)):  # one pass, no mask of a long file
        bad = int(np.flatnonzero(~np.isfinite(y))[0])
        raise ValueError(f"{where} contains NaN or infinite samples (first at sample {bad}).")
    peak = float(max(y.max(), -y.min())) if len(y) else 0.0  # no |y| copy of a long file
    if peak > _MAX_FLOAT_PEAK:
        raise ValueError(
            f"{where} is a float waveform with samples up to {peak:.4g}; float audio must "
            "lie within [-1, 1]. Integer PCM values stored as floats? Divide by 32768 "
            "(16-bit) or pass the integer array itself."
        )
    return np.asarray(y, dtype=np.float32)


# Float waveforms beyond this peak are integer PCM in disguise, not clipped audio.
_MAX_FLOAT_PEAK = 4.0


def _audio_collection(X):
    """The elements of an audio collection: a list of waveforms/paths or a 2-D array."""
    if isinstance(X, (str, os.PathLike)):
        raise TypeError("X must be a list of waveforms or file paths; for one file pass [X].")
    if isinstance(X, LazyRecordings):
        return X  # each waveform is read (and checked) when transform reaches it
    if isinstance(X, np.ndarray):
        if X.ndim == 2 and X.dtype != object:
            return list(X)
        if X.ndim == 1 and X.dtype == object:
            return list(X)
        if X.ndim == 1:
            raise ValueError(
                "X is a single 1-D waveform; AudioFeatures takes a collection: pass [X]."
            )
        raise ValueError(f"X must be a list of waveforms, got an array of shape {X.shape}.")
    if not isinstance(X, (list, tuple)):
        raise TypeError(f"X must be a list of waveforms or file paths, got {type(X).__name__}.")
    if len(X) == 0:
        raise ValueError("X is an empty collection; at least one waveform needed.")
    if all(isinstance(v, Real) for v in X[:10]):
        raise ValueError(
            "X looks like a single waveform (a list of numbers); AudioFeatures takes a "
            "collection of waveforms: pass [X]."
        )
    return list(X)


def _yin(segment, frame_length, hop, sr, fmin, fmax, trough_threshold=0.1):
    """YIN F0 and aperiodicity of the frames of a signal (de Cheveigné & Kawahara 2002).

    Parameters
    ----------
    segment : ndarray of shape (n_samples,)
        The signal; frame ``t`` is ``segment[t * hop : t * hop + frame_length]``.
    frame_length, hop : int
        Frame length and hop in samples.
    sr, fmin, fmax : float
        Sampling rate and F0 search range.
    trough_threshold : float
        The absolute threshold of step 4 of YIN: the first dip of the cumulative mean
        normalized difference below it is taken as the period, else the global minimum.

    Returns
    -------
    f0 : ndarray of shape (n_frames,)
        Estimated F0 in Hz.
    aperiodicity : ndarray of shape (n_frames,)
        The normalized difference at the chosen period: near 0 for a periodic frame,
        near 1 for noise.
    """
    min_period = max(int(np.floor(sr / fmax)), 2)
    max_period = min(int(np.ceil(sr / fmin)), frame_length - 2)
    diff = _difference_function(segment, frame_length, hop, max_period)
    # Cumulative mean normalized difference (YIN eq. 8), lags min_period .. max_period,
    # computed in place over the difference function.
    cumulative = np.cumsum(diff, axis=1)
    np.maximum(cumulative, np.finfo(float).tiny, out=cumulative)
    cmndf = diff[:, min_period - 1 :]
    cmndf *= np.arange(min_period, max_period + 1)
    cmndf /= cumulative[:, min_period - 1 :]

    index = _first_trough(cmndf, trough_threshold)
    rows = np.arange(len(cmndf))
    aperiodicity = cmndf[rows, index]
    # Parabolic interpolation of the dip refines the period below one sample.
    last = cmndf.shape[1] - 1
    left = cmndf[rows, np.maximum(index - 1, 0)]
    right = cmndf[rows, np.minimum(index + 1, last)]
    curvature = left - 2.0 * aperiodicity + right
    inner = (index > 0) & (index < last) & (curvature > 0)
    shift = np.where(inner, 0.5 * (left - right) / np.where(inner, curvature, 1.0), 0.0)
    period = min_period + index + np.clip(shift, -1.0, 1.0)
    return sr / period, np.clip(aperiodicity, 0.0, 1.0)


def _difference_function(segment, frame_length, hop, max_period):
    """YIN's difference function (its eq. 6) of every frame, lags 1 .. ``max_period``.

    Over the overlap of the frame and its lagged copy,
    ``d(k) = sum_{m < N-k} (x[m] - x[m+k])^2 = E(x[0 .. N-k-1]) + E(x[k .. N-1]) - 2 acf(k)``:
    the autocorrelation of all frames by FFT, the partial energies of all frames from one
    cumulative sum of the signal's squares.

    Returns
    -------
    ndarray of shape (n_frames, max_period)
        ``d(1) .. d(max_period)`` per frame, float64, never negative.
    """
    frames = _spectral.frame_signal(segment, frame_length, hop)
    # A transform of frame_length + max_period points avoids circular wrap-around up to
    # max_period without padding to twice the frame.
    n_fft = scipy.fft.next_fast_len(frame_length + max_period, real=True)
    spectrum = scipy.fft.rfft(frames, n=n_fft, axis=1)
    power = spectrum.real**2 + spectrum.imag**2
    acf = scipy.fft.irfft(power, n=n_fft, axis=1, overwrite_x=True)[:, 1 : max_period + 1]
    # prefix[t * hop + i]: the energy of the signal before sample i of frame t.
    prefix = np.zeros(len(segment) + 1)
    np.cumsum(np.square(segment, dtype=np.float64), out=prefix[1:])
    prefix = np.lib.stride_tricks.sliding_window_view(prefix, frame_length + 1)[::hop]
    n = frame_length
    # E(x[0 .. N-k-1]) + E(x[k .. N-1]) for k = 1 .. max_period, then minus 2 acf(k).
    diff = prefix[:, n - 1 : n - max_period - 1 : -1] - prefix[:, 1 : max_period + 1]
    diff += (prefix[:, n] - prefix[:, 0])[:, None]
    diff -= acf
    diff -= acf
    return np.maximum(diff, 0.0, out=diff)


def _first_trough(cmndf, threshold):
    """Per row, the first local minimum below ``threshold``, else the global minimum.

    A local minimum is an interior index lower than its left neighbor and not above its
    right one. Found by descending from each row's first interior value below
    ``threshold``: the values on the way are all below it, so the descent's end is the
    first such minimum unless it ends at an edge; the rows where it does are searched
    in full.
    """
    last = cmndf.shape[1] - 1
    below = cmndf[:, 1:last] < threshold
    candidate = np.flatnonzero(below.any(axis=1))
    index = cmndf.argmin(axis=1)
    position = below[candidate].argmax(axis=1) + 1
    descending = np.arange(len(candidate))
    while len(descending):
        rows, at = candidate[descending], position[descending]
        step = cmndf[rows, at + 1] < cmndf[rows, at]
        position[descending[step]] += 1
        descending = descending[step & (at + 1 < last)]
    rows = candidate
    is_trough = (
        (position < last)
        & (cmndf[rows, position] < cmndf[rows, position - 1])
        & (cmndf[rows, position] <= cmndf[rows, np.minimum(position + 1, last)])
    )
    index[rows[is_trough]] = position[is_trough]
    for row in rows[~is_trough]:  # rare: the descent reached an edge
        index[row] = _first_trough_in_full(cmndf[row], threshold)
    return index


def _first_trough_in_full(values, threshold):
    """:func:`_first_trough` of one row by testing every index."""
    interior = values[1:-1]
    is_trough = (interior < values[:-2]) & (interior <= values[2:]) & (interior < threshold)
    return int(np.argmax(is_trough)) + 1 if is_trough.any() else int(np.argmin(values))


class AudioFeatures(TransformerMixin, BaseEstimator, auto_wrap_output_keys=None):
    """Per-frame acoustic features of speech: smoothed MFCC, log energy and log F0.

    For every utterance the output is an array of shape (n_frames, 14) (15 with
    ``include_voicing``) with columns ``mfcc1 .. mfcc12, log_energy, log_f0``
    (``n_mfcc`` cepstra; c0 is left out since log energy carries the level). Followed by
    :class:`DeltaStacker(order=2) <sklearn_headmotion.DeltaStacker>` this gives the 42
    dimensions of the paper.

    Framing: frame ``i`` is centered on sample ``i * hop``, ``hop = sr / frame_rate``, so
    it lies at ``t = i / frame_rate``; a waveform of ``n`` samples gives
    ``1 + n // hop`` frames (:func:`n_feature_frames`). The signal is zero-padded by half
    a window at both ends.

    - MFCC: a Hann window of ``window`` seconds (FFT size the next power of two),
      ``n_mels`` mel bands from 0 Hz to ``sr / 2``, log mel power (floored 80 dB below
      the utterance's strongest band, as :func:`librosa.power_to_db`),
      orthonormal DCT-II; cepstra 1 .. ``n_mfcc``. "Smoothed MFCC": each cepstral
      trajectory is averaged over ``smoothing`` centered frames (edges repeated).
    - Log energy: natural logarithm of the windowed frame energy, floored at 1e-10.
    - F0: ``"yin"`` runs YIN on frames of ``2 * sr / fmin`` samples (two periods of the
      lowest F0); a frame is voiced when its aperiodicity is below
      ``voicing_threshold`` and its energy is within ``silence_db`` of the utterance's
      loudest frame (and above -80 dBFS). ``"pyin"`` uses :func:`librosa.pyin` and its
      voicing decision (slower; HMM-smoothed). The default analysis is NumPy and
      SciPy only (librosa's definitions, checked against librosa by the tests); pyin
      is compiled by numba, and every pyin call holds an inter-process lock so that
      processes running at once never write numba's on-disk cache together. Voiced
      log F0 is median-filtered over 3 frames; unvoiced frames get log F0
      interpolated linearly from the neighboring voiced frames, held flat before the
      first and after the last voiced frame. An utterance without any voiced frame
      gets the constant ``log(sqrt(fmin * fmax))``. Never NaN or -inf.
    - ``voicing`` (optional last column): the voicing probability, ``1 - aperiodicity``
      for YIN, pYIN's voiced probability for pyin.

    Input: a list of 1-D waveforms sampled at ``sr`` (float in [-1, 1], or integer PCM,
    which is scaled by its dtype's range), a list of paths to audio files (read with
    soundfile; other rates are resampled to ``sr``; channels are averaged to mono, as
    :func:`librosa.load` does), a mix of both, or a 2-D array of equal-length waveforms.

    Parameters
    ----------
    sr : int, default=16000
        Sampling rate of the analysis, and of waveforms given as arrays. An array
        carries no rate of its own, so one recorded at another rate cannot be detected:
        it would be analyzed as if at ``sr`` (an 8 kHz array at 16 kHz gives half the
        frames). Give file paths, which are resampled to ``sr`` on reading, or resample
        arrays first (``librosa.resample``).
    frame_rate : float, default=100.0
        Frames per second; ``sr / frame_rate`` must be a whole number.
    window : float, default=0.025
        Analysis window of the MFCC and energy, in seconds.
    n_mfcc : int, default=12
        Number of cepstral coefficients (c1 .. c_n_mfcc).
    n_mels : int, default=40
        Number of mel bands.
    smoothing : int, default=5
        Length in frames of the centered moving average applied to the MFCC trajectories;
        must be odd; 0 or 1 turns smoothing off.
    f0_method : {"yin", "pyin"}, default="yin"
        F0 tracker.
    fmin, fmax : float, default=60.0, 400.0
        F0 search range in Hz.
    voicing_threshold : float, default=0.3
        YIN aperiodicity below which a frame may be voiced.
    silence_db : float, default=50.0
        Frames more than this many dB below the utterance's loudest frame are unvoiced.
    include_voicing : bool, default=False
        Append the voicing probability column.
    n_jobs : int, default=None
        Utterances processed in parallel (joblib); None is one.
    verbose : int, default=0
        Progress messages of joblib for long corpora.

    Attributes
    ----------
    n_features_out_ : int
        Number of feature columns.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion import AudioFeatures
    >>> sr = 16000
    >>> t = np.arange(sr) / sr
    >>> vowel = 0.3 * np.sin(2 * np.pi * 120 * t) + 0.1 * np.sin(2 * np.pi * 240 * t)
    >>> feats = AudioFeatures(sr=sr).fit_transform([vowel])[0]
    >>> feats.shape
    (101, 14)
    >>> round(float(np.exp(np.median(feats[:, -1]))))
    120
    """

    _parameter_constraints = {
        "sr": [Interval(Integral, 1000, None, closed="left")],
        "frame_rate": [Interval(Real, 0, None, closed="neither")],
        "window": [Interval(Real, 0, None, closed="neither")],
        "n_mfcc": [Interval(Integral, 1, None, closed="left")],
        "n_mels": [Interval(Integral, 2, None, closed="left")],
        "smoothing": [Interval(Integral, 0, None, closed="left")],
        "f0_method": [StrOptions({"yin", "pyin"})],
        "fmin": [Interval(Real, 0, None, closed="neither")],
        "fmax": [Interval(Real, 0, None, closed="neither")],
        "voicing_threshold": [Interval(Real, 0, 1, closed="both")],
        "silence_db": [Interval(Real, 0, None, closed="left")],
        "include_voicing": ["boolean"],
        "n_jobs": N_JOBS,
        "verbose": ["verbose"],
    }

    # The common checks feed this estimator waveforms instead of frame sequences.
    def __init__(
        self,
        *,
        sr=16000,
        frame_rate=100.0,
        window=0.025,
        n_mfcc=12,
        n_mels=40,
        smoothing=5,
        f0_method="yin",
        fmin=60.0,
        fmax=400.0,
        voicing_threshold=0.3,
        silence_db=50.0,
        include_voicing=False,
        n_jobs=None,
        verbose=0,
    ):
        self.sr = sr
        self.frame_rate = frame_rate
        self.window = window
        self.n_mfcc = n_mfcc
        self.n_mels = n_mels
        self.smoothing = smoothing
        self.f0_method = f0_method
        self.fmin = fmin
        self.fmax = fmax
        self.voicing_threshold = voicing_threshold
        self.silence_db = silence_db
        self.include_voicing = include_voicing
        self.n_jobs = n_jobs
        self.verbose = verbose

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y=None):
        """Check the parameters and the input; nothing is learned from the data.

        Parameters
        ----------
        X : list of waveforms or paths
            Validated (waveforms fully, files for existence); nothing is learned.
        y : None
            Ignored.

        Returns
        -------
        self : AudioFeatures
            The transformer.
        """
        settings = self._analysis_settings()
        # Validate arrays now; files are only checked for existence (read in transform).
        elements = _audio_collection(X)
        for i, x in enumerate([] if isinstance(elements, LazyRecordings) else elements):
            if isinstance(x, (str, os.PathLike)):
                raise_if_unreadable(x, f"X[{i}]: audio file")
                if not os.path.isfile(x):
                    raise FileNotFoundError(f"X[{i}]: audio file not found: {x!r}.")
            else:
                _check_waveform(x, where=f"X[{i}]", sr=self.sr, min_samples=settings["win_length"])
        self.n_features_out_ = len(self.get_feature_names_out())
        return self

    @one_blas_thread  # the same features whatever n_jobs is
    def transform(self, X):
        """Compute the features of every utterance.

        Parameters
        ----------
        X : list of array-like of shape (n_samples_i,) or of paths
            Waveforms at ``sr`` or audio files.

        Returns
        -------
        list of ndarray of shape (n_frames_i, n_features_out)
            Features; ``n_frames_i = 1 + n_samples_i // (sr / frame_rate)``.
        """
        self._validate_params()
        settings = self._analysis_settings()
        elements = _audio_collection(X)
        jobs = (
            delayed(self._features_one)(x, f"X[{i}]", settings) for i, x in enumerate(elements)
        )
        return run_parallel(jobs, n_jobs=self.n_jobs, verbose=self.verbose)

    def _analysis_settings(self):
        if self.fmin >= self.fmax:
            raise ValueError(f"fmin={self.fmin} must be below fmax={self.fmax}.")
        if self.fmax >= self.sr / 2:
            raise ValueError(f"fmax={self.fmax} must be below the Nyquist rate {self.sr / 2}.")
        if self.smoothing > 1 and self.smoothing % 2 == 0:
            raise ValueError(
                f"smoothing={self.smoothing} must be odd so the average stays centered on "
                "the frame (0 or 1 turns it off)."
            )
        if self.n_mfcc >= self.n_mels:
            raise ValueError(
                f"n_mfcc={self.n_mfcc} needs at least n_mfcc + 1 = {self.n_mfcc + 1} mel bands "
                f"(MFCC 0 is dropped), but n_mels={self.n_mels}; raise n_mels or lower n_mfcc."
            )
        hop = _hop_length(self.sr, self.frame_rate)
        win_length = int(round(self.window * self.sr))
        if win_length < hop:
            raise ValueError(
                f"window={self.window} s is shorter than the hop of {hop} samples; frames "
                "would skip samples."
            )
        n_fft = 1 << int(np.ceil(np.log2(win_length)))
        f0_frame_length = 2 * int(np.ceil(self.sr / self.fmin)) + 2
        return {
            "hop": hop,
            "win_length": win_length,
            "n_fft": n_fft,
            "f0_frame_length": f0_frame_length + f0_frame_length % 2,
            "mel_basis": _spectral.shared_mel_filterbank(self.sr, n_fft, self.n_mels),
        }

    def _features_one(self, x, where, settings):
        y = _check_waveform(x, where=where, sr=self.sr, min_samples=settings["win_length"])
        return self._waveform_features(y, settings)

    def _waveform_features(self, y, settings):
        hop = settings["hop"]
        n_frames = 1 + len(y) // hop
        # Block by block, so that a long recording never holds its whole spectrogram:
        # only the energy and the mel bands of every frame are kept.
        energy = np.empty(n_frames, dtype=np.float32)
        mel = np.empty((settings["mel_basis"].shape[0], n_frames), dtype=np.float32)
        for start, segment in _centered_segments(y, settings["n_fft"], hop, n_frames):
            block_energy, block_mel = self._frame_spectra(segment, settings)
            block = slice(start, start + len(block_energy))
            energy[block], mel[:, block] = block_energy, block_mel
        if self.f0_method == "pyin":
            f0, voiced, probability = _pyin(
                y,
                fmin=self.fmin,
                fmax=self.fmax,
                sr=self.sr,
                frame_length=settings["f0_frame_length"],
                hop_length=hop,
                center=True,
                pad_mode="constant",
            )
            log_f0 = _interpolate_log_f0(f0[:n_frames], voiced[:n_frames], self.fmin, self.fmax)
            return self._stack_columns(
                self._mfcc(mel, mel.max()),
                np.log(energy + _ENERGY_FLOOR),
                log_f0,
                probability[:n_frames],
            )
        f0 = np.empty(n_frames)
        aperiodicity = np.empty(n_frames)
        for start, segment in _centered_segments(y, settings["f0_frame_length"], hop, n_frames):
            block_f0, block_aperiodicity = self._frame_pitch(segment, settings)
            block = slice(start, start + len(block_f0))
            f0[block], aperiodicity[block] = block_f0, block_aperiodicity
        frames = {"energy": energy, "mel": mel, "f0": f0, "aperiodicity": aperiodicity}
        return self._static_features(frames, settings)

    def _frame_spectra(self, segment, settings):
        """Energy and mel power of the frames of ``segment``, one every ``hop`` samples.

        The frames of librosa's centered STFT when ``segment`` is cut as
        :func:`_centered_segments` cuts it.
        """
        n_fft = settings["n_fft"]
        power = _spectral.power_spectrogram(
            segment, n_fft=n_fft, hop_length=settings["hop"], win_length=settings["win_length"]
        )
        # Parseval over the one-sided spectrum: the energy of the windowed frame.
        energy = (2.0 * power.sum(axis=0) - power[0] - power[-1]) / n_fft
        return energy, settings["mel_basis"] @ power

    def _frame_pitch(self, segment, settings):
        """YIN F0 and aperiodicity of the frames of ``segment``, as :meth:`_frame_spectra`."""
        return _yin(
            segment, settings["f0_frame_length"], settings["hop"], self.sr, self.fmin, self.fmax
        )

    def _static_features(self, frames, settings, peaks=None):
        """The feature columns from the per-frame analyses of an utterance (YIN F0).

        Parameters
        ----------
        frames : dict
            ``energy`` (n_frames,), ``mel`` (n_mels, n_frames), ``f0`` and
            ``aperiodicity`` (n_frames,) of consecutive frames.
        settings : dict
            From :meth:`_analysis_settings`.
        peaks : tuple of (float, float), default=None
            The utterance's strongest mel band and frame energy; None takes them from
            ``frames`` (the whole utterance). A stream gives those heard so far.
        """
        energy, mel = frames["energy"], frames["mel"]
        mel_peak, energy_peak = (mel.max(), energy.max()) if peaks is None else peaks
        log_f0, probability = self._yin_log_f0(frames, settings, energy_peak)
        log_energy = np.log(energy + _ENERGY_FLOOR)
        return self._stack_columns(self._mfcc(mel, mel_peak), log_energy, log_f0, probability)

    def _yin_log_f0(self, frames, settings, energy_peak):
        """Log F0 (unvoiced frames interpolated) and voicing probability from YIN's output.

        A frame is voiced when YIN finds it periodic and it is loud enough: within
        ``silence_db`` of ``energy_peak`` (the utterance's loudest frame) and above
        -80 dBFS.
        """
        log_energy = np.log(frames["energy"] + _ENERGY_FLOOR)
        level_db = 10.0 * np.log10(np.exp(log_energy) / settings["win_length"] + 1e-20)
        peak_db = 10.0 * np.log10((energy_peak + _ENERGY_FLOOR) / settings["win_length"] + 1e-20)
        loud = (level_db > peak_db - self.silence_db) & (level_db > _ABSOLUTE_SILENCE_DB)
        voiced = (frames["aperiodicity"] < self.voicing_threshold) & loud
        probability = np.where(loud, 1.0 - frames["aperiodicity"], 0.0)
        return _interpolate_log_f0(frames["f0"], voiced, self.fmin, self.fmax), probability

    def _mfcc(self, mel, mel_peak):
        """Smoothed cepstra 1 .. n_mfcc of mel power, floored 80 dB below ``mel_peak``."""
        # Bands more than 80 dB below the utterance's strongest are floored there (as
        # librosa.power_to_db's top_db): near-empty bands would otherwise make the
        # cepstra follow quantization noise.
        log_mel = np.log(np.maximum(mel, max(mel_peak * _MEL_DYNAMIC_RANGE, 1e-10)))
        mfcc = _spectral.mfcc_from_log_mel(log_mel, self.n_mfcc + 1)[1:].T
        if self.smoothing > 1:
            mfcc = uniform_filter1d(mfcc, size=self.smoothing, axis=0, mode="nearest")
        return mfcc

    def _stack_columns(self, mfcc, log_energy, log_f0, voicing):
        columns = [mfcc, log_energy[:, None], log_f0[:, None]]
        if self.include_voicing:
            columns.append(voicing[:, None])
        return np.hstack(columns).astype(np.float64)

    def get_feature_names_out(self, input_features=None):
        """Get the names of the feature columns.

        Parameters
        ----------
        input_features : None
            Ignored; audio has no input feature names.

        Returns
        -------
        ndarray of str
            ``mfcc1 .. mfccN, log_energy, log_f0`` and ``voicing`` if included.
        """
        names = [f"mfcc{k}" for k in range(1, self.n_mfcc + 1)] + ["log_energy", "log_f0"]
        if self.include_voicing:
            names.append("voicing")
        return np.array(names, dtype=object)

    def __sklearn_is_fitted__(self):
        return True  # stateless: transform needs nothing from fit

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.two_d_array = False
        tags.input_tags.one_d_array = True
        tags.requires_fit = False
        return tags


def _interpolate_log_f0(f0, voiced, fmin, fmax):
    """Log F0 with unvoiced frames filled from their voiced neighbors."""
    log_f0 = np.full(len(f0), np.log(np.sqrt(fmin * fmax)))
    voiced = voiced & np.isfinite(f0) & (f0 > 0)
    index = np.flatnonzero(voiced)
    if len(index) == 0:
        return log_f0
    # Median over 3 voiced frames removes isolated octave jumps of the tracker.
    voiced_log = median_filter(np.log(f0[index]), size=3, mode="nearest")
    return np.interp(np.arange(len(f0)), index, voiced_log)
