"""
Dynamic features and frame rates
================================

Head motion is tracked at 25 frames per second while speech features come at 100.
:class:`~sklearn_headmotion.Resampler` brings the head angles to the audio frame rate, and
:class:`~sklearn_headmotion.DeltaStacker` appends the delta and delta-delta features that
the trajectory HMMs model.
"""

# %%
# A nod: the pitch angle dips and returns, sampled at 25 fps.
import matplotlib.pyplot as plt
import numpy as np

from sklearn_headmotion import DeltaStacker, Resampler

t25 = np.arange(50) / 25
pitch = 8.0 * np.exp(-(((t25 - 1.0) / 0.25) ** 2))
head_25 = [np.column_stack([pitch, np.zeros_like(pitch), np.zeros_like(pitch)])]

# %%
# Resample to 100 fps and append the dynamic features.
head_100 = Resampler(source_rate=25, target_rate=100, kind="cubic").fit_transform(head_25)
stacker = DeltaStacker(order=2).fit(head_100)
features = stacker.transform(head_100)[0]
names = stacker.get_feature_names_out(["pitch", "yaw", "roll"])
print(features.shape, list(names[[0, 3, 6]]))

# %%
t100 = np.arange(len(features)) / 100
fig, axes = plt.subplots(3, 1, sharex=True, figsize=(6, 5))
axes[0].plot(t25, pitch, "o", label="25 fps")
for ax, column in zip(axes, [0, 3, 6]):
    ax.plot(t100, features[:, column], label=f"{names[column]} (100 fps)")
    ax.legend(loc="upper right")
axes[-1].set_xlabel("time (s)")
fig.tight_layout()
plt.show()
