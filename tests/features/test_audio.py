from pathlib import Path

import numpy as np
import pytest
import soundfile

from sklearn_headmotion import AudioFeatures, DeltaStacker
from sklearn_headmotion.features import n_feature_frames

DATA = Path(__file__).parents[1] / "data"
ARCTIC = [DATA / "arctic_a0007.wav", DATA / "arctic_a0009.wav"]
SR = 16000


def _tone(f0=150.0, seconds=1.0, sr=SR, amplitude=0.3):
    t = np.arange(int(seconds * sr)) / sr
    return amplitude * (np.sin(2 * np.pi * f0 * t) + 0.5 * np.sin(4 * np.pi * f0 * t))


@pytest.fixture(scope="module")
def arctic_features():
    model = AudioFeatures(sr=SR, include_voicing=True)
    return model, model.fit_transform([str(p) for p in ARCTIC])


def test_real_speech_features_are_finite_and_framed_as_documented(arctic_features):
    _, feats = arctic_features
    for path, f in zip(ARCTIC, feats):
        n_samples = soundfile.info(str(path)).frames
        assert f.shape == (n_feature_frames(n_samples, SR), 15)
        assert f.shape[0] == 1 + n_samples // 160
        assert np.all(np.isfinite(f))


def _assert_plausible_f0(feats, f0_method):
    for f in feats:
        # The most clearly voiced half of the frames (pYIN's probabilities run lower).
        voiced = f[:, -1] > np.median(f[:, -1])
        if f0_method == "yin":  # voiced iff aperiodicity < 0.3, i.e. voicing > 0.7
            assert 0.3 < np.mean(f[:, -1] > 0.7) < 0.7
        median_f0 = np.exp(np.median(f[voiced, -2]))
        assert 80 < median_f0 < 260  # adult speech


def test_real_speech_f0_by_yin_is_plausible():
    paths = [str(p) for p in ARCTIC]
    _assert_plausible_f0(AudioFeatures(include_voicing=True).fit_transform(paths), "yin")


def test_real_speech_f0_by_pyin_is_plausible_and_agrees_with_yin():
    # One test, so that pYIN's first call, which numba compiles, comes once per run.
    paths = [str(p) for p in ARCTIC]
    pyin = AudioFeatures(f0_method="pyin", include_voicing=True).fit_transform(paths)
    _assert_plausible_f0(pyin, "pyin")
    yin = AudioFeatures().fit_transform(paths)
    for a, b in zip(yin, pyin):  # the log F0: yin's last column, before pyin's voicing
        ratio = np.exp(np.median(a[:, -1]) - np.median(b[:, -2]))
        assert 0.9 < ratio < 1.1


def test_energy_is_higher_in_speech_than_in_the_leading_silence(arctic_features):
    _, feats = arctic_features
    for f in feats:
        leading = f[:15, 12]  # the first 150 ms of an ARCTIC prompt are silence
        assert np.median(f[:, 12]) > leading.mean() + 2.0
        assert f[:, 12].max() > leading.max() + 4.0


def test_feature_names_and_paper_dimensions():
    model = AudioFeatures()
    names = model.fit([np.zeros(16000)]).get_feature_names_out().tolist()
    assert names[0] == "mfcc1" and names[11] == "mfcc12" and names[12:] == ["log_energy", "log_f0"]
    stacked = DeltaStacker(order=2).fit_transform(model.transform([_tone()]))
    assert stacked[0].shape[1] == 42


def test_tone_f0_is_recovered_and_unvoiced_frames_are_interpolated():
    sr = SR
    tone = _tone(f0=200.0, seconds=0.5)
    silence = np.zeros(sr // 4)
    y = np.concatenate([silence, tone, silence, _tone(f0=100.0, seconds=0.5), silence])
    f = AudioFeatures(include_voicing=True).fit_transform([y])[0]
    f0 = np.exp(f[:, -2])
    t = np.arange(len(f)) / 100
    assert np.all(np.abs(f0[(t > 0.35) & (t < 0.65)] - 200) < 4)
    assert np.all(np.abs(f0[(t > 1.1) & (t < 1.4)] - 100) < 2)
    # Held flat before the first voiced frame; in between, between the two values.
    assert np.allclose(f0[t < 0.2], f0[(t > 0.3) & (t < 0.32)][0], rtol=0.02)
    gap = f0[(t > 0.8) & (t < 0.95)]
    assert np.all((gap > 98) & (gap < 202))
    assert f[(t > 0.8) & (t < 0.95), -1].max() == 0.0  # silence is never voiced


def test_silent_and_noise_waveforms_give_finite_features():
    rng = np.random.default_rng(0)
    silent, noise = np.zeros(SR), 0.1 * rng.standard_normal(SR)
    f_silent, f_noise = AudioFeatures(include_voicing=True).fit_transform([silent, noise])
    assert np.all(np.isfinite(f_silent)) and np.all(np.isfinite(f_noise))
    # No voiced frame: the documented constant log(sqrt(fmin * fmax)).
    np.testing.assert_allclose(f_silent[:, -2], np.log(np.sqrt(60.0 * 400.0)))
    assert np.all(f_silent[:, -1] == 0.0)


def test_smoothing_averages_cepstral_trajectories():
    rng = np.random.default_rng(1)
    y = [0.1 * rng.standard_normal(SR)]
    raw = AudioFeatures(smoothing=0).fit_transform(y)[0]
    smooth = AudioFeatures(smoothing=5).fit_transform(y)[0]
    assert np.std(np.diff(smooth[:, :12], axis=0)) < 0.5 * np.std(np.diff(raw[:, :12], axis=0))
    np.testing.assert_allclose(smooth[:, 12:], raw[:, 12:])  # energy and F0 untouched
    np.testing.assert_allclose(smooth[10, :12], raw[8:13, :12].mean(axis=0))


def test_files_are_resampled_mixed_to_mono_and_int_pcm_scaled(tmp_path):
    y = _tone(f0=150.0, seconds=1.0, sr=22050).astype(np.float32)
    stereo = np.column_stack([y, y])
    path = tmp_path / "stereo_22k.flac"
    soundfile.write(path, stereo, 22050)
    f = AudioFeatures().fit_transform([path])[0]
    assert f.shape[0] == n_feature_frames(SR, SR)  # 1 s at 16 kHz
    assert abs(np.exp(np.median(f[:, -1])) - 150) < 3
    tone = _tone()
    pcm = np.round(tone * 32767).astype(np.int16)
    from_float, from_pcm = AudioFeatures().fit_transform([tone, pcm])
    np.testing.assert_allclose(from_float, from_pcm, atol=1e-2)


def test_parallel_matches_serial():
    X = [_tone(f0) for f0 in (110, 150, 220)]
    serial = AudioFeatures().fit_transform(X)
    parallel = AudioFeatures(n_jobs=2).fit_transform(X)
    for a, b in zip(serial, parallel):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    "X, error, fragment",
    [
        ([_tone(), np.zeros(0)], ValueError, "X[1] has 0 samples"),
        ([_tone(), np.zeros(100)], ValueError, "X[1] has 100 samples; at least one analysis"),
        ([_tone(), np.array([0.0, np.nan] * 400)], ValueError, "X[1] contains NaN or infinite"),
        ([_tone(), np.full(800, np.inf)], ValueError, "X[1] contains NaN or infinite"),
        ([np.zeros((2, 800))], ValueError, "X[0] has shape (2, 800); expected a 1-D mono"),
        ([np.array(["a"] * 800)], TypeError, "X[0] has dtype <U1"),
        ([b"RIFF...."], TypeError, "X[0] is bytes"),
        ([_tone(), "/no/such/file.wav"], FileNotFoundError, "/no/such/file.wav"),
        (_tone(), ValueError, "pass [X]"),
        (list(_tone()[:50]), ValueError, "pass [X]"),
        ([], ValueError, "empty collection"),
        ("speech.wav", TypeError, "pass [X]"),
        (3, TypeError, "list of waveforms"),
    ],
)
def test_bad_input_names_the_utterance(X, error, fragment):
    with pytest.raises(error) as info:
        AudioFeatures().transform(X)
    assert fragment in str(info.value)


def test_unreadable_file(tmp_path):
    bad = tmp_path / "broken.wav"
    bad.write_bytes(b"this is not audio")
    with pytest.raises(ValueError, match=r"Cannot read audio file .*broken.wav"):
        AudioFeatures().transform([bad])


@pytest.mark.parametrize(
    "params, fragment",
    [
        ({"sr": 22050}, "sr / frame_rate must be a whole number"),
        ({"fmin": 300.0, "fmax": 200.0}, "fmin=300.0 must be below fmax"),
        ({"fmax": 9000.0}, "Nyquist"),
        ({"smoothing": 4}, "must be odd"),
        ({"window": 0.005}, "shorter than the hop"),
        ({"f0_method": "crepe"}, "f0_method"),
        ({"n_mfcc": 50, "n_mels": 40}, "needs at least n_mfcc"),
    ],
)
def test_bad_parameters(params, fragment):
    with pytest.raises(ValueError, match=fragment):
        AudioFeatures(**params).fit([np.zeros(16000)])


@pytest.mark.parametrize("n_mfcc, n_mels", [(12, 40), (20, 21), (1, 8)])
def test_feature_count_matches_transform(n_mfcc, n_mels):
    rng = np.random.default_rng(0)
    model = AudioFeatures(n_mfcc=n_mfcc, n_mels=n_mels)
    out = model.fit_transform([0.1 * rng.standard_normal(8000)])[0]
    assert out.shape[1] == model.n_features_out_ == len(model.get_feature_names_out())


def test_boolean_and_integer_range_float_waveforms_are_refused():
    with pytest.raises(TypeError, match=r"X\[0\] is a boolean array"):
        AudioFeatures().fit_transform([np.zeros(16000, dtype=bool)])
    loud = np.random.default_rng(0).normal(scale=3000.0, size=16000)
    with pytest.raises(ValueError, match=r"X\[0\] is a float waveform .* Divide by 32768"):
        AudioFeatures().fit_transform([loud])


def test_a_clip_shorter_than_the_fft_gives_features_without_warnings():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = AudioFeatures().fit_transform([0.1 * np.random.default_rng(0).normal(size=400)])
    assert out[0].shape == (3, 14) and np.all(np.isfinite(out[0]))


def test_features_do_not_depend_on_the_blocks_of_a_long_recording(monkeypatch):
    from sklearn_headmotion.features import _audio

    rng = np.random.default_rng(0)
    t = np.arange(15 * 16000) / 16000  # 1501 frames: two default blocks
    y = 0.3 * np.sin(2 * np.pi * 140 * t) * (rng.random(len(t)) < 0.999) + 0.01 * rng.normal(
        size=len(t)
    )
    whole = AudioFeatures(include_voicing=True).fit_transform([y])[0]
    monkeypatch.setattr(_audio, "_F0_BLOCK_FRAMES", 37)
    blocks = AudioFeatures(include_voicing=True).fit_transform([y])[0]
    assert whole.shape == blocks.shape == (1501, 15)
    np.testing.assert_allclose(blocks, whole, rtol=1e-5, atol=1e-4)
