"""The talking-head generators' formats: read back, rotations, templates, safety and speed.

Prints, each with met / not met:

- every writable format read back: the largest difference from the written angles
  (at most 1e-4 degrees) at the same number of frames;
- LivePortrait: every written ``R`` a rotation (orthonormal, determinant 1, within
  1e-5); with a template, every other field equal to the template's; each of
  LivePortrait's example templates read, and ``shake_face.pkl``'s yaw spread at least 3x
  its pitch and roll spreads (where the examples are on this machine);
- a crafted ``.pkl`` whose payload would write a file: refused, nothing written;
- ``headmotion predict natural`` of 10 s of speech into each format, in a fresh process
  as a user runs it: under 5 s (the baseline, the same command writing the package's
  CSV, is printed beside).

Run: ``python benchmarks/bench_generator_formats.py`` (about a minute; ``--quick``: 2 s
of speech).
"""

import pickle
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import soundfile
from _bench import benchmark_parser, quick_note, verdict

from sklearn_headmotion import make_talking_head_corpus
from sklearn_headmotion.datasets import POSE_FORMATS, read_pose, write_pose
from sklearn_headmotion.exceptions import PoseFileError

EXAMPLES = Path(__file__).resolve().parents[2] / "shared" / "data" / "generator_formats"
TARGET_DEGREES = 1e-4
TARGET_ROTATION = 1e-5
TARGET_SECONDS = 5.0
#: The file each format that is both written and read is written to.
FILES = {n: f"take{f.suffix}" for n, f in POSE_FORMATS.items() if f.read and f.write}


def _motion(n_frames, seed=0):
    steps = np.random.default_rng(seed).normal(0.0, 0.8, (n_frames, 3))
    steps[0] = 0.0
    return np.cumsum(steps, axis=0)


def read_back(folder):
    worst = 0.0
    for name, file in FILES.items():
        rate = POSE_FORMATS[name].frame_rate or 25.0
        head = _motion(300)
        pose = read_pose(write_pose(folder / name / file, head, rate, name), name)
        same_length = pose.angles.shape == head.shape
        error = float(np.abs(pose.angles - head).max()) if same_length else np.inf
        worst = max(worst, error)
        print(f"  {name:13s} {len(pose.angles)} frames, largest difference {error:.1e} degrees")
    print(
        f"every writable format read back: largest difference {worst:.1e} degrees "
        f"(at most {TARGET_DEGREES:g}, same frames): {verdict(worst <= TARGET_DEGREES)}"
    )


def liveportrait(folder):
    path = write_pose(folder / "lp.pkl", _motion(300) * 3, 25.0)
    with open(path, "rb") as handle:  # the package's own file
        matrices = np.concatenate([f["R"] for f in pickle.load(handle)["motion"]]).astype(float)
    orthonormal = np.abs(matrices @ np.transpose(matrices, (0, 2, 1)) - np.eye(3)).max()
    determinant = np.abs(np.linalg.det(matrices) - 1.0).max()
    worst = max(orthonormal, determinant)
    print(
        f"LivePortrait R: largest departure from a rotation {worst:.1e} (at most "
        f"{TARGET_ROTATION:g}): {verdict(worst <= TARGET_ROTATION)}"
    )
    if not EXAMPLES.is_dir():
        print("LivePortrait's example templates: not measured (not on this machine)")
        return
    template = EXAMPLES / "liveportrait" / "d8.pkl"
    with open(template, "rb") as handle:
        original = pickle.load(handle)
    written = write_pose(
        folder / "mine.pkl", _motion(original["n_frames"]), 30.0, template=template
    )
    with open(written, "rb") as handle:
        mine = pickle.load(handle)
    kept = all(
        np.array_equal(a[k], b[k])
        for a, b in zip(mine["motion"], original["motion"])
        for k in b
        if k != "R_d"
    ) and all(
        np.array_equal(x, y)
        for k in ("c_d_eyes_lst", "c_d_lip_lst")
        for x, y in zip(mine[k], original[k])
    )
    print(f"LivePortrait with a template: every other field equal: {verdict(kept)}")
    names = sorted(p.name for p in (EXAMPLES / "liveportrait").glob("*.pkl"))
    read = [n for n in names if len(read_pose(EXAMPLES / "liveportrait" / n).angles)]
    print(
        f"LivePortrait's example templates read: {len(read)} of {len(names)}: "
        f"{verdict(len(read) == len(names))}"
    )
    pitch, yaw, roll = read_pose(EXAMPLES / "liveportrait" / "shake_face.pkl").angles.std(axis=0)
    ratio = yaw / max(pitch, roll)
    print(
        f"shake_face.pkl: yaw spread {yaw:.2f}, pitch {pitch:.2f}, roll {roll:.2f} degrees: "
        f"{ratio:.1f}x (at least 3x): {verdict(ratio >= 3)}"
    )


class _WritesAFile:
    def __init__(self, path):
        self.path = path

    def __reduce__(self):
        return (open, (str(self.path), "w"))


def crafted_pickle(folder):
    victim = folder / "written_by_the_payload.txt"
    crafted = folder / "crafted.pkl"
    crafted.write_bytes(pickle.dumps({"n_frames": 1, "motion": [_WritesAFile(victim)]}))
    try:
        read_pose(crafted)
        refused = False
    except PoseFileError as err:
        refused = "crafted.pkl" in str(err)
    print(
        f"a crafted .pkl: refused with its name {refused}, nothing written "
        f"{not victim.exists()}: {verdict(refused and not victim.exists())}"
    )


def _speech(folder, seconds):
    corpus = make_talking_head_corpus(n_utterances=1, duration=(seconds, seconds), random_state=0)
    path = folder / "speech.wav"
    soundfile.write(path, corpus.audio[0], corpus.sr)
    return path


def predict_speed(folder, seconds):
    speech = _speech(folder, seconds)
    timings = {}
    for name in ("csv", *[n for n in FILES if n not in ("csv", "bvh")]):
        out = folder / "predicted" / name / FILES[name]
        argv = [sys.executable, "-m", "sklearn_headmotion.cli", "predict", "natural", str(speech)]
        start = time.perf_counter()
        subprocess.run(
            [*argv, "-o", str(out), "--format", name, "--quiet"],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        timings[name] = time.perf_counter() - start
        print(f"  predict natural, {seconds:g} s of speech -> {name}: {timings[name]:.2f} s")
    slowest = max(timings, key=timings.get)
    print(
        f"predict natural of {seconds:g} s into each format: slowest {slowest} "
        f"{timings[slowest]:.2f} s (the CSV baseline {timings['csv']:.2f} s; target under "
        f"{TARGET_SECONDS:g} s): {verdict(timings[slowest] < TARGET_SECONDS)}"
    )


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        read_back(folder)
        liveportrait(folder)
        crafted_pickle(folder)
        predict_speed(folder, 2.0 if args.quick else 10.0)


if __name__ == "__main__":
    main()
