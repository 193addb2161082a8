"""The corpora researchers have: layouts, presets, Z-up skeletons and IEMOCAP's head motion.

Every file here is written by the test in the corpus's own format, following its
documentation: BEAT (one folder per speaker, BVH at 120 frames/s), the GENEA Challenge
(wav/ beside bvh/, 30 frames/s, ``b_head`` under ``b_neck0`` and ``b_spine3``), ZEGGS
(one flat folder) and IEMOCAP (``sentences/wav`` and ``sentences/MOCAP_head`` per
dialog, only one actor wearing the markers).
"""

import numpy as np
import pytest
import soundfile

from sklearn_headmotion import load_corpus
from sklearn_headmotion.datasets import load_iemocap, read_bvh, read_iemocap_head

SR = 16000


def _wav(path, seconds):
    path.parent.mkdir(parents=True, exist_ok=True)
    t = np.arange(int(seconds * SR)) / SR
    soundfile.write(path, 0.1 * np.sin(2 * np.pi * 150 * t), SR)


def _bvh(path, chain, rotations, frame_rate, order="ZXY", offset="0 10 0", end="0 5 0"):
    """A BVH file whose joints ``chain`` (root first) rotate by ``rotations[joint]``.

    ``rotations[joint]`` is an (n_frames, 3) array of the X, Y, Z angles in degrees,
    written as the channels of ``order``; every joint's ``OFFSET`` is ``offset`` (up
    along Y by default) and the End Site's ``end``.
    """
    n_frames = len(next(iter(rotations.values())))
    lines, indent = ["HIERARCHY"], ""
    for k, joint in enumerate(chain):
        kind = "ROOT" if k == 0 else "JOINT"
        channels = (["Xposition", "Yposition", "Zposition"] if k == 0 else []) + [
            f"{axis}rotation" for axis in order
        ]
        lines += [f"{indent}{kind} {joint}", f"{indent}{{", f"{indent}  OFFSET {offset}"]
        lines.append(f"{indent}  CHANNELS {len(channels)} {' '.join(channels)}")
        indent += "  "
    lines += [f"{indent}End Site", f"{indent}{{", f"{indent}  OFFSET {end}", f"{indent}}}"]
    for _ in chain:
        indent = indent[:-2]
        lines.append(f"{indent}}}")
    lines += ["MOTION", f"Frames: {n_frames}", f"Frame Time: {1 / frame_rate:.8f}"]
    axis_index = {"X": 0, "Y": 1, "Z": 2}
    for i in range(n_frames):
        values = [0.0, 90.0, 0.0]
        for joint in chain:
            angles = rotations.get(joint, np.zeros((n_frames, 3)))[i]
            values += [angles[axis_index[a]] for a in order]
        lines.append(" ".join(f"{v:.6f}" for v in values))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")


def _nod(n_frames, amplitude=10.0):
    """X rotations of a nod: pitch only."""
    angles = np.zeros((n_frames, 3))
    angles[:, 0] = amplitude * np.sin(np.linspace(0, 2 * np.pi, n_frames))
    return angles


# ------------------------------------------------------------------ the layouts
def _beat(root, speakers=("1", "2"), n_per_speaker=2):
    chain = ["Hips", "Spine", "Spine1", "Spine2", "Spine3", "Neck", "Neck1", "Head"]
    for speaker in speakers:
        for k in range(n_per_speaker):
            stem = f"{speaker}_wayne_0_{k + 1}_{k + 1}"
            _wav(root / speaker / f"{stem}.wav", 2.0)
            half = _nod(241, 5.0)  # the neck and the head each carry half the nod
            _bvh(root / speaker / f"{stem}.bvh", chain, {"Neck": half, "Head": half}, 120)


def test_beat_one_folder_per_speaker_with_its_preset(tmp_path):
    _beat(tmp_path / "beat_english_v0.2.1")
    corpus = load_corpus(tmp_path / "beat_english_v0.2.1", preset="beat")
    assert list(corpus.speakers) == ["1", "1", "2", "2"]
    assert corpus.frame_rate == 120.0 and corpus.head[0].shape == (241, 3)
    # The chain from Spine3 composes the neck's and the head's rotations: the whole nod.
    np.testing.assert_allclose(np.ptp(corpus.head[0][:, 0]), 20.0, atol=0.1)
    head_alone = load_corpus(tmp_path / "beat_english_v0.2.1", layout="speakers")
    np.testing.assert_allclose(np.ptp(head_alone.head[0][:, 0]), 10.0, atol=0.1)


def test_beat_label_files_beside_each_take_are_not_pose(tmp_path):
    # BEAT's documented tree (Liu et al. 2022; the dataset's README in PantoMatrix/BEAT):
    # beat_english_v0.2.1/<speaker>/<take>.bvh and .wav, with the take's facial
    # blendshapes (.json), word alignment (.TextGrid), transcript (.txt) and its
    # semantic and emotion labels (.csv) beside them.
    root = tmp_path / "beat_english_v0.2.1"
    _beat(root, n_per_speaker=1)
    for take in root.glob("*/*.bvh"):
        take.with_suffix(".csv").write_text("0.00,1.20,beat,deictic,0.5\n1.20,2.00,none,,0\n")
        take.with_suffix(".json").write_text('{"names": [], "frames": []}')
        take.with_suffix(".TextGrid").write_text('File type = "ooTextFile"\n')
        take.with_suffix(".txt").write_text("hello there\n")
    corpus = load_corpus(root, preset="beat")
    assert list(corpus.utterance_ids) == ["1_wayne_0_1_1", "2_wayne_0_1_1"]
    assert all(pose.suffix == ".bvh" for _, pose in corpus.files)


def test_a_csv_that_is_not_a_pose_table_is_named_when_it_leaves_audio_unpaired(tmp_path):
    _wav(tmp_path / "a.wav", 1.0)
    (tmp_path / "a.csv").write_text("start,end,label\n0,1,x\n")
    with pytest.raises(ValueError, match="audio without pose.*a.csv: not pose tables"):
        load_corpus(tmp_path)


def _genea(folder, n=2):
    chain = ["body_world", "b_root", "b_spine0", "b_spine3", "b_neck0", "b_head"]
    for k in range(n):
        stem = f"trn_2023_v0_{k:03d}_main-agent"
        _wav(folder / "wav" / f"{stem}.wav", 3.0)
        _bvh(folder / "bvh" / f"{stem}.bvh", chain, {"b_head": _nod(91)}, 30, order="XYZ")
    (folder / "tsv").mkdir()  # the transcripts' folder is not a pose folder


def test_genea_wav_beside_bvh_with_its_preset(tmp_path):
    _genea(tmp_path / "trn" / "main-agent")
    corpus = load_corpus(tmp_path / "trn" / "main-agent", preset="genea")
    assert len(corpus.audio) == 2 and corpus.frame_rate == 30.0
    np.testing.assert_allclose(np.ptp(corpus.head[0][:, 0]), 20.0, atol=0.2)
    auto = load_corpus(tmp_path / "trn" / "main-agent", joint="b_head")
    assert list(auto.utterance_ids) == list(corpus.utterance_ids)  # auto: sibling


def _genea_2023(trn, actors=((3, 7), (5, 7), (3, 9))):
    """A GENEA 2023 split as distributed (Kucherenko et al. 2023; the dataset's README,
    Zenodo 10.5281/zenodo.8199132): trn/metadata.csv, trn/main-agent/{bvh,wav,tsv}/ and
    trn/interloctr/{bvh,wav,tsv}/, files <prefix>_main-agent.* and <prefix>_interloctr.*."""
    chain = ["body_world", "b_root", "b_spine0", "b_spine3", "b_neck0", "b_head"]
    rows = ["prefix,main-agent_id,main-agent_has_fingers,interloctr_id,interloctr_has_fingers"]
    for k, (main_agent, other) in enumerate(actors):
        prefix = f"trn_2023_v0_{k:03d}"
        rows.append(f"{prefix},{main_agent},True,{other},False")
        for agent in ("main-agent", "interloctr"):
            _wav(trn / agent / "wav" / f"{prefix}_{agent}.wav", 3.0)
            motion = {"b_head": _nod(91, 10.0 if agent == "main-agent" else 2.0)}
            _bvh(trn / agent / "bvh" / f"{prefix}_{agent}.bvh", chain, motion, 30, order="XYZ")
            (trn / agent / "tsv").mkdir(exist_ok=True)
            (trn / agent / "tsv" / f"{prefix}_{agent}.tsv").write_text("0.0\t0.5\thello\n")
    (trn / "metadata.csv").write_text("\n".join(rows) + "\n")


def test_genea_2023_speakers_come_from_the_splits_metadata(tmp_path):
    _genea_2023(tmp_path / "trn")
    for folder in (tmp_path / "trn", tmp_path / "trn" / "main-agent"):
        corpus = load_corpus(folder, preset="genea")
        assert list(corpus.speakers) == ["3", "5", "3"]
        assert all("main-agent" in uid for uid in corpus.utterance_ids)  # no interlocutor
        np.testing.assert_allclose(np.ptp(corpus.head[0][:, 0]), 20.0, atol=0.2)
    other = load_corpus(tmp_path / "trn" / "interloctr", preset="genea")
    assert list(other.speakers) == ["7", "7", "9"]
    auto = load_corpus(tmp_path / "trn", joint="b_head")
    assert list(auto.speakers) == ["3", "5", "3"]


def test_genea_2022_speakers_come_from_the_splits_metadata(tmp_path):
    # GENEA 2022 (Yoon et al. 2022; Zenodo 10.5281/zenodo.6998230): trn/{bvh,wav,tsv}/
    # and trn/metadata.csv rows "<prefix>,<finger flag>,<speaker id>" without a header.
    trn = tmp_path / "trn"
    _genea(trn, n=3)
    stems = sorted(p.stem for p in (trn / "wav").iterdir())
    rows = [f"{stem},finger_incl,{k % 2 + 1}" for k, stem in enumerate(stems)]
    (trn / "metadata.csv").write_text("\n".join(rows) + "\n")
    assert list(load_corpus(trn, preset="genea").speakers) == ["1", "2", "1"]


def test_zeggs_flat_with_its_preset(tmp_path):
    chain = ["Hips", "Spine", "Spine1", "Spine2", "Spine3", "Neck", "Neck1", "Head"]
    _wav(tmp_path / "clean" / "001_Neutral_0_x_1_0.wav", 2.0)
    _bvh(tmp_path / "clean" / "001_Neutral_0_x_1_0.bvh", chain, {"Head": _nod(121)}, 60)
    corpus = load_corpus(tmp_path / "clean", preset="zeggs")
    assert corpus.frame_rate == 60.0 and list(corpus.speakers) == ["speaker0"]


def test_recursive_reads_every_depth_with_each_folders_speakers(tmp_path):
    for folder, uid in (("a", "x1"), ("a/deeper", "x2"), ("b", "x3")):
        _wav(tmp_path / folder / f"{uid}.wav", 1.0)
        _bvh(tmp_path / folder / f"{uid}.bvh", ["Hips", "Head"], {"Head": _nod(26)}, 25)
    (tmp_path / "b" / "speakers.csv").write_text("utterance_id,speaker\r\nx3,carol\r\n")
    corpus = load_corpus(tmp_path, layout="flat", recursive=True)
    assert list(corpus.utterance_ids) == ["a/deeper/x2", "a/x1", "b/x3"]
    assert list(corpus.speakers) == ["a/deeper", "a", "carol"]
    with pytest.raises(ValueError, match="holds no paired audio and pose files"):
        load_corpus(tmp_path, layout="flat")


def test_an_unknown_layout_names_what_was_tried_and_found(tmp_path):
    (tmp_path / "empty").mkdir()
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(ValueError, match=r"tried flat .*sibling .*speakers .*fits none"):
        load_corpus(tmp_path)
    # Sub-folders with their own speakers.csv: per speaker, or one flat corpus below?
    _wav(tmp_path / "clips" / "u.wav", 1.0)
    _bvh(tmp_path / "clips" / "u.bvh", ["Hips", "Head"], {"Head": _nod(26)}, 25)
    (tmp_path / "clips" / "speakers.csv").write_text("utterance_id,speaker\nu,ann\n")
    with pytest.raises(ValueError, match=r"fits none.*speakers.csv \(clips\)"):
        load_corpus(tmp_path)
    assert list(load_corpus(tmp_path, layout="flat", recursive=True).speakers) == ["ann"]


def test_a_sibling_layout_with_two_pose_folders_is_refused(tmp_path):
    _genea(tmp_path)
    (tmp_path / "csv").mkdir()
    with pytest.raises(ValueError, match=r"several pose folders \(bvh, csv\)"):
        load_corpus(tmp_path, layout="sibling", joint="b_head")


# ------------------------------------------------------------- BVH conventions
def test_a_z_up_skeleton_nods_in_pitch(tmp_path):
    n = 50
    nod = _nod(n)
    _bvh(tmp_path / "y_up.bvh", ["Hips", "Head"], {"Head": nod}, 30)
    # Z-up, facing -Y: the spine runs along Z; the left-right axis is still X, so a nod
    # is still an X rotation; a turn is about Z instead of Y.
    z_up_bones = {"offset": "0 0 10", "end": "0 0 5"}
    _bvh(tmp_path / "z_up.bvh", ["Hips", "Head"], {"Head": nod}, 30, **z_up_bones)
    turn = np.zeros((n, 3))
    turn[:, 2] = nod[:, 0]
    _bvh(tmp_path / "z_up_turn.bvh", ["Hips", "Head"], {"Head": turn}, 30, **z_up_bones)
    y_up, _ = read_bvh(tmp_path / "y_up.bvh")
    z_up, _ = read_bvh(tmp_path / "z_up.bvh", up_axis="z")
    np.testing.assert_allclose(z_up, y_up, atol=1e-9)
    turned, _ = read_bvh(tmp_path / "z_up_turn.bvh", up_axis="z")
    np.testing.assert_allclose(turned[:, 1], nod[:, 0], atol=1e-6)  # yaw
    np.testing.assert_allclose(turned[:, [0, 2]], 0.0, atol=1e-6)
    # Unset, the up axis follows the skeleton's offsets; a contradicting one is refused.
    detected, _ = read_bvh(tmp_path / "z_up_turn.bvh")
    np.testing.assert_allclose(detected, turned)
    with pytest.raises(ValueError, match="a Z-up skeleton.*up_axis='y' was given.*up_axis='z'"):
        read_bvh(tmp_path / "z_up_turn.bvh", up_axis="y")


def test_a_beat_take_converted_to_z_up_loads_as_z_up_with_the_preset(tmp_path):
    chain = ["Hips", "Spine", "Spine1", "Spine2", "Spine3", "Neck", "Neck1", "Head"]
    turn = np.zeros((241, 3))
    turn[:, 2] = _nod(241)[:, 0]  # about Z: a turn in a Z-up skeleton
    _wav(tmp_path / "1" / "1_wayne_0_1_1.wav", 2.0)
    _bvh(
        tmp_path / "1" / "1_wayne_0_1_1.bvh",
        chain,
        {"Head": turn},
        120,
        offset="0 0 10",
        end="0 0 5",
    )
    corpus = load_corpus(tmp_path, preset="beat")
    np.testing.assert_allclose(np.ptp(corpus.head[0][:, 1]), 20.0, atol=0.1)  # yaw
    np.testing.assert_allclose(corpus.head[0][:, [0, 2]], 0.0, atol=1e-6)


def test_a_head_bone_along_x_warns_that_x_is_a_twist(tmp_path):
    _bvh(tmp_path / "x.bvh", ["Hips", "Head"], {"Head": _nod(20)}, 30, end="5 0 0")
    with pytest.warns(UserWarning, match="lies along X.*twist"):
        read_bvh(tmp_path / "x.bvh")


@pytest.mark.parametrize("order", ["ZXY", "XYZ", "YXZ"])
def test_rotation_orders_give_the_same_single_axis_nod(tmp_path, order):
    _bvh(tmp_path / "h.bvh", ["Hips", "Head"], {"Head": _nod(40)}, 30, order=order)
    angles, _ = read_bvh(tmp_path / "h.bvh")
    np.testing.assert_allclose(angles[:, 0], _nod(40)[:, 0], atol=1e-5)  # 6 decimals written


# --------------------------------------------------------------------- IEMOCAP
def _iemocap_motion(path, n_frames, rate=120.0, header_lines=2, newline="\n", bom=False):
    t = np.arange(n_frames) / rate
    lines = ["Frame# Time pitch roll yaw tra_x tra_y tra_z"]
    lines += ["#### units: degrees, mm"] * (header_lines - 1)
    for i in range(n_frames):
        pitch, roll, yaw = 3 * np.sin(t[i]), 2.0, -1.0
        lines.append(f"{i + 1} {t[i]:.4f} {pitch:.4f} {roll:.4f} {yaw:.4f} 1.0 2.0 {i}.0")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(("\ufeff" if bom else "").encode() + newline.join(lines).encode())


def _iemocap(root, sentences=None):
    """Session1: dialog Ses01F_impro01 (the woman wears the markers), with one of the
    man's sentences, and Ses01M_script01_1 (the man wears them)."""
    sentences = sentences or {
        "Ses01F_impro01": ["Ses01F_impro01_F000", "Ses01F_impro01_M000", "Ses01F_impro01_F001"],
        "Ses01M_script01_1": ["Ses01M_script01_1_M000", "Ses01M_script01_1_F000"],
    }
    session = root / "Session1" / "sentences"
    for dialog, ids in sentences.items():
        for uid in ids:
            _wav(session / "wav" / dialog / f"{uid}.wav", 1.0)
            _iemocap_motion(session / "MOCAP_head" / dialog / f"{uid}.txt", 121)
    return root


def test_iemocap_a_second_header_line_of_values_is_skipped(tmp_path):
    path = tmp_path / "s.txt"
    _iemocap_motion(path, 121, header_lines=1)
    lines = path.read_text().splitlines()
    lines.insert(1, "121 8")  # under the column names: a count, not a frame
    path.write_text("\n".join(lines) + "\n")
    angles, rate, _ = read_iemocap_head(path)
    assert angles.shape == (121, 3) and rate == 120.0
    text = path.read_text().replace("121 8\n", "")
    path.write_text(text.replace("\n2 ", "\n2 0.1\n2 ", 1))  # a short row among the frames
    with pytest.raises(ValueError, match="line 3: 2 values, but the header names 8"):
        read_iemocap_head(path)


def test_iemocap_keeps_only_the_marker_wearing_speaker(tmp_path):
    corpus = load_iemocap(_iemocap(tmp_path), with_translation=True)
    assert list(corpus.utterance_ids) == [
        "Ses01F_impro01_F000",
        "Ses01F_impro01_F001",
        "Ses01M_script01_1_M000",
    ]
    assert list(corpus.speakers) == ["Ses01F", "Ses01F", "Ses01M"]
    assert corpus.frame_rate == 120.0 and corpus.head[0].shape == (121, 3)
    np.testing.assert_allclose(corpus.head[0][:, 1:], [[-1.0, 2.0]] * 121)  # yaw, roll
    assert corpus.translation[0].shape == (121, 3) and corpus.translation[0][5, 2] == 5.0
    assert len(load_iemocap(tmp_path, sessions=[1], frame_rate=25).head[0]) == 26


def test_iemocap_reader_handles_bom_crlf_and_drift(tmp_path):
    _iemocap_motion(tmp_path / "a.txt", 241, rate=120.05, newline="\r\n", bom=True)
    angles, rate, translation = read_iemocap_head(tmp_path / "a.txt")
    assert rate == 120.0 and angles.shape == (241, 3) and translation.shape == (241, 3)
    _iemocap_motion(tmp_path / "b.txt", 241, rate=118.0)
    assert read_iemocap_head(tmp_path / "b.txt")[1] == pytest.approx(118.0, abs=0.01)
    (tmp_path / "c.txt").write_text("1 0.0 1 2 3 4 5 6\n")
    with pytest.raises(ValueError, match="no header line naming the columns"):
        read_iemocap_head(tmp_path / "c.txt")
    (tmp_path / "d.txt").write_text("Frame# Time pitch roll yaw tra_x tra_y tra_z\n1 0 1 2\n")
    with pytest.raises(ValueError, match=r"d.txt', line 2: 4 values, but the header names 8"):
        read_iemocap_head(tmp_path / "d.txt")


def test_iemocap_missing_and_short_motion_files_are_named(tmp_path):
    root = _iemocap(tmp_path)
    motion = root / "Session1/sentences/MOCAP_head/Ses01F_impro01/Ses01F_impro01_F001.txt"
    motion.unlink()
    with pytest.raises(ValueError, match="without a MOCAP_head file: .*Ses01F_impro01_F001.wav"):
        load_iemocap(root)
    with pytest.warns(UserWarning, match="Ses01F_impro01_F001.wav"):
        assert len(load_iemocap(root, on_unpaired="warn").audio) == 2
    _iemocap_motion(motion, 40)  # a third of a second for a second of speech
    with pytest.raises(ValueError, match="Ses01F_impro01_F001: the audio lasts 1.000 s"):
        load_iemocap(root)


def test_iemocap_a_dialog_whose_actor_is_unknown_is_an_error(tmp_path):
    root = _iemocap(tmp_path, {"Ses01_impro02": ["Ses01_impro02_F000"]})
    with pytest.raises(ValueError, match="dialog name 'Ses01_impro02' which actor wore"):
        load_iemocap(root)
    with pytest.raises(FileNotFoundError, match="no Session1..Session5"):
        load_iemocap(tmp_path / "Session1")
    with pytest.raises(FileNotFoundError, match="has no Session3"):
        load_iemocap(root, sessions=[3])


@pytest.mark.extra("secure")
def test_iemocap_from_load_corpus_and_the_command_line(tmp_path, capsys):
    from sklearn_headmotion.cli import main

    root = _iemocap(tmp_path / "IEMOCAP_full_release")
    corpus = load_corpus(root, preset="iemocap", frame_rate=25)
    assert list(corpus.speakers) == ["Ses01F", "Ses01F", "Ses01M"]
    with pytest.raises(ValueError, match=r"\['layout', 'recursive'\] do not apply"):
        load_corpus(root, preset="iemocap", layout="flat", recursive=True)
    argv = ["train", "--corpus", str(root), "--preset", "iemocap", "--model", "mean-pose"]
    assert main([*argv, "--frame-rate", "25", "-o", str(tmp_path / "m.skops"), "--quiet"]) == 0
    assert "wrote" in capsys.readouterr().out
