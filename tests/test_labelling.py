import numpy as np
import pytest

from sklearn_headmotion import HeadMotionLabeller, Resampler, make_talking_head_corpus
from sklearn_headmotion.labelling import merge_short_runs, runs

RATE = 100


def _still(n=400, seed=0):
    return np.random.default_rng(seed).normal(scale=0.05, size=(n, 3))


def _with_event(shape, axis_amplitudes, start=150, length=50, seed=0):
    y = _still(seed=seed)
    u = np.arange(length) / length
    y[start : start + length] += shape(u)[:, None] * np.asarray(axis_amplitudes)
    if shape is _step:
        y[start + length :] += np.asarray(axis_amplitudes)
    return y


def _v(u):
    return np.sin(np.pi * u) ** 2


def _s(u):
    return np.sin(2 * np.pi * u) * (1 - 0.35 * u) / 0.93


def _step(u):
    return 0.5 * (1 - np.cos(np.pi * u))


@pytest.fixture(scope="module")
def training():
    corpus = make_talking_head_corpus(n_utterances=10, duration=(8, 10), random_state=3)
    return Resampler(source_rate=corpus.frame_rate, target_rate=RATE).fit_transform(corpus.head)


@pytest.mark.parametrize(
    "shape, amplitudes, expected",
    [(_v, [8, 0, 0], "V"), (_s, [0, 8, 0], "S"), (_step, [0, 0, 9], "/")],
)
def test_graf4_rules_recognise_the_patterns(training, shape, amplitudes, expected):
    labeller = HeadMotionLabeller(scheme="graf4").fit(training)
    y = _with_event(shape, amplitudes)
    labels = labeller.transform([y])[0]
    names = labeller.classes_[labels]
    assert names[175] == expected
    assert names[20] == "P" and names[-20] == "P"


@pytest.mark.parametrize(
    "amplitudes, expected",
    [
        ([8, 0, 0], "UZ"),
        ([-8, 0, 0], "DZ"),
        ([0, 7, 2], "ZU"),
        ([7, 7, 0], "UU"),
        ([4, 4, 0], "PA"),
    ],
)
def test_fine6_rules_recognise_the_classes(training, amplitudes, expected):
    labeller = HeadMotionLabeller(scheme="fine6").fit(training)
    y = _with_event(_v, amplitudes) + labeller.neutral_pose_
    names = labeller.classes_[labeller.transform([y])[0]]
    assert names[175] == expected
    assert names[20] == "ZZ"
    off_neutral = _still() + labeller.neutral_pose_ + [5.0, 0, 0]
    assert labeller.classes_[labeller.transform([off_neutral])[0][20]] == "PA"


def test_rule_thresholds_are_learned_from_the_data(training):
    calm = HeadMotionLabeller().fit(training)
    lively = HeadMotionLabeller().fit([2 * y for y in training])
    assert lively.speed_thresholds_[1] == pytest.approx(2 * calm.speed_thresholds_[1])
    assert calm.speed_thresholds_[0] == pytest.approx(calm.speed_thresholds_[1] / 2)


@pytest.mark.parametrize("scheme", ["graf4", "fine6", "kmeans"])
def test_every_segment_is_long_enough_and_labelling_is_deterministic(training, scheme):
    labeller = HeadMotionLabeller(scheme=scheme, min_segment_frames=12, random_state=0)
    segments = labeller.fit(training).segments(training)
    for seg in segments:
        assert np.all(seg[:, 1] - seg[:, 0] >= 12)
        assert np.all(seg[1:, 0] == seg[:-1, 1])  # contiguous cover
    again = HeadMotionLabeller(scheme=scheme, min_segment_frames=12, random_state=0)
    for a, b in zip(labeller.transform(training), again.fit(training).transform(training)):
        np.testing.assert_array_equal(a, b)
    assert labeller.min_segment_frames_ == 12
    assert HeadMotionLabeller(frame_rate=25).fit(training).min_segment_frames_ == 7


@pytest.mark.parametrize("features", ["pose", "pose+delta"])
def test_kmeans_clusters_postures(training, features):
    labeller = HeadMotionLabeller(
        scheme="kmeans", n_clusters=8, kmeans_features=features, random_state=0
    ).fit(training)
    assert list(labeller.classes_) == [f"K{k}" for k in range(8)]
    assert np.all(np.diff(labeller.cluster_centers_[:, 0]) >= 0)  # ordered by pitch
    labels = np.concatenate(labeller.transform(training))
    frames = np.concatenate(training)
    # Labeled frames sit nearer their own center's pitch than the average frame does.
    own = np.abs(frames[:, 0] - labeller.cluster_centers_[labels, 0]).mean()
    assert own < np.abs(frames[:, 0] - frames[:, 0].mean()).mean()


def test_agreement_with_the_synthetic_patterns():
    corpus = make_talking_head_corpus(n_utterances=20, random_state=11)
    head = Resampler(source_rate=corpus.frame_rate, target_rate=RATE).fit_transform(corpus.head)
    for scheme, target in [("graf4", 0.7), ("fine6", 0.6)]:
        true = Resampler(
            source_rate=corpus.frame_rate, target_rate=RATE, kind="nearest"
        ).fit_transform(corpus.patterns[scheme].labels)
        pred = HeadMotionLabeller(scheme=scheme).fit(head).transform(head)
        assert np.mean(np.concatenate(true) == np.concatenate(pred)) > target


def test_runs_and_merging():
    labels = np.array([1, 1, 2, 1, 1, 1, 3, 3])
    assert runs(labels).tolist() == [[0, 2, 1], [2, 3, 2], [3, 6, 1], [6, 8, 3]]
    assert merge_short_runs(labels, 2).tolist() == [1, 1, 1, 1, 1, 1, 3, 3]
    assert merge_short_runs(np.array([0, 1, 2]), 5).tolist() == [1, 1, 1]


def test_bad_input(training):
    with pytest.raises(ValueError, match=r"X\[1\] has 5 frame\(s\); at least 10"):
        HeadMotionLabeller().fit([training[0], training[0][:5]])
    bad = [training[0].copy()]
    bad[0][7, 2] = np.nan
    with pytest.raises(ValueError, match=r"X\[0\] contains NaN at frame 7, column 2"):
        HeadMotionLabeller().fit(bad)
    with pytest.raises(ValueError, match=r"need \[pitch, yaw, roll\] per frame; X\[0\] has 2"):
        HeadMotionLabeller(scheme="fine6").fit([y[:, :2] for y in training])
    fitted = HeadMotionLabeller().fit(training)
    with pytest.raises(ValueError, match=r"X\[0\] has 2 features"):
        fitted.transform([training[0][:, :2]])
    with pytest.raises(ValueError, match="n_clusters=8 needs at least as many frames"):
        HeadMotionLabeller(scheme="kmeans", min_segment_frames=2).fit([np.zeros((5, 3))])
    # K-means postures are head poses too: three angles, not any columns.
    with pytest.raises(ValueError, match=r"kmeans postures need \[pitch, yaw, roll\]"):
        HeadMotionLabeller(scheme="kmeans", n_clusters=2, random_state=0).fit(
            [y[:, :2] for y in training]
        )
