import numpy as np
import pytest

from sklearn_headmotion._sequences import (
    align_lengths,
    check_label_sequences,
    check_sequences,
    concat_sequences,
    is_sequence_collection,
    split_sequences,
)


def test_list_object_array_and_3d_array_are_accepted():
    seqs = [np.zeros((4, 2)), np.ones((3, 2))]
    objects = np.empty(2, dtype=object)
    objects[:] = seqs
    for X in (seqs, tuple(seqs), objects):
        out = check_sequences(X)
        assert [s.shape for s in out] == [(4, 2), (3, 2)]
    out = check_sequences(np.zeros((5, 7, 3)))
    assert len(out) == 5 and out[0].shape == (7, 3)


def test_integer_sequences_become_float():
    out = check_sequences([np.arange(6).reshape(3, 2)])
    assert out[0].dtype == np.float64


@pytest.mark.parametrize(
    "X, error, fragment",
    [
        ([], ValueError, "empty collection"),
        ([np.zeros((3, 2)), np.zeros(4)], ValueError, "X[1] has 1 dimension"),
        ([np.zeros((3, 2)), np.zeros((2, 2, 2))], ValueError, "X[1] has 3 dimension"),
        ([np.zeros((3, 2)), np.zeros((3, 4))], ValueError, "X[1] has 4 features but X[0] has 2"),
        (
            [np.zeros((3, 2)), np.array([[0.0, np.nan]])],
            ValueError,
            "X[1] contains NaN at frame 0",
        ),
        ([np.zeros((3, 2)), np.array([[np.inf, 0.0]])], ValueError, "X[1] contains an infinite"),
        ([np.zeros((3, 2)), np.zeros((0, 2))], ValueError, "X[1] has 0 frame(s)"),
        ([np.zeros((3, 0))], ValueError, "X[0] has 0 features"),
        ([np.zeros((3, 2)), np.array([["a", "b"]])], TypeError, "X[1] has dtype"),
        ([np.zeros((3, 2)), [[1.0, "x"]]], TypeError, "X[1]"),
        ([np.zeros((3, 2)), "abc"], TypeError, "X[1] is a str"),
        ([np.zeros((2, 2), dtype=complex)], TypeError, "X[0] has dtype complex"),
        ("abc", TypeError, "must be a list of arrays"),
        (3.0, TypeError, "must be a list of arrays"),
        (np.zeros((4, 2)), ValueError, "For a single utterance pass [X]"),
    ],
)
def test_bad_collections_raise_naming_the_utterance(X, error, fragment):
    with pytest.raises(error) as info:
        check_sequences(X)
    assert fragment in str(info.value)


def test_min_frames_and_expected_features():
    with pytest.raises(ValueError, match=r"X\[0\] has 3 frame\(s\); at least 5"):
        check_sequences([np.zeros((3, 2))], min_frames=5)
    with pytest.raises(ValueError, match=r"X\[0\] has 2 features but the model has 3"):
        check_sequences([np.zeros((3, 2))], n_features=3)


def test_input_name_is_used():
    with pytest.raises(ValueError, match=r"y\[0\] contains NaN"):
        check_sequences([np.array([[np.nan]])], input_name="y")


def test_is_sequence_collection():
    assert is_sequence_collection([np.zeros((3, 2))])
    assert is_sequence_collection(np.zeros((2, 3, 4)))
    assert not is_sequence_collection(np.zeros((3, 2)))
    assert not is_sequence_collection([[1.0, 2.0], [3.0, 4.0]])


def test_label_sequences():
    out = check_label_sequences([np.array([0.0, 1.0]), [2, 2, 2]])
    assert all(o.dtype == np.int64 for o in out)
    with pytest.raises(ValueError, match=r"labels\[0\] holds non-integer"):
        check_label_sequences([np.array([0.5, 1.0])])
    with pytest.raises(ValueError, match=r"labels\[1\] has 1 frames but the matching"):
        check_label_sequences([[0, 0], [1]], lengths=[2, 6])
    with pytest.raises(ValueError, match="2 sequences but 3 were expected"):
        check_label_sequences([[0, 0], [1]], lengths=[2, 1, 1])


def test_concat_split_round_trip():
    seqs = [np.arange(8.0).reshape(4, 2), np.ones((1, 2)), np.zeros((3, 2))]
    frames, lengths = concat_sequences(seqs)
    assert frames.shape == (8, 2) and lengths.tolist() == [4, 1, 3]
    for a, b in zip(split_sequences(frames, lengths), seqs):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="add up to 7 frames but 8"):
        split_sequences(frames, [4, 3])


def test_align_lengths_trims_small_and_rejects_large_mismatch():
    X = [np.zeros((10, 2)), np.zeros((5, 2))]
    y = [np.zeros((12, 3)), np.zeros((5, 3))]
    Xa, ya = align_lengths(X, y)
    assert [len(x) for x in Xa] == [10, 5] and [len(v) for v in ya] == [10, 5]
    with pytest.raises(ValueError) as info:
        align_lengths(X, [np.zeros((13, 3)), np.zeros((5, 3))])
    message = str(info.value)
    assert "Utterance 0" in message and "10 frames" in message and "13" in message
    assert "Resampler" in message
    with pytest.raises(ValueError, match="X has 2 sequences but y has 1"):
        align_lengths(X, y[:1])
