"""
Head-motion classes: the labeller's segmentation
================================================

The trajectory HMMs model each class of head motion separately, so the training motion
is first cut into classes. :class:`~sklearn_headmotion.HeadMotionLabeller` implements
Graf et al.'s four patterns (graf4), six finer classes (fine6) and K-means postures as
explicit rules. Here the graf4 segmentation of a synthetic sentence is drawn over its
trajectory, with the true patterns the corpus recorded.
"""

# %%
import matplotlib.pyplot as plt
import numpy as np

from sklearn_headmotion import HeadMotionLabeller, Resampler, make_talking_head_corpus
from sklearn_headmotion.labelling import runs

corpus = make_talking_head_corpus(n_utterances=20, random_state=1)
head = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
true = Resampler(source_rate=corpus.frame_rate, target_rate=100, kind="nearest").fit_transform(
    corpus.patterns.graf4.labels
)
labeller = HeadMotionLabeller(scheme="graf4").fit(head)
print("speed thresholds (deg/s):", np.round(labeller.speed_thresholds_, 1))
labels = labeller.transform(head)
agreement = np.mean(np.concatenate(labels) == np.concatenate(true))
print(f"frame agreement with the true patterns: {agreement:.1%}")

# %%
# Segments of the first sentence: colored bands are the movement classes (P is left
# blank).
colours = {"V": "C0", "S": "C1", "/": "C2"}
t = np.arange(len(head[0])) / 100
fig, axes = plt.subplots(2, 1, sharex=True, sharey=True, figsize=(9, 5))
for ax, lab, title in [(axes[0], labels[0], "labeller"), (axes[1], true[0], "true patterns")]:
    ax.plot(t, head[0], lw=1)
    top = head[0].max()
    for start, end, k in runs(lab):
        name = labeller.classes_[k]
        if name in colours:
            ax.axvspan(t[start], t[end - 1], color=colours[name], alpha=0.25)
            ax.text(t[start], top, name, fontsize=8)
    ax.set_title(title, fontsize=10)
    ax.set_ylabel("angle (deg)")
axes[0].legend(["pitch", "yaw", "roll"], loc="lower right", fontsize=8)
axes[-1].set_xlabel("time (s)")
fig.tight_layout()
plt.show()
