"""The comparison's folds: speakers never cross, every utterance is scored once."""

import numpy as np
import pytest
from sklearn.utils import Bunch

from sklearn_headmotion.comparison import comparison_folds
from sklearn_headmotion.metrics import bootstrap_interval, sequence_mse
from sklearn_headmotion.metrics._bootstrap import resampling_indices


def _corpus(speakers):
    return Bunch(audio=[None] * len(speakers), speakers=np.array(speakers))


def _each_utterance_scored_once(folds, n):
    tested = np.concatenate([test for _, test in folds.folds])
    assert sorted(tested) == list(range(n))
    for train, test in folds.folds:
        assert not set(train) & set(test)


def test_one_speaker_gets_contiguous_folds():
    folds = comparison_folds(_corpus(["a"] * 12))
    assert len(folds.folds) == 5 and not folds.grouped and not folds.clustered
    _each_utterance_scored_once(folds, 12)
    for _, test in folds.folds:
        assert np.all(np.diff(test) == 1)  # neighbouring sentences stay together
    assert "contiguous" in folds.description


def test_three_or_more_speakers_are_grouped_and_resampled_as_clusters():
    speakers = [s for s in "abcdefg" for _ in range(3)]
    folds = comparison_folds(_corpus(speakers))
    assert folds.grouped and folds.clustered and len(folds.folds) == 5
    _each_utterance_scored_once(folds, len(speakers))
    s = np.array(speakers)
    for train, test in folds.folds:
        assert not set(s[train]) & set(s[test])  # no test speaker is trained on
    loso = comparison_folds(_corpus(speakers), folds="speakers")
    assert len(loso.folds) == 7
    assert all(len(set(s[test])) == 1 for _, test in loso.folds)


def test_small_corpora_cross_validate_and_too_few_is_named():
    three = comparison_folds(_corpus(["a"] * 3))
    assert len(three.folds) == 3  # the default 5 folds, at most one per utterance
    with pytest.raises(ValueError, match="2 utterance.*at least 3"):
        comparison_folds(_corpus(["a"] * 2))
    with pytest.raises(ValueError, match="5 folds need at least 5 speakers; the corpus has 3"):
        comparison_folds(_corpus(["a", "b", "c"] * 2), folds=5)
    with pytest.raises(ValueError, match="at least 3 speakers; the corpus has 1"):
        comparison_folds(_corpus(["a"] * 6), folds="speakers")


def test_the_split_keeps_the_papers_133_30():
    folds = comparison_folds(_corpus(["a"] * 163), evaluation="split")
    ((train, test),) = folds.folds
    assert len(train) == 133 and list(test) == list(range(133, 163))
    assert list(folds.scored) == list(range(133, 163))


def test_a_speaker_resample_holds_whole_speakers():
    groups = np.array(["a", "a", "a", "b", "c", "c"])
    for idx in resampling_indices(6, 30, 0, groups=groups):
        drawn = groups[idx]
        for speaker in set(drawn):
            # each draw of a speaker brings all of its utterances
            assert np.sum(drawn == speaker) % np.sum(groups == speaker) == 0


def test_intervals_over_speakers_are_wider_when_speakers_differ():
    rng = np.random.default_rng(0)
    groups = np.repeat(np.arange(6), 5)
    offset = rng.normal(scale=2.0, size=6)[groups]  # a speaker effect on the error
    truth = [rng.normal(size=(40, 3)) for _ in groups]
    pred = [t + rng.normal(scale=1 + abs(o), size=t.shape) for t, o in zip(truth, offset)]
    over_utterances = bootstrap_interval(sequence_mse, truth, pred, random_state=0)
    over_speakers = bootstrap_interval(sequence_mse, truth, pred, random_state=0, groups=groups)
    assert over_speakers.estimate == over_utterances.estimate
    width = over_speakers.high - over_speakers.low
    assert width > over_utterances.high - over_utterances.low
    with pytest.raises(ValueError, match="groups has shape"):
        bootstrap_interval(sequence_mse, truth, pred, groups=groups[:-1])


def test_saved_sequences_are_views_of_one_file(tmp_path):
    import pickle

    from sklearn_headmotion.comparison._saved import save_sequences

    rng = np.random.default_rng(0)
    parts = [rng.normal(size=(n, 3)) for n in (5, 0, 9, 2)]
    saved = save_sequences(tmp_path, "system.0", parts)
    assert len(saved) == 4 and [p.name for p in tmp_path.iterdir()] == ["system.0.npy"]
    for a, b in zip(saved, parts):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(saved[-1], parts[-1])
    with pytest.raises(IndexError):
        saved[4]
    again = pickle.loads(pickle.dumps(saved))  # a file name and offsets, not the data
    assert len(pickle.dumps(saved)) < 1000 and np.array_equal(again[2], parts[2])
