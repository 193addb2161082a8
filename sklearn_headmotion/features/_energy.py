"""The speech's energy under motion frames: one definition for every part of the package.

Head motion and speech meet frame by frame: the truth-free figures correlate a head's
speed with the voice's loudness under each motion frame, the video extraction cuts
recordings at the silent frames, and the streams follow the loudness as it comes.
:func:`frame_energy_db` is the mean-square energy of the samples under each frame, in
dB; :func:`speech_energy` floors it :data:`ENERGY_RANGE_DB` below the loudest frame, so
that digital silence does not weigh more than the speech itself.
"""

from numbers import Integral, Real

import numpy as np

from .._compat import Interval, validate_params

__all__ = ["ENERGY_RANGE_DB", "frame_energy_db", "speech_energy"]

#: Both functions' parameters: a waveform and the frames to measure it under.
_FRAMES_OF_AUDIO = {
    "audio": ["array-like"],
    "sr": [Interval(Integral, 1, None, closed="left")],
    "frame_rate": [Interval(Real, 0, None, closed="neither")],
    "n_frames": [Interval(Integral, 0, None, closed="left")],
}


@validate_params(_FRAMES_OF_AUDIO, prefer_skip_nested_validation=True)
def frame_energy_db(audio, sr, frame_rate, n_frames):
    """Compute the energy (dB) of the audio under each motion or video frame.

    Parameters
    ----------
    audio : array-like of shape (n_samples,)
        Waveform, sample 0 at the first frame.
    sr : int
        Sample rate.
    frame_rate : float
        Frames per second of the motion or video.
    n_frames : int
        Number of frames.

    Returns
    -------
    energy : ndarray of shape (n_frames,)
        Mean-square energy in dB (floored at -120 dB); frames past the audio's end
        are at the floor.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion.features import frame_energy_db
    >>> frame_energy_db(np.full(1600, 0.1), sr=16000, frame_rate=10, n_frames=2)
    array([ -20., -120.])
    """
    audio = np.asarray(audio)
    edges = np.round(np.arange(n_frames + 1) * sr / frame_rate).astype(int)
    edges = np.minimum(edges, len(audio))
    power = np.add.reduceat(np.r_[audio.astype(float) ** 2, 0.0], edges[:-1])
    power = power / np.maximum(np.diff(edges), 1)
    return 10 * np.log10(np.maximum(power, 1e-12))


#: The loudness below which the speech's energy is floored, under its loudest frame (dB):
#: digital silence (-120 dB) would otherwise weigh more than the speech itself.
ENERGY_RANGE_DB = 60.0


@validate_params(_FRAMES_OF_AUDIO, prefer_skip_nested_validation=True)
def speech_energy(audio, sr, frame_rate, n_frames):
    """The log energy (dB) of a waveform under each of ``n_frames`` motion frames.

    Parameters
    ----------
    audio : ndarray of shape (n_samples,)
        The speech, sample 0 at the first frame.
    sr : int
        Its sample rate.
    frame_rate : float
        Frames per second of the motion.
    n_frames : int
        Frames of the motion.

    Returns
    -------
    ndarray of shape (n_frames,)
        Mean-square energy in dB, floored :data:`ENERGY_RANGE_DB` below its loudest
        frame.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion.features import speech_energy
    >>> sr = 16000
    >>> wave = np.concatenate([np.zeros(sr), 0.1 * np.ones(sr)]).astype(np.float32)
    >>> energy = speech_energy(wave, sr, frame_rate=25, n_frames=50)
    >>> energy.shape, bool(energy[40] > energy[10])  # silence, then a louder second
    ((50,), True)
    """
    db = frame_energy_db(np.asarray(audio, dtype=np.float64), sr, frame_rate, n_frames)
    return np.maximum(db, db.max() - ENERGY_RANGE_DB) if len(db) else db
