"""
The paper's comparison (Table 1)
================================

Trajectory HMMs over three class schemes (with recognized and with true classes), the
BP network, the network with context (lowest MSE) and its natural configuration, random
motion and the mean pose, trained and scored on one split.
``headmotion compare`` runs the same code on the full default corpus (163 sentences,
paper settings); this example uses its quick settings so that the documentation builds
fast, so its figures differ from the README's.
"""

# %%
import matplotlib.pyplot as plt
import numpy as np

from sklearn_headmotion.comparison import PAPER_TABLE, format_table, run_comparison

result = run_comparison(quick=True, n_jobs=1, random_state=0, verbose=0)
print(format_table(result))
print("CCA chance level (unrelated test pairs):", round(result.cca_chance, 3))

# %%
# The paper's CCA against its chance level, and synchrony above chance, which removes
# what unrelated smooth motion reaches.
names = [row["system"] for row in result.rows]
labels = [row["label"] for row in result.rows]
ours_cca = [row["cca"] if row["cca"] is not None else 0.0 for row in result.rows]
synchrony = [row["synchrony"] for row in result.rows]
paper = [PAPER_TABLE.get(n, (np.nan, np.nan))[1] for n in names]
y = np.arange(len(names))
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.5), sharey=True)
ax1.barh(y - 0.2, ours_cca, height=0.4, label="this run")
ax1.barh(y + 0.2, paper, height=0.4, label="paper", color="0.7")
ax1.axvline(result.cca_chance, color="k", ls="--", lw=1, label="chance")
ax1.set_yticks(y, labels, fontsize=8)
ax1.invert_yaxis()
ax1.set_xlabel("CCA (the paper's score)")
ax1.legend(fontsize=8)
ax2.barh(y, synchrony, color="C2")
ax2.axvline(0.0, color="k", lw=1)
ax2.set_xlabel("synchrony above chance")
fig.tight_layout()
plt.show()
