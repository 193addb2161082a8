"""Build the reference population of real people shipped for truth-free scoring.

Reads the real development clips (``../shared/data/real_dev``: 20 clips of 14 speakers,
head pose tracked from their videos by MediaPipe's face mesh and a rigid fit, each
clip's mean pose removed), brings them to 25 frames/s, takes the log energy of each
clip's own speech under every frame, and writes their pooled statistics to
``sklearn_headmotion/metrics/data/reference_population.json``: the velocity spectrum,
the speed histogram and the population's own truth-free figures. Nothing per frame is
written. A test checks that the shipped file is what this script gives, where the clips
are.

Run: ``python scripts/build_reference_population.py [REAL_DEV_FOLDER]``
"""

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TARGET = ROOT / "sklearn_headmotion" / "metrics" / "data" / "reference_population.json"
#: The rate every figure is computed at (most clips' own).
FRAME_RATE = 25.0
SOURCE = (
    "the 20 real development clips of 14 speakers (13 HDTF-style clips of 13 speakers, "
    "7 clips of one news anchor), head pose tracked from their videos by MediaPipe's face "
    "mesh and a rigid fit of its canonical face, each clip's mean pose removed, at 25 "
    "frames/s; scripts/build_reference_population.py"
)


def build(folder):
    """The population's statistics as a JSON-ready dict."""
    from sklearn_headmotion import load_corpus
    from sklearn_headmotion.features import speech_energy
    from sklearn_headmotion.metrics import reference_population

    head, energy = [], []
    for part in ("hdtf_clips", "cnn_anchor"):
        corpus = load_corpus(Path(folder) / part, frame_rate=FRAME_RATE, center="utterance")
        head += corpus.head
        energy += [
            speech_energy(a, corpus.sr, FRAME_RATE, len(h))
            for a, h in zip(corpus.audio, corpus.head)
        ]
    population = reference_population(head, energy, frame_rate=FRAME_RATE, source=SOURCE)
    stored = {}
    for key, value in population.items():
        if key == "speed_edges":
            value = value[:-1]  # the last edge is infinite; the reader adds it back
        if isinstance(value, np.ndarray):
            value = np.round(value, 10).tolist()
        stored[key] = value
    stored["figures"] = {k: round(v, 10) for k, v in stored["figures"].items()}
    return stored


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else ROOT.parent / "shared" / "data" / "real_dev"
    TARGET.parent.mkdir(parents=True, exist_ok=True)
    TARGET.write_text(json.dumps(build(folder), indent=1) + "\n")
    print(f"wrote {TARGET}")


if __name__ == "__main__":
    main()
