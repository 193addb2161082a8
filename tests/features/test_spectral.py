"""The front end's own spectral analysis against librosa's, which it replaces."""

import numpy as np
import pytest

from sklearn_headmotion.features import _spectral
from sklearn_headmotion.features._audio_files import read_audio
from tests.shared_data import REAL_DEV, needs_real_dev

librosa = pytest.importorskip("librosa")


def assert_librosas(ours, expected):
    """Equal to librosa's up to float32 rounding (another summation order, FFT or BLAS)."""
    assert ours.shape == expected.shape and ours.dtype == expected.dtype
    scale = float(np.max(np.abs(expected)))
    np.testing.assert_allclose(ours, expected, rtol=1e-5, atol=1e-6 * scale)


@pytest.fixture(scope="module")
def noise():
    return np.random.default_rng(0).standard_normal(16000).astype(np.float32)


@pytest.mark.parametrize(("sr", "n_fft", "n_mels"), [(16000, 512, 40), (22050, 2048, 128)])
def test_mel_filterbank_is_librosas(sr, n_fft, n_mels):
    expected = librosa.filters.mel(sr=sr, n_fft=n_fft, n_mels=n_mels)
    assert_librosas(_spectral.mel_filterbank(sr, n_fft, n_mels), expected)


@pytest.mark.parametrize("center", [False, True])
def test_power_spectrogram_is_librosas(noise, center):
    stft = librosa.stft(noise, n_fft=512, hop_length=160, win_length=400, center=center)
    ours = _spectral.power_spectrogram(
        noise, n_fft=512, hop_length=160, win_length=400, center=center
    )
    assert_librosas(ours, stft.real**2 + stft.imag**2)


def test_cepstra_and_frames_are_librosas(noise):
    log_mel = np.log(np.random.default_rng(1).random((40, 50)) + 1e-3)
    expected = librosa.feature.mfcc(S=log_mel, n_mfcc=13)
    assert_librosas(_spectral.mfcc_from_log_mel(log_mel, 13), expected)
    frames = librosa.util.frame(noise, frame_length=400, hop_length=160).T
    np.testing.assert_array_equal(_spectral.frame_signal(noise, 400, 160), frames)
    with pytest.raises(ValueError, match="10 samples cannot hold a frame of 400"):
        _spectral.frame_signal(noise[:10], 400, 160)


@pytest.mark.parametrize(("orig_sr", "target_sr"), [(16000, 22050), (44100, 16000)])
def test_resample_is_librosas(noise, orig_sr, target_sr):
    expected = librosa.resample(noise, orig_sr=orig_sr, target_sr=target_sr)
    ours = _spectral.resample(noise, orig_sr, target_sr)
    assert_librosas(ours, expected)


def test_peak_pick_follows_librosas_rule():
    x = np.random.default_rng(2).random(300)
    options = {"pre_max": 3, "post_max": 2, "pre_avg": 5, "post_avg": 4, "delta": 0.1, "wait": 4}
    expected = librosa.util.peak_pick(x, **options)
    np.testing.assert_array_equal(_spectral.peak_pick(x, **options), expected)
    assert len(_spectral.peak_pick(np.zeros(0), **options)) == 0


def test_silence_has_no_onsets():
    assert len(_spectral.onset_times(np.zeros(16000, dtype=np.float32), 16000)) == 0


def _within_one_frame(ours, theirs, frame):
    """Every onset of each list has one of the other's within a frame."""
    if not len(ours) or not len(theirs):
        return len(ours) == len(theirs)
    distance = np.abs(np.subtract.outer(ours, theirs))
    return distance.min(axis=0).max() <= frame and distance.min(axis=1).max() <= frame


@needs_real_dev
def test_onsets_are_librosas_within_a_frame_on_the_real_clips():
    frame = 512 / 16000
    paths = sorted(REAL_DEV.glob("*/*.wav"))
    assert paths
    for path in paths:
        y = read_audio(path, 16000)
        for x in (y, y.astype(np.float64)):
            theirs = librosa.onset.onset_detect(y=x, sr=16000, units="time", backtrack=False)
            ours = _spectral.onset_times(x, 16000)
            assert _within_one_frame(ours, theirs, frame + 1e-9), path.name
