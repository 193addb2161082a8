"""
Streaming head motion for a live avatar
=======================================

A live avatar cannot wait for the end of a sentence. :class:`~sklearn_headmotion.HeadMotionStream`
takes the speech in chunks as it is spoken and returns each pose as soon as it is final:
a fixed look-ahead (here 300 ms) after its time, plus one frame.

This example trains the recommended system (``"natural"``) on the synthetic corpus,
streams one held-out sentence in 20 ms chunks, and draws the streamed poses over the
offline take of the same seed (the whole sentence at once). With the whole sentence
ahead a stream is the offline system exactly; with 300 ms it moves at the same moments
in the same directions, and differs where the model would have read further ahead or
its running loudness statistics are still young (the first second).
"""

# %%
# Train, then stream one held-out sentence in 20 ms chunks.
import matplotlib.pyplot as plt
import numpy as np
from sklearn.utils import Bunch

from sklearn_headmotion import HeadMotionStream, make_talking_head_corpus, train_system

corpus = make_talking_head_corpus(n_utterances=13, duration=(6, 8), random_state=0)
train = Bunch(
    audio=corpus.audio[1:], head=corpus.head[1:], sr=corpus.sr, frame_rate=corpus.frame_rate
)
system = train_system("natural", train)

speech = corpus.audio[0]
chunk = int(0.02 * system.sr)
poses = {}
for lookahead in (0.0, 0.3):
    stream = HeadMotionStream(system, lookahead=lookahead, random_state=7)
    pieces = [stream.push(speech[i : i + chunk]) for i in range(0, len(speech), chunk)]
    poses[lookahead] = np.vstack(pieces + [stream.flush()])
print(f"latency at 300 ms look-ahead: {1000 * (0.3 + 1 / system.frame_rate):.0f} ms")

# %%
# The offline take of the same seed: what a stream with the whole sentence ahead gives.
offline = system.sample(speech, random_state=7)[0]
time = np.arange(len(offline)) / system.frame_rate

fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
for ax, angle, name in zip(axes, (0, 1), ("pitch", "yaw")):
    ax.plot(time, offline[:, angle], color="black", label="offline (whole sentence)")
    ax.plot(time, poses[0.3][:, angle], color="tab:blue", label="streamed, 300 ms look-ahead")
    ax.plot(
        time, poses[0.0][:, angle], color="tab:orange", lw=0.8, label="streamed, no look-ahead"
    )
    ax.set_ylabel(f"{name} (degrees)")
axes[0].legend(loc="upper right", fontsize=8)
axes[1].set_xlabel("time (s)")
fig.suptitle("The same take, streamed in 20 ms chunks and offline")
fig.tight_layout()
plt.show()

# %%
# How far each stream is from the offline take, as a share of the take's own spread.
for lookahead, streamed in poses.items():
    difference = np.sqrt(np.mean((streamed - offline) ** 2)) / offline.std(axis=0).mean()
    print(f"look-ahead {1000 * lookahead:.0f} ms: RMS difference {difference:.2f} of the spread")
