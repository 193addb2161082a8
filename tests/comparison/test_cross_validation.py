"""A comparison on a corpus of one's own: cross-validated, others' predictions scored."""

import json
import warnings

import numpy as np
import pytest

from sklearn_headmotion import make_talking_head_corpus
from sklearn_headmotion.cli import main
from sklearn_headmotion.comparison import (
    format_table,
    read_predictions,
    run_comparison,
    score_predictions,
    write_report,
)
from sklearn_headmotion.datasets import write_head_csv

REFERENCES = ["mean-pose", "random-smooth", "energy-timed"]


@pytest.fixture(scope="module")
def three_speakers():
    """Nine short utterances of three speakers."""
    corpus = make_talking_head_corpus(n_utterances=9, duration=(3.0, 4.0), random_state=5)
    corpus.speakers = np.array(["ann", "bob", "cy"] * 3)
    return corpus


def _row(result, system):
    return next(r for r in result.rows if r["system"] == system)


def test_every_utterance_is_predicted_once_by_models_that_never_saw_its_speaker(
    three_speakers,
):
    systems = [*REFERENCES, "natural", "builtin-natural", "builtin-natural-adapted"]
    result = run_comparison(three_speakers, systems=systems, n_resamples=50, verbose=0)
    s = result.settings
    assert s["evaluation"] == "cross-validation" and s["intervals_over"] == "speakers"
    assert sorted(result.test_ids) == sorted(map(str, three_speakers.utterance_ids))
    speaker_of = dict(zip(map(str, three_speakers.utterance_ids), three_speakers.speakers))
    assert len(s["folds"]) == 3  # the default 5 folds, at most one per speaker
    for fold in s["folds"]:
        train = {speaker_of[u] for u in fold["train"]}
        assert train and not train & {speaker_of[u] for u in fold["test"]}
    assert len(result.per_utterance) == 9 * len(systems)
    assert {r["fold"] for r in result.per_utterance} == {1, 2, 3}
    assert [e["speaker"] for e in result.per_speaker] == ["ann", "bob", "cy"]
    # The built-in model as shipped never changes; adapted, it moves towards the folds'.
    shipped, adapted = _row(result, "builtin-natural"), _row(result, "builtin-natural-adapted")
    assert shipped["label"] == "built-in natural (as shipped)"
    assert shipped["amplitude"] != adapted["amplitude"]
    # Nine utterances of three speakers: no claim beyond noise from so few.
    assert not s["beyond_noise_claimed"] and "not claimed" in format_table(result)


def test_the_truth_as_predictions_is_in_step_and_shifted_by_half_is_not(three_speakers):
    shifted = [np.roll(h, len(h) // 2, axis=0) for h in three_speakers.head]
    result = score_predictions(
        three_speakers, {"truth": three_speakers.head, "shifted": shifted}, n_resamples=100
    )
    assert [r["system"] for r in result.rows] == [*REFERENCES, "truth", "shifted"]
    truth, half = _row(result, "truth"), _row(result, "shifted")
    assert truth["mse_deg2"] == 0.0 and truth["amplitude"] == pytest.approx(1.0)
    assert truth["speed_synchrony"] > 0.4 > abs(half["speed_synchrony"])
    assert truth["differences"]["energy-timed"]["speed_synchrony"][1] > 0


def test_a_single_speaker_corpus_cross_validates_over_contiguous_blocks(small_corpus):
    result = run_comparison(small_corpus, systems=REFERENCES, n_resamples=20, verbose=0)
    s = result.settings
    assert s["intervals_over"] == "utterances" and len(s["folds"]) == 5
    assert [e["fold"] for e in result.per_fold] == [1, 2, 3, 4, 5]
    split = run_comparison(
        small_corpus, systems=REFERENCES, evaluation="split", n_resamples=20, verbose=0
    )
    assert split.settings["evaluation"] == "split" and split.settings["n_test"] == 2


def test_a_row_that_could_not_run_says_why_in_the_table(small_corpus):
    result = run_comparison(small_corpus, systems=REFERENCES, n_resamples=20, verbose=0)
    result.rows.append({"system": "x", "label": "x (true labels)", "omitted": "not run: why"})
    assert "| x (true labels) | not run: why |" in format_table(result)


def _predictions_folder(folder, corpus, frame_rate=50.0, shift=0):
    folder.mkdir()
    for uid, head in zip(corpus.utterance_ids, corpus.head):
        n = int(round((len(head) - 1) * frame_rate / corpus.frame_rate)) + 1 + shift
        t = np.arange(len(head)) / corpus.frame_rate
        resampled = np.column_stack(
            [np.interp(np.arange(n) / frame_rate, t, head[:, k]) for k in range(3)]
        )
        write_head_csv(folder / f"{uid}.csv", resampled, frame_rate)
    return folder


def test_read_predictions_at_another_rate_and_its_errors(tmp_path, small_corpus):
    folder = _predictions_folder(tmp_path / "p", small_corpus)
    motion = read_predictions(folder, small_corpus)
    assert [len(m) for m in motion] == [len(h) for h in small_corpus.head]
    np.testing.assert_allclose(motion[0], small_corpus.head[0], atol=0.5)
    (folder / "stray.csv").write_text(
        (folder / f"{small_corpus.utterance_ids[0]}.csv").read_text()
    )
    with pytest.warns(UserWarning, match="stray.csv"):
        read_predictions(folder, small_corpus)
    (folder / "stray.csv").unlink()
    first = folder / f"{small_corpus.utterance_ids[0]}.csv"
    lines = first.read_text().splitlines()
    cells = lines[2].split(",")
    lines[2] = ",".join([cells[0], "nan", *cells[2:]])  # data row 2
    first.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=f"{first.name}.*NaN"):
        read_predictions(folder, small_corpus)
    first.unlink()
    with pytest.raises(ValueError, match=f"no file for 1 of the 10 utterances: {first.stem}"):
        read_predictions(folder, small_corpus, name="mine")
    long = _predictions_folder(tmp_path / "long", small_corpus, shift=10)  # 0.2 s longer
    with pytest.raises(ValueError, match=r"lasts \d+\.\d+ s but the truth .* \d+\.\d+ s"):
        read_predictions(long, small_corpus)


def test_the_corpus_folder_itself_is_not_predictions(corpus_dir):
    from sklearn_headmotion import load_corpus

    corpus = load_corpus(corpus_dir)
    with pytest.raises(ValueError, match="the corpus's own folder"):
        read_predictions(corpus_dir, corpus)


@pytest.mark.extra("plot")
def test_headmotion_score_and_compare_take_predictions(tmp_path, corpus_dir, small_corpus, capsys):
    folder = _predictions_folder(tmp_path / "truth", small_corpus)
    out = tmp_path / "scores"
    argv = ["score", "--truth", str(corpus_dir), "--predictions", f"mine={folder}"]
    assert main([*argv, "--out", str(out), "--quiet"]) == 0
    document = json.loads((out / "results.json").read_text())
    assert [r["system"] for r in document["results"]][-1] == "mine"
    assert document["settings"]["evaluation"] == "cross-validation"
    assert len(document["settings"]["folds"]) == 5
    lines = (out / "utterances.csv").read_text().splitlines()
    assert lines[0].startswith("utterance,speaker,fold,system,speed_synchrony")
    assert len(lines) == 1 + 10 * 4
    assert (out / "speed_synchrony_per_speaker.png").stat().st_size > 0
    twice = [*argv, "--predictions", f"mine={folder}", "--out", str(tmp_path / "o2")]
    assert main(twice) == 1
    assert "the name 'mine' is given twice" in capsys.readouterr().err
    clash = ["score", "--truth", str(corpus_dir), "--predictions", f"energy-timed={folder}"]
    assert main([*clash, "--out", str(tmp_path / "o3"), "--quiet"]) == 1
    assert "names of compared systems" in capsys.readouterr().err
    assert main([*argv, "--split", "--folds", "3", "--out", str(tmp_path / "o4")]) == 1
    assert "--split and --folds" in capsys.readouterr().err


def test_write_report_of_a_cross_validated_run(tmp_path, three_speakers):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = run_comparison(three_speakers, systems=REFERENCES, n_resamples=20, verbose=0)
    write_report(result, tmp_path / "r")
    report = (tmp_path / "r" / "report.md").read_text()
    assert "cross-validation grouped by speaker" in report
    assert "resamples of the 3 scored speakers" in report and "none is claimed" in report
    assert "Speed synchrony per speaker" in report and "| cy |" in report


def test_the_predictions_live_in_files_that_go_with_the_result(small_corpus, tmp_path):
    import gc

    from sklearn_headmotion.comparison import run_comparison

    systems = ["mean-pose", "random-smooth", "energy-timed"]
    result = run_comparison(
        small_corpus, systems=systems, cache=tmp_path, n_resamples=20, verbose=0
    )
    [folder] = tmp_path.glob("headmotion-predictions-*")
    assert sorted(p.name for p in folder.iterdir())[0] == "energy-timed.0.npy"
    prediction = result.predictions["random-smooth"][0]
    assert isinstance(prediction, np.memmap) and prediction.shape == result.y_test[0].shape
    del result, prediction
    gc.collect()
    assert not folder.exists()
