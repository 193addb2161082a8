"""Today's features against those stored before the F0 tracker was made faster."""

from pathlib import Path

import numpy as np
import pytest

from sklearn_headmotion import AudioFeatures
from sklearn_headmotion.features import read_audio

DATA = Path(__file__).resolve().parent.parent / "data"
REFERENCE = np.load(DATA / "audio_features_reference.npz")


@pytest.mark.parametrize("stem", sorted(REFERENCE.files))
def test_features_equal_the_stored_reference(stem):
    reference = REFERENCE[stem]
    audio = read_audio(DATA / f"{stem}.wav", 16000)
    features = AudioFeatures(sr=16000, include_voicing=True).fit_transform([audio])[0]
    assert features.shape == reference.shape
    spread = reference.std(axis=0)
    # MFCC (12) and log energy: within 1e-3 of each column's spread.
    error = np.abs(features[:, :13] - reference[:, :13]).max(axis=0)
    assert np.all(error <= 1e-3 * spread[:13]), error / spread[:13]
    # Log F0: within 0.02 on at least 98% of the frames.
    close = np.abs(features[:, 13] - reference[:, 13]) <= 0.02
    assert close.mean() >= 0.98, close.mean()
    # The voicing probability: within 0.02 on at least 98% of the frames.
    assert np.mean(np.abs(features[:, 14] - reference[:, 14]) <= 0.02) >= 0.98
