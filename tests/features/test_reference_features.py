"""Today's features against those stored before the F0 tracker was made faster, and the
fast tracker's parts against their direct definitions."""

from pathlib import Path

import hypothesis.strategies as st
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis.extra.numpy import arrays

from sklearn_headmotion import AudioFeatures
from sklearn_headmotion.features import read_audio
from sklearn_headmotion.features._audio import (
    _difference_function,
    _first_trough,
    _first_trough_in_full,
)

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


@settings(max_examples=200, deadline=None)
@given(
    values=arrays(
        np.float64,
        st.tuples(st.integers(1, 6), st.integers(3, 12)),
        # Few distinct values: plateaus, ties and runs below the threshold are common.
        elements=st.sampled_from([0.0, 0.05, 0.08, 0.1, 0.3, 0.5, 1.0]),
    )
)
def test_the_descent_finds_the_first_trough_as_a_full_search_does(values):
    expected = [_first_trough_in_full(row, 0.1) for row in values]
    np.testing.assert_array_equal(_first_trough(values.copy(), 0.1), expected)


def test_the_difference_function_is_the_direct_sum():
    rng = np.random.default_rng(0)
    segment = rng.standard_normal(700).astype(np.float32)
    frame_length, hop, max_period = 200, 50, 90
    diff = _difference_function(segment, frame_length, hop, max_period)
    for t in range(len(diff)):
        x = segment[t * hop : t * hop + frame_length].astype(np.float64)
        direct = [np.sum((x[: frame_length - k] - x[k:]) ** 2) for k in range(1, max_period + 1)]
        np.testing.assert_allclose(diff[t], direct, rtol=1e-4, atol=1e-3)
