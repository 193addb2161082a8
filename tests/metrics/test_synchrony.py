import warnings

import numpy as np
import pytest
from sklearn.cross_decomposition import CCA
from sklearn.exceptions import UndefinedMetricWarning

from sklearn_headmotion import (
    RandomHeadRegressor,
    angle_correlation,
    canonical_correlation,
    cca_chance_level,
    global_canonical_correlation,
    make_talking_head_corpus,
    synchrony_above_chance,
)
from tests.shared_data import REAL_DEV, needs_real_dev


@pytest.fixture(scope="module")
def corpora():
    return [
        make_talking_head_corpus(n_utterances=30, duration=(6, 9), random_state=10 + seed)
        for seed in range(4)
    ]


def test_unrelated_motion_scores_zero_whatever_its_smoothness(corpora):
    scores = {"smooth": [], "uniform": [], "reversed": []}
    for corpus in corpora:
        y = corpus.head
        for strategy in ("smooth", "uniform"):
            for seed in range(3):
                model = RandomHeadRegressor(strategy=strategy, random_state=seed).fit(y, y)
                pred = model.predict([h + seed for h in y])
                scores[strategy].append(synchrony_above_chance(y, pred))
        scores["reversed"].append(synchrony_above_chance(y, [h[::-1] for h in y]))
    for name, values in scores.items():
        assert abs(np.mean(values)) <= 0.03, (name, np.mean(values))
    # Raw CCA of the same smooth random motion is far from zero: the bias removed.
    y = corpora[0].head
    smooth = RandomHeadRegressor(random_state=0).fit(y, y).predict(y)
    assert canonical_correlation(y, smooth) > 0.3


def test_speech_driven_component_scores_clearly_above_zero(corpora):
    values = [synchrony_above_chance(c.head, c.head_from_speech) for c in corpora]
    assert min(values) > 0.15  # unrelated motion: within +-0.03


def test_constant_prediction_is_zero_with_a_warning():
    rng = np.random.default_rng(0)
    y = [rng.normal(size=(100, 3)) for _ in range(3)]
    with pytest.warns(UndefinedMetricWarning, match="utterances 0, 1, 2"):
        per_utt = synchrony_above_chance(y, [np.ones_like(h) for h in y], average=False)
    np.testing.assert_array_equal(per_utt, 0.0)


def test_bad_shifts_and_lengths_are_named():
    y = [np.random.default_rng(0).normal(size=(50, 3))]
    with pytest.raises(ValueError, match="strictly between 0 and 1"):
        synchrony_above_chance(y, y, lags=[0.0, 0.5])
    with pytest.raises(ValueError, match=r"Utterance 0: y_true\[0\] has 50 frames"):
        synchrony_above_chance(y, [y[0][:40]])


def test_per_utterance_cca_agrees_with_sklearn_cca():
    rng = np.random.default_rng(1)
    y_true, y_pred = [], []
    for _ in range(5):
        a = rng.normal(size=(400, 3))
        b = a @ rng.normal(size=(3, 3)) + rng.normal(scale=2.0, size=(400, 3))
        y_true.append(a)
        y_pred.append(b)
    ours = canonical_correlation(y_true, y_pred, average=False)
    for a, b, value in zip(y_true, y_pred, ours):
        u, v = CCA(n_components=1, max_iter=2000, tol=1e-10).fit(a, b).transform(a, b)
        assert value == pytest.approx(np.corrcoef(u[:, 0], v[:, 0])[0, 1], abs=1e-3)


def test_chance_level_and_global_cca():
    rng = np.random.default_rng(2)
    y = [np.cumsum(rng.normal(size=(300, 3)), axis=0) for _ in range(8)]
    chance = cca_chance_level(y)
    assert 0.2 < chance < 0.95
    assert cca_chance_level(y, average=False).shape == (8,)
    with pytest.raises(ValueError, match="at least two utterances"):
        cca_chance_level(y[:1])
    # Pooled over utterances, an unrelated utterance's motion is much less correlated.
    shifted = y[1:] + y[:1]
    assert global_canonical_correlation(y, shifted) < chance
    assert global_canonical_correlation(y, y) == pytest.approx(1.0)
    with pytest.warns(UndefinedMetricWarning):
        assert global_canonical_correlation(y, [np.zeros_like(h) for h in y]) == 0.0


def test_angle_correlation_per_angle():
    t = np.linspace(0, 10, 200)
    y = [np.column_stack([np.sin(t), np.cos(t), t])]
    pred = [np.column_stack([np.sin(t), -np.cos(t), np.ones_like(t)])]
    with pytest.warns(UndefinedMetricWarning):
        values = angle_correlation(y, pred)
    np.testing.assert_allclose(values, [1.0, -1.0, 0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert angle_correlation(y, y, multioutput="uniform_average") == pytest.approx(1.0)


@needs_real_dev
def test_unrelated_motion_scores_zero_on_real_recordings():
    from sklearn_headmotion import load_corpus

    y = []
    for folder in ("hdtf_clips", "cnn_anchor"):
        y += load_corpus(REAL_DEV / folder, frame_rate=25, center="utterance").head
    smooth = [
        synchrony_above_chance(
            y, RandomHeadRegressor(random_state=seed).fit(y, y).predict([h + seed for h in y])
        )
        for seed in range(5)
    ]
    assert abs(np.mean(smooth)) <= 0.03
    assert abs(synchrony_above_chance(y, [h[::-1] for h in y])) <= 0.03
    assert synchrony_above_chance(y, y) > 0.15
