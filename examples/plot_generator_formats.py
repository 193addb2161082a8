"""
One take for every talking-head generator, written and read back
=================================================================

:func:`~sklearn_headmotion.datasets.write_pose` writes head motion in the file each
generator reads (LivePortrait's driving template, AniTalker's and AniPortrait's pose
arrays, StyleTalk's and DreamTalk's and SadTalker's coefficient files), at the rate
that generator reads, and :func:`~sklearn_headmotion.datasets.read_pose` reads any of
them back into the package's angles. Here one take of the built-in ``natural`` model,
for a synthetic sentence, goes through every format: the curves read back lie on the
take (AniPortrait's is relative to its first frame, so it starts at zero).
"""

# %%
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from sklearn_headmotion import make_talking_head_corpus
from sklearn_headmotion.datasets import POSE_FORMATS, read_pose, write_pose
from sklearn_headmotion.systems import load_pretrained

corpus = make_talking_head_corpus(n_utterances=1, duration=(6, 6), random_state=0)
take = load_pretrained("natural").take(corpus.audio[0], frame_rate=25.0)

folder = tempfile.TemporaryDirectory()
files = {
    "liveportrait": "take.pkl",
    "anitalker": "take.npy",
    "aniportrait": "take.npy",
    "styletalk": "take.mat",
    "sadtalker": "take.mat",
}
read_back = {}
for name, file in files.items():
    path = write_pose(Path(folder.name) / name / file, take, 25.0, name)
    read_back[name] = read_pose(path, name)

# %%
# Pitch and yaw of the take and of each file read back, on each file's own time axis.
fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
seconds = np.arange(len(take)) / 25.0
for column, ax, label in ((0, axes[0], "pitch (deg)"), (1, axes[1], "yaw (deg)")):
    ax.plot(seconds, take[:, column], color="k", lw=3, alpha=0.3, label="the take")
    for name, pose in read_back.items():
        times = np.arange(len(pose.angles)) / pose.frame_rate
        ax.plot(times, pose.angles[:, column], lw=1, label=f"{name} ({pose.frame_rate:g}/s)")
    ax.set_ylabel(label)
axes[1].set_xlabel("time (s)")
axes[0].legend(fontsize=7, ncol=2)
fig.tight_layout()
plt.show()

# %%
# What each format holds.
for name in files:
    print(f"{name:13s} {POSE_FORMATS[name].suffix}  {POSE_FORMATS[name].holds}")
folder.cleanup()
