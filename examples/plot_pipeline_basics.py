"""
Pipeline basics: from speech to head motion
===========================================

A sequence collection is a list with one array per utterance. This example builds the
paper's front end (smoothed MFCC, energy and F0 with deltas: 42 dimensions at 100
frames/s), trains the BP network on a small synthetic corpus and draws its prediction
for a test sentence.
"""

# %%
# A small synthetic corpus: speech-like audio at 16 kHz and head motion at 25 fps.
import matplotlib.pyplot as plt
import numpy as np
from sklearn.pipeline import make_pipeline

from sklearn_headmotion import (
    AudioFeatures,
    DeltaStacker,
    MLPHeadRegressor,
    Resampler,
    canonical_correlation,
    make_talking_head_corpus,
    sequence_mse,
)

corpus = make_talking_head_corpus(n_utterances=24, duration=(5, 8), random_state=0)
print(len(corpus.audio), "utterances;", corpus.head[0].shape, "head frames in the first")

# %%
# Head motion comes at 25 fps; the features at 100 frames/s. Resample the targets.
y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
model = make_pipeline(
    AudioFeatures(sr=corpus.sr),
    DeltaStacker(order=2),
    MLPHeadRegressor(hidden_layer_size=40, max_iter=300, random_state=0),
)
model.fit(corpus.audio[:20], y[:20])
pred = model.predict(corpus.audio[20:])
print(
    "test CCA",
    round(canonical_correlation(y[20:], pred), 3),
    "MSE (deg^2)",
    round(sequence_mse(y[20:], pred), 2),
)

# %%
# The three angles of the first test sentence.
t = np.arange(len(y[20])) / 100
fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 5))
for ax, k, name in zip(axes, range(3), ["pitch", "yaw", "roll"]):
    ax.plot(t, y[20][:, k], color="0.3", label="true")
    ax.plot(t, pred[0][:, k], color="C3", label="MLP")
    ax.set_ylabel(f"{name} (deg)")
axes[0].legend(loc="upper right")
axes[-1].set_xlabel("time (s)")
fig.tight_layout()
plt.show()
