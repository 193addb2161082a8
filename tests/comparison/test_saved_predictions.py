"""What the comparison's tasks are sent refers to files: names and bounds, not frames."""

import gc
import pickle
import subprocess
import sys

import numpy as np
import pytest

from sklearn_headmotion.comparison._data import comparison_data, scoring_inputs
from sklearn_headmotion.comparison._saved import save_sequences
from sklearn_headmotion.datasets import load_corpus


def _sent_size(sequences):
    return len(pickle.dumps(sequences, protocol=pickle.HIGHEST_PROTOCOL))


def test_the_features_motion_and_truth_travel_as_references(corpus_dir, tmp_path):
    corpus = load_corpus(corpus_dir, lazy=True)
    data = comparison_data(
        corpus,
        evaluation="split",
        folds=None,
        builtin=False,
        cache=tmp_path,
        n_jobs=1,
        random_state=0,
    )
    scoring = scoring_inputs(corpus, data, evaluation="split", n_resamples=10, random_state=0)
    for sent in (data.X, data.y, scoring.y):
        frames = sum(np.asarray(x).nbytes for x in sent)
        # A file's name and two numbers per utterance, whatever their length.
        assert _sent_size(sent) < 1000 + 100 * len(sent) < frames / 10
        again = pickle.loads(pickle.dumps(sent))
        assert all(np.array_equal(a, b) for a, b in zip(again, sent))


def test_saved_predictions_are_read_in_another_process_from_the_file(tmp_path):
    rng = np.random.default_rng(0)
    sequences = [rng.normal(size=(n, 3)) for n in (40, 7, 120)]
    saved = save_sequences(tmp_path, "mlp-paper.0", sequences)
    assert _sent_size(saved) < 1000 < sum(s.nbytes for s in sequences)
    assert all(np.array_equal(a, b) for a, b in zip(saved, sequences))
    script = (
        "import pickle, sys; import numpy as np; "
        "saved = pickle.loads(sys.stdin.buffer.read()); "
        "print(np.asarray(saved[2]).sum(), len(saved))"
    )
    run = subprocess.run(
        [sys.executable, "-c", script],
        input=pickle.dumps(saved),
        capture_output=True,
        check=True,
    )
    total, count = run.stdout.decode().split()
    np.testing.assert_allclose(float(total), sequences[2].sum(), rtol=1e-12)
    assert int(count) == 3


def _predictions_folders(cache):
    return sorted(p.name for p in cache.glob("headmotion-predictions-*"))


def test_predictions_are_read_one_file_at_a_time_into_a_pack(corpus_dir, tmp_path):
    from sklearn_headmotion.comparison import read_predictions

    truth = load_corpus(corpus_dir)
    copy = tmp_path / "copy"
    copy.mkdir()
    for path in corpus_dir.glob("*.csv"):  # another system that predicts the truth
        (copy / path.name).write_bytes(path.read_bytes())
    cache = tmp_path / "cache"
    motion = read_predictions(copy, truth, cache=cache, name="copy")
    assert len(motion) == len(truth.head)
    assert all(np.allclose(m, h) for m, h in zip(motion, truth.head))
    (folder,) = _predictions_folders(cache)
    assert (cache / folder / "motion.npy").is_file()
    assert _sent_size(motion) < 1000 + 100 * len(motion)
    del motion
    gc.collect()
    assert _predictions_folders(cache) == []  # removed with its last reader


def test_a_missing_prediction_leaves_no_pack_behind(corpus_dir, tmp_path):
    from sklearn_headmotion.comparison import read_predictions

    truth = load_corpus(corpus_dir)
    partial = tmp_path / "partial"
    partial.mkdir()
    for path in sorted(corpus_dir.glob("*.csv"))[:3]:
        (partial / path.name).write_bytes(path.read_bytes())
    with pytest.raises(ValueError, match="missing|no prediction"):
        read_predictions(partial, truth, cache=tmp_path / "cache")
    assert _predictions_folders(tmp_path / "cache") == []
