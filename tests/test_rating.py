"""The rating kit: clips, key, the page in a real headless browser, and the results."""

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest
import soundfile

from sklearn_headmotion.cli import main
from sklearn_headmotion.visualization import make_rating_kit, mean_opinion_scores

from .browser import REQUIRE_BROWSER, Chromium, find_chromium

pytest.importorskip("av")

DATA = Path(__file__).parent / "data"
SPEECH = [DATA / "arctic_a0007.wav", DATA / "arctic_a0009.wav"]


def _track(path, seed, frame_rate=25):
    n = round(soundfile.info(path).duration * frame_rate)
    return np.cumsum(np.random.default_rng(seed).normal(size=(n, 3)), axis=0)


@pytest.fixture(scope="module")
def kit(tmp_path_factory):
    systems = {
        "truth": [_track(p, k) for k, p in enumerate(SPEECH)],
        "mlp": [0.3 * _track(p, 10 + k) for k, p in enumerate(SPEECH)],
    }
    folder = tmp_path_factory.mktemp("kit") / "test1"
    return make_rating_kit(systems, SPEECH, folder, pairs=True, size=96, random_state=0)


def _key(kit):
    with open(kit.key, newline="") as handle:
        return {row["clip"]: row for row in csv.DictReader(handle)}


def _write_answers(path, kit, scores, preferred, rater="r1", kit_id=None):
    key = _key(kit)
    page = Path(kit.page).read_text()
    data = json.loads(re.search(r'id="kit" type="application/json">(.*?)</script>', page)[1])
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["kit_id", "rater", "task", "clip", "other_clip", "answer"])
        for clip in data["clips"]:
            writer.writerow(
                [kit_id or kit.kit_id, rater, "score", clip, "", scores[key[clip]["system"]]]
            )
        for a, b in data["pairs"]:
            winner = a if key[a]["system"] == preferred else b
            writer.writerow([kit_id or kit.kit_id, rater, "pair", a, b, winner])


def test_kit_is_blind_random_and_complete(kit):
    key = _key(kit)
    assert kit.n_clips == 4 and kit.n_pairs == 2 and len(key) == 4
    clips = sorted(p.name for p in (Path(kit.page).parent / "clips").iterdir())
    assert clips == sorted(key) == [f"clip_{k:03d}.mp4" for k in range(4)]
    page = Path(kit.page).read_text()
    for system in ("truth", "mlp"):
        assert system not in page  # the page does not tell
    assert {(r["system"], r["sentence"]) for r in key.values()} == {
        (s, p.stem) for s in ("truth", "mlp") for p in SPEECH
    }
    assert not Path(kit.key).parent.joinpath("rating", "key.csv").exists()


def test_kit_order_follows_random_state(tmp_path):
    systems = {"a": [_track(SPEECH[0], 0)], "b": [_track(SPEECH[0], 1)]}
    made = [
        make_rating_kit(systems, SPEECH[:1], tmp_path / f"k{i}", size=64, random_state=seed)
        for i, seed in enumerate((3, 3))
    ]
    assert made[0].kit_id == made[1].kit_id
    assert Path(made[0].key).read_text() == Path(made[1].key).read_text()


def test_results_report_mos_and_preferences(kit, tmp_path, capsys):
    first, second = tmp_path / "a.csv", tmp_path / "b.csv"
    _write_answers(first, kit, {"truth": 5, "mlp": 2}, "truth", rater="r1")
    _write_answers(second, kit, {"truth": 4, "mlp": 3}, "mlp", rater="r2")
    results = mean_opinion_scores(kit.key, [first, second])
    scores = {r["system"]: r for r in results.scores}
    assert scores["truth"]["mos"] == pytest.approx(4.5)
    assert scores["mlp"]["mos"] == pytest.approx(2.5)
    assert scores["truth"]["n_ratings"] == 4
    assert scores["truth"]["low"] < 4.5 < scores["truth"]["high"]
    (pref,) = results.preferences
    assert pref["n"] == 4 and pref["rate"] == pytest.approx(0.5)
    assert main(["rating-results", str(kit.key), str(first), str(second)]) == 0
    assert "| truth | 4 | 4.50 |" in capsys.readouterr().out


def test_answers_from_another_kit_or_broken_are_named(kit, tmp_path, capsys):
    other = tmp_path / "other.csv"
    _write_answers(other, kit, {"truth": 5, "mlp": 2}, "truth", kit_id="0123456789ab")
    with pytest.raises(ValueError, match=r"other\.csv.*another kit"):
        mean_opinion_scores(kit.key, [other])
    assert main(["rating-results", str(kit.key), str(other)]) == 1
    assert "other.csv" in capsys.readouterr().err
    bad = tmp_path / "bad.csv"
    _write_answers(bad, kit, {"truth": 7, "mlp": 2}, "truth")
    with pytest.raises(ValueError, match=r"bad\.csv', line \d+: score '7'"):
        mean_opinion_scores(kit.key, [bad])
    not_answers = tmp_path / "notes.csv"
    not_answers.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match=r"notes\.csv.*lacks the column"):
        mean_opinion_scores(kit.key, [not_answers])
    with pytest.raises(FileNotFoundError, match="missing.csv"):
        mean_opinion_scores(kit.key, [tmp_path / "missing.csv"])


def test_anchor_repeats_and_per_rater_attention_and_agreement(tmp_path, capsys):
    systems = {
        "truth": [_track(p, k) for k, p in enumerate(SPEECH)],
        "mlp": [0.3 * _track(p, 10 + k) for k, p in enumerate(SPEECH)],
    }
    kit = make_rating_kit(
        systems, SPEECH, tmp_path / "kit", size=64, random_state=1, anchor="still", repeats=2
    )
    key = _key(kit)
    assert kit.n_clips == 3 * len(SPEECH) + 2
    repeats = {c: r["repeat_of"] for c, r in key.items() if r["repeat_of"]}
    assert len(repeats) == 2 and all(
        key[o]["system"] == key[c]["system"] for c, o in repeats.items()
    )
    assert {r["system"] for r in key.values()} == {"truth", "mlp", "anchor (still head)"}
    scores = {"truth": 5, "mlp": 3, "anchor (still head)": 1}
    careful, careless, other = (tmp_path / f"{n}.csv" for n in ("careful", "careless", "other"))
    _write_answers(careful, kit, scores, "truth", rater="careful")
    _write_answers(other, kit, {"truth": 4, "mlp": 3, "anchor (still head)": 2}, "truth", "other")
    _write_answers(careless, kit, scores, "truth", rater="careless")
    # The careless rater scores each repeat 4 points from its original.
    with open(careless, newline="") as handle:
        rows = list(csv.reader(handle))
    for row in rows[1:]:
        if row[2] == "score" and row[3] in repeats:
            row[5] = "5" if scores[key[row[3]]["system"]] == 1 else "1"
    with open(careless, "w", newline="") as handle:
        csv.writer(handle).writerows(rows)
    results = mean_opinion_scores(kit.key, [careful, careless, other])
    raters = {r["rater"]: r for r in results.raters}
    assert raters["careful"]["attention_passed"] is True
    assert raters["careful"]["attention_checks"] == 2
    assert raters["careless"]["attention_passed"] is False
    assert raters["careful"]["agreement"] > 0.8 and raters["careful"]["n_scores"] == 3 * len(
        SPEECH
    )
    mos = {r["system"]: r for r in results.scores}
    assert mos["truth"]["n_ratings"] == 3 * len(SPEECH)  # repeats are checks, not ratings
    kept = mean_opinion_scores(kit.key, [careful, careless, other], exclude_failing=True)
    assert {r["system"]: r["n_ratings"] for r in kept.scores}["truth"] == 2 * len(SPEECH)
    assert main(["rating-results", str(kit.key), str(careful), str(careless), str(other),
                 "--exclude-failing"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "| careless |" in out and "FAILED (2) (excluded)" in out and "passed (2)" in out
    with pytest.raises(ValueError, match="repeats=99 but the kit has only"):
        make_rating_kit(systems, SPEECH, tmp_path / "k2", size=64, repeats=99)


def test_kit_refuses_bad_input_and_leaves_nothing(tmp_path):
    track = _track(SPEECH[0], 0)
    with pytest.raises(ValueError, match="'b' has 1 track.*2 sentence"):
        make_rating_kit({"a": [track, track], "b": [track]}, SPEECH, tmp_path / "k")
    with pytest.raises(FileNotFoundError, match="nope.wav"):
        make_rating_kit({"a": [track]}, [tmp_path / "nope.wav"], tmp_path / "k")
    with pytest.raises(ValueError, match="lasts"):
        make_rating_kit({"a": [track[:10]]}, SPEECH[:1], tmp_path / "k")
    assert list(tmp_path.iterdir()) == []


# Where CI has installed Chromium, a missing browser fails instead of skipping.
@pytest.mark.skipif(
    find_chromium() is None and not REQUIRE_BROWSER, reason="no Chromium installed"
)
def test_page_plays_scores_and_downloads_what_results_read(kit, tmp_path, capsys):
    key = _key(kit)
    downloads = tmp_path / "downloads"
    downloads.mkdir()
    with Chromium(find_chromium(), download_dir=downloads) as browser:
        browser.open(Path(kit.page).resolve().as_uri())
        n_videos = browser.evaluate("document.querySelectorAll('video').length")
        assert n_videos == kit.n_clips + 2 * kit.n_pairs
        assert browser.evaluate("document.getElementById('download').disabled") is True
        played = browser.evaluate(
            """(async () => {
                const v = document.querySelector('video');
                v.muted = true;
                await v.play();
                await new Promise(r => setTimeout(r, 800));
                return {time: v.currentTime, duration: v.duration, error: v.error};
            })()"""
        )
        assert played["error"] is None and played["time"] > 0.1
        assert played["duration"] == pytest.approx(
            soundfile.info(SPEECH[0]).duration, abs=0.6
        ) or (played["duration"] == pytest.approx(soundfile.info(SPEECH[1]).duration, abs=0.6))
        # A clip is rated only once it has played to the end.
        first = next(iter(key))
        assert browser.evaluate(
            f"document.querySelector('input[name=\"score-{first}\"]').disabled"
        )
        browser.evaluate(
            """(async () => {
                await Promise.all([...document.querySelectorAll('video')].map(v => {
                    v.muted = true; v.playbackRate = 16;
                    return new Promise(r => { v.addEventListener('ended', r); v.play(); });
                }));
            })()"""
        )
        assert not browser.evaluate(
            f"document.querySelector('input[name=\"score-{first}\"]').disabled"
        )
        scores = {"truth": 5, "mlp": 2}
        for clip, row in key.items():
            browser.evaluate(
                f'document.querySelector(\'input[name="score-{clip}"][value="{scores[row["system"]]}"]\').click()'
            )
        browser.evaluate(
            """document.querySelectorAll('#pairs .item').forEach(item => {
                item.querySelector('input').click();  // always A
            })"""
        )
        assert browser.evaluate("document.getElementById('download').disabled") is True
        browser.evaluate(
            """(() => { const r = document.getElementById('rater');
                r.value = 'tester one'; r.dispatchEvent(new Event('input')); })()"""
        )
        assert browser.evaluate("document.getElementById('download').disabled") is False
        browser.evaluate("document.getElementById('download').click()")
        browser.wait_for_event("Browser.downloadProgress", lambda p: p.get("state") == "completed")
    (answers,) = downloads.iterdir()
    assert answers.name == f"answers_{kit.kit_id}_tester_one.csv"
    with open(answers, newline="") as handle:
        rows = list(csv.DictReader(handle))
    positions = sorted(int(r["position"]) for r in rows if r["task"] == "score")
    assert positions == list(range(1, kit.n_clips + 1))
    results = mean_opinion_scores(kit.key, [answers])
    got = {r["system"]: r["mos"] for r in results.scores}
    assert got == {"truth": 5.0, "mlp": 2.0}
    assert sum(r["n"] for r in results.preferences) == kit.n_pairs
    assert main(["rating-results", str(kit.key), str(answers)]) == 0
    assert "| truth | 2 | 5.00 |" in capsys.readouterr().out
