"""
Timing, not direction: when does each system's head move?
=========================================================

Speech tells *when* a head moves, not *which way*: a person's head speed follows the
loudness of the voice, leading it by 150-300 ms. :func:`~sklearn_headmotion.speech_motion_lag`
measures exactly that, as the correlation of the head's speed with the log energy
``lag`` seconds later, over a range of lags. Here it is for the recorded motion and for
four systems, on a small synthetic corpus (calibrated to real recordings: its heads
lead their voices by about 220 ms):

- ``natural`` (:class:`~sklearn_headmotion.TimedMotionRegressor`) predicts the speed
  from the loudness ahead and samples the direction;
- ``energy-timed`` is the rule it has to beat: smooth noise whose speed follows the log
  energy 200 ms ahead;
- ``mlp-context`` regresses the angles (lowest MSE): the direction averages out, and
  with it most of the timing;
- ``random-smooth`` ignores the speech.

The two speech-timed systems follow the loudness far more tightly than a person does
(their peak correlation is well above the recorded motion's): their speed is the
loudness, where a person's also has other causes. That is what the speed synchrony
rewards, and what a rating test may not.

Then three takes of ``natural`` for one sentence: the same timing, each its own way.
"""

# %%
import matplotlib.pyplot as plt
import numpy as np

from sklearn_headmotion import (
    head_speed,
    make_system,
    make_talking_head_corpus,
    speech_motion_lag,
)
from sklearn_headmotion.comparison import split_features, system_label
from sklearn_headmotion.models._loudness import PAPER_ENERGY_COLUMN
from sklearn_headmotion.systems import FRAME_RATE

corpus = make_talking_head_corpus(n_utterances=48, duration=(5.0, 7.0), random_state=0)
data = split_features(corpus)
energy = [x[:, PAPER_ENERGY_COLUMN] for x in data.X_test]

systems = ["natural", "energy-timed", "mlp-context", "random-smooth"]
models = {
    name: make_system(name, random_state=0, quick=True).fit(data.X_train, data.y_train)
    for name in systems
}
profiles = {"recorded motion": speech_motion_lag(data.y_test, energy)}
for name, model in models.items():
    profiles[system_label(name)] = speech_motion_lag(model.predict(data.X_test), energy)

fig, ax = plt.subplots(figsize=(7, 4))
for (label, profile), style in zip(profiles.items(), ["k-", "C3-", "C1--", "C0:", "C7-."]):
    ax.plot(
        profile.lags, profile.correlation, style, label=f"{label} (peak {profile.peak_lag:+.2f} s)"
    )
ax.axvline(0, color="0.8", lw=0.8)
ax.set_xlabel("lag (s): the head's speed against the log energy this much later")
ax.set_ylabel("correlation")
ax.legend(fontsize=8)
fig.tight_layout()

# %%
# Three takes of the same sentence
# --------------------------------
# ``sample`` draws takes that differ in direction and posture but move at the same
# moments: the smoothed speed (below, as :func:`~sklearn_headmotion.head_speed`
# computes it) is the part that the speech predicts.
takes = models["natural"].sample(data.X_test[:1], n_samples=3, random_state=0)[0]
t = np.arange(takes.shape[1]) / FRAME_RATE
fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
for k, take in enumerate(takes):
    top.plot(t, take[:, 1], label=f"take {k}")
    bottom.plot(t, head_speed([take], frame_rate=FRAME_RATE)[0], lw=1)
top.plot(t, data.y_test[0][:, 1], "k", lw=1.5, label="recorded")
top.set_ylabel("yaw (deg)")
top.legend(fontsize=8, ncol=4)
bottom.plot(t, head_speed([data.y_test[0]], frame_rate=FRAME_RATE)[0], "k", lw=1.5)
bottom.set_ylabel("smoothed speed (deg/s)")
bottom.set_xlabel("time (s)")
fig.tight_layout()
plt.show()
