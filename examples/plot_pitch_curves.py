"""
Pitch curves of every system (the paper's Figure 4)
===================================================

The nodding angle of one test sentence: the true curve and the prediction of each
system. HMM systems generate smooth curves from their state statistics (maximum
likelihood parameter generation); the paper's network follows the speech frame by frame
and jitters; the natural configuration moves with a person's amplitude at the moments
the speech's loudness says, in a direction of its own (one take: another seed, another
curve).
"""

# %%
import matplotlib.pyplot as plt
import numpy as np

from sklearn_headmotion.comparison import run_comparison, system_label
from sklearn_headmotion.systems import FRAME_RATE

result = run_comparison(quick=True, random_state=1, verbose=0)
# Results are keyed by system name (``<name>:true-labels`` for the true classes).
systems = [
    "hmm-graf4",
    "hmm-kmeans8:true-labels",
    "mlp-paper",
    "natural",
    "random-smooth",
]
true = result.y_test[0][:, 0]
t = np.arange(len(true)) / FRAME_RATE
fig, axes = plt.subplots(len(systems), 1, sharex=True, sharey=True, figsize=(8, 9))
for ax, name in zip(axes, systems):
    ax.plot(t, true, color="0.3", label="true")
    ax.plot(t, result.predictions[name][0][:, 0], color="C3", label=system_label(name))
    ax.legend(loc="upper right", fontsize=8)
    ax.set_ylabel("pitch (deg)", fontsize=8)
axes[-1].set_xlabel("time (s)")
fig.tight_layout()
plt.show()
