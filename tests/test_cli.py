import subprocess
import sys
from pathlib import Path

import joblib
import numpy as np
import pytest
import soundfile

from sklearn_headmotion import __version__
from sklearn_headmotion.cli import main
from sklearn_headmotion.datasets import (
    make_talking_head_corpus,
    read_bvh,
    read_head_csv,
    write_head_csv,
)
from tests.shared_data import REAL_DEV, needs_real_dev


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert f"sklearn-headmotion: {__version__}" in out
    for name in ("python", "numpy", "scipy", "scikit-learn", "hmmlearn", "librosa", "joblib"):
        assert f"  {name}: " in out
    assert "matplotlib [plot]: " in out and "BLAS:" in out


def test_show_versions_names_a_missing_extra(capsys, monkeypatch):
    import importlib.metadata

    import sklearn_headmotion
    from sklearn_headmotion.utils import _show_versions

    real = importlib.metadata.version

    def without_skops(name):
        if name == "skops":
            raise importlib.metadata.PackageNotFoundError(name)
        return real(name)

    monkeypatch.setattr(_show_versions.importlib.metadata, "version", without_skops)
    sklearn_headmotion.show_versions()
    out = capsys.readouterr().out
    assert "skops [secure]: not installed" in out
    assert f"numpy: {real('numpy')}" in out


def test_help_without_a_command(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert "usage: headmotion" in out and "compare" in out and "predict" in out


def test_unknown_command_fails():
    with pytest.raises(SystemExit) as info:
        main(["nonsense"])
    assert info.value.code == 2


@pytest.mark.extra("secure")
def test_train_then_predict_csv_and_bvh(corpus_dir, tmp_path):
    model = tmp_path / "model.skops"
    assert (
        main(["train", "--corpus", str(corpus_dir), "--model", "hmm-graf4", "-o", str(model)]) == 0
    )
    wav = sorted(corpus_dir.glob("*.wav"))[0]
    out = tmp_path / "pred"
    assert main(["predict", str(model), str(wav), "-o", str(out), "--frame-rate", "25"]) == 0
    angles, frame_rate = read_head_csv(out / f"{wav.stem}.csv")
    seconds = soundfile.info(wav).duration
    assert frame_rate == 25.0 and abs((len(angles) - 1) / 25 - seconds) < 0.05
    assert main(["predict", str(model), str(wav), "-o", str(out), "--format", "bvh"]) == 0
    # Outputs that exist are replaced only with --overwrite.
    assert main(["predict", str(model), str(wav), "-o", str(out), "--format", "bvh"]) == 1
    assert main(["predict", str(model), str(wav), "-o", str(out), "--overwrite"]) == 0
    bvh_angles, _ = read_bvh(out / f"{wav.stem}.bvh")
    np.testing.assert_allclose(bvh_angles, angles, atol=1e-3)
    # --seed draws a take: the same seed the same take, another seed another one.
    takes = []
    for seed, folder in (("1", "a"), ("1", "b"), ("2", "c")):
        argv = ["predict", str(model), str(wav), "-o", str(tmp_path / folder), "--seed", seed]
        assert main(argv) == 0
        takes.append(read_head_csv(tmp_path / folder / f"{wav.stem}.csv")[0])
    np.testing.assert_array_equal(takes[0], takes[1])
    assert takes[0].shape == angles.shape and not np.allclose(takes[0], takes[2])
    argv = ["predict", str(model), str(wav), "-o", str(tmp_path / "centred"), "--seed", "1"]
    assert main([*argv, "--center", "utterance"]) == 0
    centred = read_head_csv(tmp_path / "centred" / f"{wav.stem}.csv")[0]
    np.testing.assert_allclose(centred, takes[0] - takes[0].mean(axis=0), atol=2e-3)


@pytest.mark.extra("secure")
def test_natural_predicts_at_a_chosen_motion_scale(corpus_dir, tmp_path):
    model = tmp_path / "natural.skops"
    argv = ["train", "--corpus", str(corpus_dir), "--model", "natural", "-o", str(model)]
    assert main(argv) == 0
    wav = str(sorted(corpus_dir.glob("*.wav"))[0])
    motion = {}
    for scale in ("1", "2", "0"):
        out = tmp_path / f"scale{scale}"
        assert main(["predict", str(model), wav, "-o", str(out), "--motion-scale", scale]) == 0
        motion[scale] = read_head_csv(out / f"{Path(wav).stem}.csv")[0]
    still = motion["0"]
    assert np.ptp(still, axis=0).max() < 1e-3  # the posture, not moving
    np.testing.assert_allclose(motion["2"] - still, 2 * (motion["1"] - still), atol=2e-3)


@pytest.mark.extra("secure")
def test_predict_errors(corpus_dir, tmp_path, capsys):
    wav = str(sorted(corpus_dir.glob("*.wav"))[0])
    out = str(tmp_path / "out")
    assert main(["predict", str(tmp_path / "none.joblib"), wav, "-o", out]) == 1
    assert "model file not found" in capsys.readouterr().err
    joblib.dump({"something": "else"}, tmp_path / "other.joblib")
    trusted = ["-o", out, "--trust-pickle"]
    assert main(["predict", str(tmp_path / "other.joblib"), wav, *trusted]) == 1
    assert "is not a sklearn_headmotion model file" in capsys.readouterr().err
    (tmp_path / "garbage.joblib").write_bytes(b"not a pickle")
    assert main(["predict", str(tmp_path / "garbage.joblib"), wav, *trusted]) == 1
    assert "is not a sklearn_headmotion model file" in capsys.readouterr().err
    model = tmp_path / "mlp.skops"
    assert (
        main(["train", "--corpus", str(corpus_dir), "--model", "mlp-paper", "-o", str(model)]) == 0
    )
    assert main(["predict", str(model), "missing.wav", "-o", out]) == 1
    assert "audio file(s) not found: missing.wav" in capsys.readouterr().err
    takes_dir = tmp_path / "takes"
    assert main(["predict", str(model), wav, "-o", str(takes_dir), "--seed", "3"]) == 1
    assert "generates one trajectory, not takes" in capsys.readouterr().err
    assert not takes_dir.exists()  # refused before anything was written
    assert main(["predict", str(model), wav, "-o", str(takes_dir), "--motion-scale", "2"]) == 1
    assert "'mlp-paper' (MLPHeadRegressor) has no motion scale" in capsys.readouterr().err
    assert main(["predict", str(model), wav, "-o", str(takes_dir), "--motion-scale", "-1"]) == 1
    assert "--motion-scale must be a non-negative number" in capsys.readouterr().err
    assert not takes_dir.exists()
    broken = tmp_path / "broken.wav"
    broken.write_bytes(b"RIFF but not really")
    assert main(["predict", str(model), str(broken), "-o", out]) == 1
    assert "Cannot read audio file" in capsys.readouterr().err
    argv = ["compare", "--corpus", str(tmp_path / "nowhere"), "--out", str(tmp_path / "r")]
    assert main(argv) == 1
    assert "corpus folder not found" in capsys.readouterr().err


@pytest.mark.extra("secure")
def test_predict_refuses_two_inputs_with_one_output_name(corpus_dir, tmp_path, capsys):
    model = tmp_path / "mean.skops"
    assert (
        main(["train", "--corpus", str(corpus_dir), "--model", "mean-pose", "-o", str(model)]) == 0
    )
    wav = sorted(corpus_dir.glob("*.wav"))[0]
    other = tmp_path / "b"
    other.mkdir()
    (other / wav.name).write_bytes(wav.read_bytes())
    out = tmp_path / "out"
    assert main(["predict", str(model), str(wav), str(other / wav.name), "-o", str(out)]) == 1
    assert "would both be written as" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.extra("secure")
def test_train_into_a_missing_folder_creates_it_and_a_file_on_the_way_is_named(
    tmp_path, corpus_dir, capsys
):
    target = tmp_path / "nowhere" / "deeper" / "model.skops"
    argv = ["train", "--corpus", str(corpus_dir), "--model", "mean-pose", "--quiet"]
    assert main([*argv, "-o", str(target)]) == 0 and target.is_file()
    (tmp_path / "a_file").write_text("x")
    assert main([*argv, "-o", str(tmp_path / "a_file" / "model.skops")]) == 1
    assert "a_file exists and is not a folder" in capsys.readouterr().err


def test_module_entry_point_runs():
    result = subprocess.run(
        [sys.executable, "-m", "sklearn_headmotion.cli", "--help"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0 and "head" in result.stdout


def test_skops_model_files_round_trip_and_refuse_foreign_types(corpus_dir, tmp_path, capsys):
    sio = pytest.importorskip("skops.io")
    model = tmp_path / "model.skops"
    assert (
        main(["train", "--corpus", str(corpus_dir), "--model", "hmm-graf4", "-o", str(model)]) == 0
    )
    wav = sorted(corpus_dir.glob("*.wav"))[0]
    out = tmp_path / "pred"
    assert main(["predict", str(model), str(wav), "-o", str(out)]) == 0
    assert (out / f"{wav.stem}.csv").stat().st_size > 0
    foreign = tmp_path / "foreign.skops"
    from fractions import Fraction

    sio.dump({"format": "sklearn_headmotion.model/1", "pipeline": Fraction(1, 3)}, foreign)
    assert main(["predict", str(foreign), str(wav), "-o", str(tmp_path / "pred2")]) == 1
    err = capsys.readouterr().err
    assert "fractions.Fraction" in err and "refused" in err and "Traceback" not in err


def test_pickled_models_load_only_with_trust_pickle(corpus_dir, tmp_path, capsys):
    model = tmp_path / "mean.joblib"
    train = ["train", "--corpus", str(corpus_dir), "--model", "mean-pose", "-o", str(model)]
    assert main(train) == 1  # a pickle is written only when asked for
    assert "Name it " in capsys.readouterr().err and not model.exists()
    train.append("--trust-pickle")
    assert main(train) == 0
    assert main(train) == 1  # an existing model file is not replaced ...
    assert "--overwrite" in capsys.readouterr().err
    assert main([*train, "--overwrite"]) == 0  # ... unless asked
    wav = str(sorted(corpus_dir.glob("*.wav"))[0])
    out = tmp_path / "out"
    assert main(["predict", str(model), wav, "-o", str(out)]) == 1
    assert "--trust-pickle" in capsys.readouterr().err and not out.exists()
    assert main(["predict", str(model), wav, "-o", str(out), "--trust-pickle"]) == 0


@pytest.mark.extra("secure")
def test_predict_checks_its_options_before_writing(corpus_dir, tmp_path, capsys):
    model = tmp_path / "mean.skops"
    assert (
        main(["train", "--corpus", str(corpus_dir), "--model", "mean-pose", "-o", str(model)]) == 0
    )
    wav = str(sorted(corpus_dir.glob("*.wav"))[0])
    for rate in ("0", "-25", "nan", "1e7"):
        out = tmp_path / f"out{rate}"
        assert main(["predict", str(model), wav, "-o", str(out), "--frame-rate", rate]) == 1
        assert "--frame-rate must be" in capsys.readouterr().err
        assert not out.exists()
    a_file = tmp_path / "file.txt"
    a_file.write_text("x")
    assert main(["predict", str(model), wav, "-o", str(a_file)]) == 1
    assert "names a file, not a folder" in capsys.readouterr().err


def test_compare_quick_on_a_six_utterance_corpus_writes_its_report(tmp_path, capsys):
    folder = tmp_path / "six"
    folder.mkdir()
    corpus = make_talking_head_corpus(n_utterances=6, duration=(4, 5), random_state=5)
    for uid, audio, head in zip(corpus.utterance_ids, corpus.audio, corpus.head):
        soundfile.write(folder / f"{uid}.wav", audio, corpus.sr)
        write_head_csv(folder / f"{uid}.csv", head, corpus.frame_rate)
    out = tmp_path / "out"
    assert main(["compare", "--corpus", str(folder), "--quick", "--out", str(out)]) == 0
    assert (out / "report.md").stat().st_size > 0
    (folder / "extra.wav").write_bytes((folder / f"{corpus.utterance_ids[0]}.wav").read_bytes())
    argv = ["compare", "--corpus", str(folder), "--quick", "--out", str(out)]
    assert main(argv) == 1  # the report exists
    assert "--overwrite" in capsys.readouterr().err
    assert main([*argv, "--overwrite"]) == 1
    err = capsys.readouterr().err
    assert "Unpaired files" in err and "Traceback" not in err


def test_render_a_model_beside_the_recorded_motion(corpus_dir, mean_model, tmp_path, capsys):
    av = pytest.importorskip("av")
    wav = sorted(corpus_dir.glob("*.wav"))[0]
    out = tmp_path / "clip.mp4"
    argv = ["render", "--audio", str(wav), "--model", str(mean_model)]
    argv += ["--motion", str(wav.with_suffix(".csv")), "--size", "64", "-o", str(out)]
    assert main(argv) == 0
    assert "wrote" in capsys.readouterr().out
    with av.open(str(out)) as container:
        video = container.streams.video[0]
        assert (video.width, video.height) == (128, 64 + 28 + 6)
        assert abs(float(container.duration / 1e6) - soundfile.info(wav).duration) < 0.2


def test_render_errors_name_the_file(corpus_dir, mean_model, tmp_path, capsys):
    pytest.importorskip("av")
    wavs = sorted(corpus_dir.glob("*.wav"))
    out = tmp_path / "clip.mp4"
    assert main(["render", "--motion", str(tmp_path / "none.csv"), "-o", str(out)]) == 1
    assert "none.csv" in capsys.readouterr().err
    argv = ["render", "--audio", str(tmp_path / "none.wav"), "--model", str(mean_model)]
    assert main([*argv, "-o", str(out)]) == 1
    assert "none.wav" in capsys.readouterr().err
    # Motion of another sentence: its duration differs.
    other = max(
        wavs[1:], key=lambda w: abs(soundfile.info(w).duration - soundfile.info(wavs[0]).duration)
    )
    argv = ["render", "--motion", str(wavs[0].with_suffix(".csv"))]
    assert main([*argv, "--motion", str(other.with_suffix(".csv")), "-o", str(out)]) == 1
    assert "differ in duration" in capsys.readouterr().err
    assert not out.exists()


def test_rating_kit_from_a_model_and_recorded_motion(corpus_dir, mean_model, tmp_path, capsys):
    pytest.importorskip("av")
    wavs = [str(w) for w in sorted(corpus_dir.glob("*.wav"))[:2]]
    out = tmp_path / "kit"
    argv = ["rating-kit", *wavs, "--system", f"mean={mean_model}"]
    argv += ["--system", f"truth={corpus_dir}", "--pairs", "--size", "64", "-o", str(out)]
    assert main(argv) == 0
    assert "wrote 4 clips and 2 pairs" in capsys.readouterr().out
    assert (out / "rating" / "index.html").is_file() and (out / "key.csv").is_file()
    assert len(list((out / "rating" / "clips").glob("clip_*.mp4"))) == 4
    assert main([*argv[:-1], str(tmp_path / "kit2"), "--system", "bad"]) == 1
    assert "NAME=MODEL_FILE" in capsys.readouterr().err


def test_rating_kit_paper_table2_options_are_checked_before_any_work(
    corpus_dir, mean_model, tmp_path, capsys
):
    wavs = [str(w) for w in sorted(corpus_dir.glob("*.wav"))[:1]]
    out = str(tmp_path / "kit")
    assert main(["rating-kit", *wavs, "-o", out]) == 1
    assert "--system NAME=PATH or --paper-table2" in capsys.readouterr().err
    argv = ["rating-kit", *wavs, "--system", f"mean={mean_model}", "-o", out]
    assert main([*argv, "--train-corpus", str(corpus_dir)]) == 1
    assert "--train-corpus trains the systems of --paper-table2" in capsys.readouterr().err
    argv = ["rating-kit", *wavs, "--paper-table2", "--system", f"hmm-graf4={mean_model}"]
    assert main([*argv, "-o", out]) == 1
    assert "hmm-graf4=... is a name of --paper-table2's systems" in capsys.readouterr().err
    assert not (tmp_path / "kit").exists()


def test_rating_kit_reads_each_model_once(corpus_dir, mean_model, tmp_path, monkeypatch):
    pytest.importorskip("av")
    import sklearn_headmotion.cli._rating_commands as commands

    calls = []
    real = commands.load_system
    monkeypatch.setattr(commands, "load_system", lambda *a: calls.append(a) or real(*a))
    wavs = [str(w) for w in sorted(corpus_dir.glob("*.wav"))[:3]]
    argv = ["rating-kit", *wavs, "--system", f"mean={mean_model}", "--size", "32"]
    assert main([*argv, "-o", str(tmp_path / "kit")]) == 0
    assert len(calls) == 1  # one model, three sentences


@pytest.mark.extra("secure")
@needs_real_dev
def test_train_on_real_clips_of_mixed_frame_rates_centered(tmp_path, capsys):
    model = tmp_path / "m.skops"
    argv = ["train", "--corpus", str(REAL_DEV / "hdtf_clips"), "--model", "mean-pose"]
    assert main([*argv, "--center", "utterance", "-o", str(model)]) == 0
    err = capsys.readouterr().err
    assert "frame rates 25, 30: all are resampled to 30" in err
    assert main([*argv, "--frame-rate", "25", "-o", str(model), "--overwrite"]) == 0
    assert "resampled" not in capsys.readouterr().err
    assert main([*argv, "--frame-rate", "-1", "-o", str(model), "--overwrite"]) == 1
    assert "--frame-rate must be a positive number" in capsys.readouterr().err


@needs_real_dev
@pytest.mark.slow
def test_train_on_three_real_clips_turns_early_stopping_off(tmp_path, capsys):
    folder = tmp_path / "three"
    folder.mkdir()
    clips = sorted((REAL_DEV / "cnn_anchor").glob("*.wav"))[:3]
    for wav in clips:
        for path in (wav, wav.with_suffix(".csv")):
            (folder / path.name).write_bytes(path.read_bytes())
    argv = ["train", "--corpus", str(folder), "--model", "mlp-paper", "--center", "utterance"]
    with pytest.warns(UserWarning, match="early stopping is off for this fit"):
        assert main([*argv, "-o", str(tmp_path / "m.skops")]) == 0


@needs_real_dev
def test_render_centres_every_real_track_unless_asked_to_keep_offsets(
    tmp_path, monkeypatch, capsys
):
    pytest.importorskip("av")
    import sklearn_headmotion.visualization as visualization

    rendered = []

    def capture(tracks, output, frame_rate, **kwargs):
        rendered.append(tracks)
        return len(next(iter(tracks.values())))

    monkeypatch.setattr(visualization, "render_head_motion", capture)
    clip = sorted((REAL_DEV / "hdtf_clips").glob("*.csv"))[0]
    recorded = read_head_csv(clip)[0]
    argv = ["render", "--motion", str(clip), "-o", str(tmp_path / "clip.mp4")]
    assert main(argv) == 0 and main([*argv, "--keep-offsets"]) == 0
    centred, kept = (next(iter(tracks.values())) for tracks in rendered)
    np.testing.assert_allclose(centred.mean(axis=0), 0, atol=1e-9)
    np.testing.assert_allclose(kept.mean(axis=0), recorded.mean(axis=0), atol=0.2)
    assert np.abs(recorded.mean(axis=0)).max() > 1  # an offset the default removes


REALFORMATS = REAL_DEV.parent / "realformats"


@pytest.mark.skipif(not REALFORMATS.is_dir(), reason="the real files are not here")
def test_pose_rate_overrides_an_openface_file_with_wrong_timestamps(tmp_path, monkeypatch, capsys):
    pytest.importorskip("av")
    import sklearn_headmotion.visualization as visualization

    rendered = []
    monkeypatch.setattr(
        visualization,
        "render_head_motion",
        lambda tracks, *a, **k: rendered.append(tracks) or len(next(iter(tracks.values()))),
    )
    openface = REALFORMATS / "openface" / "pyfeat_OpenFace_Test.csv"  # steps of 0.001 s
    argv = ["render", "--motion", str(openface), "-o", str(tmp_path / "clip.gif")]
    assert main([*argv, "--pose-rate", "30"]) == 0
    (track,) = rendered[-1].values()
    assert len(track) == round(98 / 30 * 25) + 1  # 99 frames at 30/s, shown at 25/s
    assert main([*argv, "--pose-rate", "0", "--overwrite"]) == 1
    assert "--pose-rate must be a positive number" in capsys.readouterr().err


@pytest.mark.extra("secure")
@needs_real_dev
def test_pose_rate_on_a_corpus_folder_of_real_clips(tmp_path, capsys):
    model = tmp_path / "m.skops"
    argv = ["train", "--corpus", str(REAL_DEV / "cnn_anchor"), "--model", "mean-pose"]
    assert main([*argv, "--pose-rate", "25", "-o", str(model)]) == 0
    assert main([*argv, "--pose-rate", "-3", "-o", str(tmp_path / "n.skops")]) == 1
    assert "--pose-rate must be a positive number" in capsys.readouterr().err


@pytest.mark.extra("secure")
def test_messages_name_the_flag_to_type_and_the_api_keeps_keywords(tmp_path, corpus_copy, capsys):
    from sklearn_headmotion import load_corpus

    (corpus_copy / "lonely.wav").write_bytes(next(corpus_copy.glob("*.wav")).read_bytes())
    argv = ["train", "--corpus", str(corpus_copy), "--model", "mean-pose", "--quiet"]
    assert main([*argv, "-o", str(tmp_path / "m.skops")]) == 1
    err = capsys.readouterr().err
    assert "Pass --skip-unpaired to skip them" in err and "on_unpaired" not in err
    with pytest.warns(UserWarning, match="Unpaired files"):
        assert main([*argv, "--skip-unpaired", "-o", str(tmp_path / "m.skops")]) == 0
    assert main([*argv, "--skip-unpaired", "-o", str(tmp_path / "m.skops")]) == 1
    err = capsys.readouterr().err
    assert "not replaced without --overwrite" in err and "overwrite=True" not in err
    with pytest.raises(ValueError, match="Pass on_unpaired='warn'"):
        load_corpus(corpus_copy)
    nested = tmp_path / "nested"  # fits two layouts: audio at the top, and wav/ beside bvh/
    (nested / "wav").mkdir(parents=True)
    (nested / "bvh").mkdir()
    (nested / "b.wav").write_bytes(b"")
    assert main(["compare", "--corpus", str(nested), "--out", str(tmp_path / "r")]) == 1
    err = capsys.readouterr().err
    assert "--layout flat, --layout sibling or --layout speakers" in err
    assert "--recursive" in err and "layout=" not in err


def test_a_folder_output_named_like_a_file_is_refused(tmp_path, mean_model, corpus_dir, capsys):
    wav = str(sorted(corpus_dir.glob("*.wav"))[0])
    out = tmp_path / "result.wav"
    assert main(["predict", str(mean_model), wav, "-o", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "named like a .wav file" in err and "'" + str(tmp_path / "result") + "'" in err
    assert not out.exists()
    assert main(["compare", "--quick", "--out", str(tmp_path / "report.csv")]) == 1
    assert "named like a .csv file" in capsys.readouterr().err
