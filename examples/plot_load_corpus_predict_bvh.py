"""
Your own recordings: load a corpus folder, predict a WAV, write BVH
===================================================================

A corpus folder holds ``<id>.wav`` files with ``<id>.csv`` head-pose files (columns
``time_s, pitch_deg, yaw_deg, roll_deg``; OpenFace CSV and BVH are read too). Here such a
folder is written from the synthetic corpus, loaded back with
:func:`~sklearn_headmotion.datasets.load_corpus`, a model is trained, and the head
motion predicted for a new WAV file is written as a BVH animation that Blender or
MotionBuilder can import.
"""

# %%
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import soundfile
from sklearn.pipeline import make_pipeline

from sklearn_headmotion import (
    AudioFeatures,
    DeltaStacker,
    Resampler,
    TrajectoryHMMRegressor,
    make_talking_head_corpus,
)
from sklearn_headmotion.datasets import load_corpus, read_bvh, write_bvh, write_head_csv

folder = Path(tempfile.mkdtemp())
synthetic = make_talking_head_corpus(n_utterances=13, duration=(5, 7), random_state=3)
for uid, audio, head in zip(synthetic.utterance_ids, synthetic.audio, synthetic.head):
    soundfile.write(folder / f"{uid}.wav", audio, synthetic.sr)
    write_head_csv(folder / f"{uid}.csv", head, synthetic.frame_rate)

# %%
# Load the folder. ``center="utterance"`` removes each recording's mean pose (a camera
# offset that speech cannot predict).
corpus = load_corpus(folder, center="utterance")
print(
    len(corpus.audio),
    "utterances at",
    corpus.frame_rate,
    "frame_rate; first offsets:",
    np.round(corpus.offsets[0], 2),
)
y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
model = make_pipeline(
    AudioFeatures(sr=corpus.sr), DeltaStacker(), TrajectoryHMMRegressor(n_states=5, random_state=0)
)
model.fit(corpus.audio[:12], y[:12])

# %%
# Predict the held-out WAV file and write it as BVH at 25 fps.
wav = corpus.files[12][0]
head_100 = model.predict([str(wav)])
head_25 = Resampler(source_rate=100, target_rate=25).fit_transform(head_100)[0]
bvh = folder / "prediction.bvh"
write_bvh(bvh, head_25, frame_rate=25)
angles, frame_rate = read_bvh(bvh)
print(bvh.name, "frames:", len(angles), "at", frame_rate, "frame_rate")
print(bvh.read_text().splitlines()[:6])

t = np.arange(len(angles)) / frame_rate
fig, ax = plt.subplots(figsize=(7, 3))
ax.plot(t, angles)
ax.legend(["pitch", "yaw", "roll"], fontsize=8)
ax.set_xlabel("time (s)")
ax.set_ylabel("degrees")
ax.set_title(f"BVH head rotation predicted for {wav.name}")
fig.tight_layout()
plt.show()
