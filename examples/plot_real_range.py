"""
Inside, below or above real people: a system's motion beside the human range
============================================================================

:func:`~sklearn_headmotion.comparison.truth_free_scores` scores head motion on its own
speech and says, for each figure, whether the system is inside, below or above the range
of real people (one value per speaker of the reference population, their 5th to 95th
percentile), and whether its whole 95% interval is there too. Real people were measured
through the video tracker, so a pose file is also scored as the tracker would have
measured it (:func:`~sklearn_headmotion.metrics.as_tracked`). Here the built-in
``natural`` model speaks synthetic sentences, beside the same motion halved and frozen;
the figure draws each system among the real speakers.
"""

# %%
import matplotlib.pyplot as plt
import numpy as np

from sklearn_headmotion import make_talking_head_corpus
from sklearn_headmotion.comparison import truth_free_scores
from sklearn_headmotion.metrics import as_tracked, reference_population
from sklearn_headmotion.systems import load_pretrained
from sklearn_headmotion.visualization import CouplingAmplitudeDisplay

corpus = make_talking_head_corpus(n_utterances=8, duration=(5, 7), random_state=0)
natural = load_pretrained("natural")
takes = [natural.take(audio, frame_rate=25.0) for audio in corpus.audio]
motion = {
    "natural": takes,
    "natural as tracked": as_tracked(takes, frame_rate=25.0, random_state=0),
    "natural halved": [t / 2 for t in takes],
    "frozen": [np.zeros_like(t) for t in takes],
}
result = truth_free_scores(
    motion,
    {name: corpus.audio for name in motion},
    frame_rate=25.0,
    sr=corpus.sr,
    n_resamples=200,
    random_state=0,
)

# %%
# The verdicts: bold in the reports (here a star) when the whole interval agrees.
population = reference_population()
for figure in ("coupling", "amplitude", "mean_frequency", "stillness"):
    real = population.range[figure]
    print(f"{figure}: real people {real['low']:.2f} to {real['high']:.2f} ({real['kind']})")
    for row in result.rows:
        verdict = row["verdicts"][figure]
        position = verdict["position"] or "undefined"  # a frozen head has no rhythm
        sure = "*" if verdict["whole_interval"] else ""
        print(f"    {row['system']:20s} {row[figure]:6.2f}  {position}{sure}")

# %%
# Each system with its intervals among the real speakers (grey), their range (dashed)
# and their median (+).
CouplingAmplitudeDisplay.from_scores(result).plot()
plt.show()
