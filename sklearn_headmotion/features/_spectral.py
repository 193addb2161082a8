"""The spectral analysis of the default front end, in NumPy and SciPy only.

These are librosa's own definitions (``stft`` with a periodic Hann window, the Slaney
mel filterbank, the orthonormal DCT-II cepstrum, ``util.frame``, ``resample`` with
soxr's high quality), written out here so that the default path never imports
librosa's core modules: importing them compiles numba functions and writes numba's
on-disk cache, which processes running at once can corrupt (see ``_numba_cache``).
``tests/features/test_spectral.py`` checks each one against librosa.
"""

import functools

import numpy as np
import scipy.fft
from scipy.signal import get_window

__all__ = [
    "frame_signal",
    "mel_filterbank",
    "mfcc_from_log_mel",
    "onset_strength",
    "onset_times",
    "peak_pick",
    "power_spectrogram",
    "resample",
    "shared_mel_filterbank",
]


def frame_signal(y, frame_length, hop_length):
    """Frames of ``y`` as rows: frame ``i`` is ``y[i * hop : i * hop + frame_length]``.

    A view, as ``librosa.util.frame(y, ...).T``.

    Parameters
    ----------
    y : ndarray of shape (n_samples,)
        The signal.
    frame_length, hop_length : int
        Samples per frame and between frame starts.

    Returns
    -------
    ndarray of shape (n_frames, frame_length)
        ``n_frames = 1 + (n_samples - frame_length) // hop_length``.
    """
    if len(y) < frame_length:
        raise ValueError(f"{len(y)} samples cannot hold a frame of {frame_length}.")
    return np.lib.stride_tricks.sliding_window_view(y, frame_length)[::hop_length]


@functools.lru_cache(maxsize=16)
def _padded_hann(n_fft, win_length):
    """The periodic Hann window of ``win_length`` zero-padded to ``n_fft`` (read-only)."""
    window = np.zeros(n_fft)
    left = (n_fft - win_length) // 2
    window[left : left + win_length] = get_window("hann", win_length, fftbins=True)
    window.setflags(write=False)
    return window


def power_spectrogram(y, *, n_fft, hop_length, win_length=None, center=False):
    """Power of the short-time Fourier transform, one column per frame.

    The frames and window of ``librosa.stft`` (periodic Hann of ``win_length`` samples,
    zero-padded to ``n_fft`` in the middle; ``center`` pads ``n_fft // 2`` zeros at both
    ends, librosa's default ``pad_mode="constant"``), computed in float64 and stored as
    complex64 as librosa does for a float32 signal.

    Parameters
    ----------
    y : ndarray of shape (n_samples,)
        The signal.
    n_fft, hop_length : int
        FFT size and hop, in samples.
    win_length : int, default=None
        Window length (``n_fft`` if None).
    center : bool, default=False
        Frame ``i`` centred on sample ``i * hop_length``.

    Returns
    -------
    ndarray of shape (1 + n_fft // 2, n_frames), float32
        ``|X|**2``.
    """
    window = _padded_hann(n_fft, n_fft if win_length is None else win_length)
    if center:
        y = np.pad(y, n_fft // 2, mode="constant")
    frames = frame_signal(y, n_fft, hop_length)
    spectrum = np.fft.rfft(window * frames, axis=-1).astype(np.complex64)
    return (spectrum.real**2 + spectrum.imag**2).T


# Slaney's mel scale (librosa's htk=False): linear below 1 kHz, logarithmic above.
_F_SP = 200.0 / 3
_MIN_LOG_HZ = 1000.0
_MIN_LOG_MEL = _MIN_LOG_HZ / _F_SP
_LOGSTEP = np.log(6.4) / 27.0


def _hz_to_mel(frequencies):
    frequencies = np.asarray(frequencies, dtype=np.float64)
    above = np.log(np.maximum(frequencies, _MIN_LOG_HZ) / _MIN_LOG_HZ) / _LOGSTEP
    return np.where(frequencies >= _MIN_LOG_HZ, _MIN_LOG_MEL + above, frequencies / _F_SP)


def _mel_to_hz(mels):
    mels = np.asarray(mels, dtype=np.float64)
    above = _MIN_LOG_HZ * np.exp(_LOGSTEP * (mels - _MIN_LOG_MEL))
    return np.where(mels >= _MIN_LOG_MEL, above, _F_SP * mels)


def mel_filterbank(sr, n_fft, n_mels, fmin=0.0, fmax=None):
    """Slaney-normalized triangular mel filters (``librosa.filters.mel``'s defaults).

    Parameters
    ----------
    sr, n_fft, n_mels : int
        Sampling rate, FFT size and number of bands.
    fmin, fmax : float
        The band edges in Hz (``fmax`` None: ``sr / 2``).

    Returns
    -------
    ndarray of shape (n_mels, 1 + n_fft // 2), float32
        Filter weights: mel power is ``weights @ power``.
    """
    fmax = sr / 2.0 if fmax is None else fmax
    fft_frequencies = np.fft.rfftfreq(n_fft, 1.0 / sr)
    edges = _mel_to_hz(np.linspace(_hz_to_mel(fmin), _hz_to_mel(fmax), n_mels + 2))
    widths = np.diff(edges)
    ramps = np.subtract.outer(edges, fft_frequencies)
    lower = -ramps[:-2] / widths[:-1, None]
    upper = ramps[2:] / widths[1:, None]
    weights = np.maximum(0, np.minimum(lower, upper)).astype(np.float32)
    weights *= (2.0 / (edges[2:] - edges[:-2]))[:, None]
    return weights


@functools.lru_cache(maxsize=16)
def shared_mel_filterbank(sr, n_fft, n_mels):
    """:func:`mel_filterbank`, built once per setting and read-only: a short utterance
    took as long to build its filters as to use them."""
    basis = mel_filterbank(sr, n_fft, n_mels)
    basis.setflags(write=False)
    return basis


def mfcc_from_log_mel(log_mel, n_mfcc):
    """The first ``n_mfcc`` orthonormal DCT-II coefficients of each column of ``log_mel``.

    ``librosa.feature.mfcc(S=log_mel, n_mfcc=n_mfcc)`` (no liftering).

    Parameters
    ----------
    log_mel : ndarray of shape (n_mels, n_frames)
        Log mel spectrum.
    n_mfcc : int
        Coefficients kept, from the 0th.

    Returns
    -------
    ndarray of shape (n_mfcc, n_frames)
    """
    return scipy.fft.dct(log_mel, axis=-2, type=2, norm="ortho")[:n_mfcc]


def resample(y, orig_sr, target_sr):
    """``y`` at ``target_sr``: soxr's high quality, ``ceil(n * ratio)`` samples.

    ``librosa.resample``'s default (``res_type="soxr_hq"``, ``fix=True``). soxr is a
    dependency of librosa, so it is installed wherever the package is.

    Parameters
    ----------
    y : ndarray of shape (n_samples,)
        The signal.
    orig_sr, target_sr : int
        Its rate and the rate wanted.

    Returns
    -------
    ndarray of shape (ceil(n_samples * target_sr / orig_sr),), the dtype of ``y``
    """
    import soxr

    if orig_sr == target_sr:
        return y
    n_samples = int(np.ceil(len(y) * float(target_sr) / orig_sr))
    resampled = soxr.resample(y, orig_sr, target_sr, quality="soxr_hq")
    fixed = np.zeros(n_samples, dtype=y.dtype)
    fixed[: min(n_samples, len(resampled))] = resampled[:n_samples]
    return fixed


def _power_to_db(power, amin=1e-10, top_db=80.0):
    """``librosa.power_to_db`` with ``ref=1``: 10 log10, floored ``top_db`` below the peak."""
    level = 10.0 * np.log10(np.maximum(amin, power))
    return np.maximum(level, level.max() - top_db)


def onset_strength(y, sr, *, n_fft=2048, hop_length=512, n_mels=128):
    """Spectral flux of the mel spectrogram in dB, one value per frame.

    ``librosa.onset.onset_strength``'s defaults: the mean over mel bands of the rise
    of each band's level (dB) from the previous frame, shifted so that frame ``i`` is
    centred on sample ``i * hop_length``.

    Parameters
    ----------
    y : ndarray of shape (n_samples,)
        The signal.
    sr : int
        Its sampling rate.
    n_fft, hop_length, n_mels : int
        The analysis: FFT size, hop and mel bands.

    Returns
    -------
    ndarray of shape (n_frames,)
    """
    power = power_spectrogram(y, n_fft=n_fft, hop_length=hop_length, center=True)
    level = _power_to_db(mel_filterbank(sr, n_fft, n_mels) @ power)
    flux = np.maximum(0.0, level[:, 1:] - level[:, :-1]).mean(axis=0)
    lead = 1 + n_fft // (2 * hop_length)
    return np.concatenate([np.zeros(lead, dtype=flux.dtype), flux])[: level.shape[1]]


def _window_statistics(x, before, after):
    """Max and mean of ``x[max(0, n - before) : min(n + after, len(x))]`` for every n."""
    n = len(x)
    padded = np.concatenate([np.full(before, -np.inf), x, np.full(after - 1, -np.inf)])
    maxima = np.lib.stride_tricks.sliding_window_view(padded, before + after).max(axis=1)
    sums = np.concatenate([[0.0], np.cumsum(x, dtype=np.float64)])
    start = np.maximum(np.arange(n) - before, 0)
    stop = np.minimum(np.arange(n) + after, n)
    return maxima, (sums[stop] - sums[start]) / (stop - start)


def peak_pick(x, *, pre_max, post_max, pre_avg, post_avg, delta, wait):
    """Indices of the peaks of ``x`` by ``librosa.util.peak_pick``'s rule.

    Frame ``n`` is a peak when it is the maximum of ``x[n - pre_max : n + post_max]``
    and at least ``delta`` above the mean of ``x[n - pre_avg : n + post_avg]`` (both
    windows cut at the ends), and no peak lies in the ``wait`` frames before it.

    Parameters
    ----------
    x : ndarray of shape (n,)
        The envelope.
    pre_max, post_max, pre_avg, post_avg, wait : int
        Window extents in frames (``post_max`` and ``post_avg`` at least 1).
    delta : float
        Height above the local mean.

    Returns
    -------
    ndarray of int
    """
    x = np.asarray(x, dtype=np.float64)
    if not len(x):
        return np.zeros(0, dtype=int)
    maxima, _ = _window_statistics(x, pre_max, post_max)
    _, means = _window_statistics(x, pre_avg, post_avg)
    candidates = np.flatnonzero((x == maxima) & (x >= means + delta))
    peaks, free_from = [], 0
    for n in candidates:  # the wait after each peak: a short loop over the candidates
        if n >= free_from:
            peaks.append(n)
            free_from = n + wait + 1
    return np.asarray(peaks, dtype=int)


def onset_times(y, sr, *, hop_length=512):
    """Onset times (s) of ``y``: ``librosa.onset.onset_detect``'s defaults, no backtracking.

    The onset strength normalized to [0, 1], then :func:`peak_pick` with 30 ms before a
    peak for the maximum and the wait, 100 ms either side for the mean, and ``delta``
    0.07.

    Parameters
    ----------
    y : ndarray of shape (n_samples,)
        The speech, as :func:`onset_strength` takes it.
    sr : int
        Samples per second.
    hop_length : int, default=512
        Hop of the onset strength.

    Returns
    -------
    ndarray of shape (n_onsets,)
    """
    envelope = onset_strength(y, sr, hop_length=hop_length)
    envelope = envelope - envelope.min()
    envelope /= envelope.max() + np.finfo(envelope.dtype).tiny
    if not envelope.any() or not np.all(np.isfinite(envelope)):
        return np.zeros(0)
    frames = peak_pick(
        envelope,
        pre_max=int(np.ceil(0.03 * sr // hop_length)),
        post_max=int(np.ceil(0.00 * sr // hop_length + 1)),
        pre_avg=int(np.ceil(0.10 * sr // hop_length)),
        post_avg=int(np.ceil(0.10 * sr // hop_length + 1)),
        wait=int(np.ceil(0.03 * sr // hop_length)),
        delta=0.07,
    )
    return frames * hop_length / sr
