"""Speech from files: audio files through soundfile, anything else through PyAV.

:func:`read_audio` is what every command and estimator that takes file paths reads
speech with: WAV, FLAC, OGG, MP3 and the other formats libsndfile reads, at any sample
rate and with any number of channels (averaged to mono, as :func:`librosa.load` does);
and, where PyAV is installed (the ``render`` extra), whatever libsndfile cannot read
and FFmpeg can (M4A, AAC, Opus, a video's audio track), mixed down to mono by FFmpeg.
The format is decided by the file's content, not its name: libsndfile is tried first
(except for the video containers of ``VIDEO_SUFFIXES``), then PyAV. Either way the
waveform is resampled to the rate asked for with soxr's high quality, as
:func:`librosa.resample` does.
"""

import os
from numbers import Integral

import numpy as np
import soundfile

from .._compat import Interval, validate_params
from .._files import raise_if_unreadable
from . import _spectral
from ._audio_formats import AUDIO_FORMATS, VIDEO_SUFFIXES

__all__ = ["AUDIO_FORMATS", "VIDEO_SUFFIXES", "audio_length", "read_audio"]

_AV_HINT = (
    "reading speech from a video file or from M4A, AAC or Opus needs PyAV: pip install "
    "'sklearn-headmotion[render]' (its wheel ships FFmpeg)"
)


def _check_audio_file(path):
    raise_if_unreadable(path, "audio file")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"Audio file not found: {os.fspath(path)!r}.")


def _is_video(path):
    return os.fspath(path).lower().endswith(VIDEO_SUFFIXES)


def _decode_with_av(path):
    """A video's (or other container's) audio track: mono float32 and its sample rate."""
    try:
        import av
    except ImportError as err:
        raise ImportError(f"{os.fspath(path)!r}: {_AV_HINT}.") from err
    try:
        container = av.open(os.fspath(path))
    except av.error.FFmpegError as err:
        raise ValueError(
            f"Cannot read {os.fspath(path)!r} as a video or audio file: {err}"
        ) from err
    with container:
        if not container.streams.audio:
            raise ValueError(f"{os.fspath(path)!r} has no audio track: no speech to read.")
        stream = container.streams.audio[0]
        rate = stream.codec_context.sample_rate
        resampler = av.AudioResampler(format="flt", layout="mono", rate=rate)
        chunks = []
        try:
            for frame in container.decode(stream):
                chunks += [r.to_ndarray().ravel() for r in resampler.resample(frame)]
            chunks += [r.to_ndarray().ravel() for r in resampler.resample(None)]
        except av.error.FFmpegError as err:
            raise ValueError(f"{os.fspath(path)!r}: the audio is corrupt ({err}).") from err
    if not chunks or not sum(map(len, chunks)):
        raise ValueError(f"{os.fspath(path)!r}: the audio track has no decodable sample.")
    return np.concatenate(chunks).astype(np.float32, copy=False), int(rate)


def _decode_beyond_libsndfile(path, libsndfile_error):
    """A file libsndfile refused (M4A, AAC, Opus, or not audio at all), through PyAV."""
    try:
        import av  # noqa: F401
    except ImportError:
        raise ValueError(
            f"Cannot read audio file {os.fspath(path)!r}: {libsndfile_error}. Without PyAV "
            f"speech files may be WAV, FLAC, OGG or MP3; {_AV_HINT}."
        ) from libsndfile_error
    try:
        return _decode_with_av(path)
    except ValueError as err:
        raise ValueError(
            f"Cannot read audio file {os.fspath(path)!r}: neither libsndfile "
            f"({libsndfile_error}) nor FFmpeg ({err}) decodes it. Speech files may be "
            f"{AUDIO_FORMATS}."
        ) from err


@validate_params(
    {"path": [str, os.PathLike], "sr": [Interval(Integral, 1, None, closed="left")]},
    prefer_skip_nested_validation=True,
)
def read_audio(path, sr):
    """Read an audio file as a mono float waveform at ``sr``.

    Multi-channel files are averaged to mono, as :func:`librosa.load` does (a video's
    audio track is mixed down by FFmpeg); integer PCM is scaled to [-1, 1) by soundfile;
    a file at another rate is resampled as :func:`librosa.resample` does by default
    (soxr's high quality).

    Parameters
    ----------
    path : str or path-like
        WAV, FLAC, OGG, MP3 or any other format soundfile reads; with PyAV, any
        file FFmpeg decodes (M4A, AAC, Opus, a video's audio track), whatever its
        name.
    sr : int
        Target sampling rate.

    Returns
    -------
    ndarray of shape (n_samples,) and dtype float32
        The waveform.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> import soundfile
    >>> from sklearn_headmotion.features import read_audio
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = Path(folder.name) / "speech.wav"
    >>> soundfile.write(path, np.zeros(8000, dtype=np.float32), 8000)  # 1 s at 8 kHz
    >>> wave = read_audio(path, sr=16000)  # resampled
    >>> wave.shape, wave.dtype
    ((16000,), dtype('float32'))
    >>> folder.cleanup()
    """
    _check_audio_file(path)
    if _is_video(path):
        y, file_sr = _decode_with_av(path)
    else:
        try:
            data, file_sr = soundfile.read(path, dtype="float32", always_2d=True)
        except (RuntimeError, soundfile.LibsndfileError) as err:
            y, file_sr = _decode_beyond_libsndfile(path, err)
        else:
            # A mono file's one column is the waveform (no averaged copy of a long
            # recording).
            y = data[:, 0] if data.shape[1] == 1 else data.mean(axis=1)
    if file_sr != sr:
        y = _spectral.resample(y, file_sr, sr)
    return y


def audio_length(path, sr):
    """Number of samples :func:`read_audio` returns for ``path``, from the header alone.

    Parameters
    ----------
    path : str or path-like
        Audio file.
    sr : int
        Target sampling rate.

    Returns
    -------
    int
        The waveform's length at ``sr`` (librosa's resampling gives ``ceil(n * sr /
        file_sr)`` samples), without decoding the file.
    """
    _check_audio_file(path)
    if _is_video(path):  # no header to trust: the decoded length
        return len(read_audio(path, sr))
    try:
        info = soundfile.info(path)
    except (RuntimeError, soundfile.LibsndfileError):
        # Not a file libsndfile reads: PyAV decodes it (or says why not).
        return len(read_audio(path, sr))
    if info.samplerate == sr:
        return int(info.frames)
    return int(np.ceil(info.frames * sr / info.samplerate))
