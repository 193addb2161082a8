"""Shared by the benchmarks: the real development clips and the statistics of motion.

The clips are in ``../shared/data/real_dev/`` beside the project (not shipped with it);
:func:`load_real_clips` returns None when they are not there.
"""

from pathlib import Path

import numpy as np
from scipy.ndimage import gaussian_filter1d
from sklearn.utils import Bunch

from sklearn_headmotion import Resampler, head_speed, load_corpus, make_features, speech_motion_lag
from sklearn_headmotion.models._loudness import PAPER_ENERGY_COLUMN

REAL_DEV = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "real_dev"
FRAME_RATE = 100


def load_real_clips(n_jobs=2, max_clips=None):
    """The 20 real clips (or the first ``max_clips``): features, head angles, speakers.

    Angles are centred per clip (their offsets are not calibrated); the clips' 25 or
    30 frames/s are resampled to 100.

    Returns
    -------
    Bunch or None
        ``audio``, ``sr``, ``X`` (make_features output), ``head``, ``speakers``,
        ``energy`` (log energy per frame); None without the folder.
    """
    if not REAL_DEV.is_dir():
        return None
    audio, head, speakers, sr = [], [], [], None
    for folder in ("hdtf_clips", "cnn_anchor"):
        corpus = load_corpus(REAL_DEV / folder, frame_rate=25, center="utterance")
        audio += corpus.audio
        head += Resampler(source_rate=25, target_rate=FRAME_RATE).fit_transform(corpus.head)
        speakers += [f"{folder}/{s}" for s in corpus.speakers]
        sr = corpus.sr
    audio, head, speakers = audio[:max_clips], head[:max_clips], speakers[:max_clips]
    X = make_features(sr=sr, n_jobs=n_jobs).fit_transform(audio)
    energy = [x[:, PAPER_ENERGY_COLUMN] for x in X]
    return Bunch(audio=audio, sr=sr, X=X, head=head, speakers=np.array(speakers), energy=energy)


def motion_statistics(head, energy, frame_rate=FRAME_RATE):
    """What the synthetic corpus is calibrated to, measured on one set of utterances.

    Every utterance is centred on its own mean first.

    Returns
    -------
    dict
        ``amplitude <angle>`` (degrees, standard deviation per angle), ``median speed``
        and ``90th percentile speed`` (degrees/s, of the 100 ms-smoothed speed),
        ``posture drift`` (degrees: standard deviation of the motion smoothed by a 1 s
        Gaussian, the slow part), ``speed-energy lag`` (s, peak of
        :func:`~sklearn_headmotion.speech_motion_lag`) and ``speed-energy correlation``
        (its height).
    """
    centred = [h - h.mean(axis=0) for h in head]
    frames = np.concatenate(centred)
    speed = np.concatenate(head_speed(centred, frame_rate=frame_rate))
    slow = np.concatenate([gaussian_filter1d(h, frame_rate, axis=0) for h in centred])
    lag = speech_motion_lag(centred, energy, frame_rate=frame_rate)
    stats = {f"amplitude {a}": s for a, s in zip(("pitch", "yaw", "roll"), frames.std(axis=0))}
    stats.update(
        {
            "median speed": float(np.median(speed)),
            "90th percentile speed": float(np.percentile(speed, 90)),
            "posture drift": float(np.sqrt(np.mean(np.sum(slow**2, axis=1)))),
            "speed-energy lag": lag.peak_lag,
            "speed-energy correlation": float(np.nanmax(lag.correlation)),
        }
    )
    return stats
