"""Build the reference population of real people shipped for truth-free scoring.

Reads every real development recording (``../shared/data/real_dev``: clips with head
pose tracked from their videos by MediaPipe's face mesh and a rigid fit; and
``../shared/data/real_dev_videos``: real talking videos, tracked here by the package's
own tracker, cut at pauses, those already among the clips left out), each clip's mean
pose removed, at 25 frames/s; takes the log energy of each clip's own speech under every
frame; and writes their statistics to
``sklearn_headmotion/metrics/data/reference_population.json``: the pooled velocity
spectrum and speed histogram, the population's own truth-free figures, each speaker's
figures (their clips pooled) and the speakers' range of each figure. Nothing per frame
is written. A test checks that the shipped file is what this script gives, where the
recordings are.

Needs the ``video`` extra. Run:
``python scripts/build_reference_population.py [REAL_DEV_FOLDER [VIDEOS_FOLDER]]``
"""

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TARGET = ROOT / "sklearn_headmotion" / "metrics" / "data" / "reference_population.json"
SHARED = ROOT.parent / "shared" / "data"
#: The rate every figure is computed at (most recordings' own).
FRAME_RATE = 25.0


def _source(data):
    folders = data["folders"]
    return (
        f"{data['clips']} real development clips of {data['speakers']} speakers, "
        f"{data['seconds']:g} s: {folders['hdtf_clips']} HDTF-style clips of as many "
        f"speakers and {folders['cnn_anchor']} clips of one news anchor (head pose "
        "tracked from their videos by MediaPipe's face mesh and a rigid fit of its "
        f"canonical face), and {folders.get('videos', 0)} clips cut at pauses from "
        f"{data.get('videos_tracked', 0)} real talking videos of as many speakers, "
        "tracked by the package's own tracker; each clip's mean pose removed, at 25 "
        "frames/s; scripts/build_reference_population.py"
    )


def _rounded(value):
    if isinstance(value, float):
        return None if np.isnan(value) else round(value, 10)
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    if isinstance(value, np.ndarray):
        return np.round(value, 10).tolist()
    return value


def build(real_dev, videos):
    """The population's statistics as a JSON-ready dict."""
    from sklearn_headmotion.datasets._development import load_development_recordings
    from sklearn_headmotion.features import speech_energy
    from sklearn_headmotion.metrics import reference_population

    corpus = load_development_recordings(real_dev, videos, frame_rate=FRAME_RATE)
    energy = [
        speech_energy(a, corpus.sr, FRAME_RATE, len(h)) for a, h in zip(corpus.audio, corpus.head)
    ]
    population = reference_population(
        corpus.head,
        energy,
        frame_rate=FRAME_RATE,
        speakers=corpus.speakers,
        source=_source(corpus.data),
    )
    population.speed_edges = population.speed_edges[:-1]  # infinite; the reader adds it
    return {key: _rounded(value) for key, value in population.items()}


def main():
    real_dev = sys.argv[1] if len(sys.argv) > 1 else SHARED / "real_dev"
    videos = sys.argv[2] if len(sys.argv) > 2 else SHARED / "real_dev_videos"
    document = build(real_dev, videos)
    TARGET.parent.mkdir(parents=True, exist_ok=True)
    TARGET.write_text(json.dumps(document, indent=1) + "\n")
    print(f"wrote {TARGET}")
    for name, real in document["range"].items():
        print(f"  {name}: median {real['median']:.3f}, {real['low']:.3f}-{real['high']:.3f} "
              f"({real['kind']})")  # fmt: skip


if __name__ == "__main__":
    main()
