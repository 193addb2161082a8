"""
Watching the motion: animated heads side by side
================================================

Head motion is judged by looking at it. :func:`~sklearn_headmotion.visualization.
render_head_motion` renders angle trajectories as a shaded head, one panel per track,
to MP4 with the speech as its soundtrack (or to a silent GIF);
:func:`~sklearn_headmotion.visualization.head_motion_frames` gives the same frames as
arrays, here animated with matplotlib.

A test sentence of the synthetic corpus: its true motion, the paper's network (trained
briefly, so that the documentation builds fast) and the smooth random baseline.
"""

# %%
import matplotlib.pyplot as plt
from matplotlib.animation import FuncAnimation

from sklearn_headmotion import (
    MLPHeadRegressor,
    RandomHeadRegressor,
    Resampler,
    make_features,
    make_talking_head_corpus,
)
from sklearn_headmotion.visualization import head_motion_frames

corpus = make_talking_head_corpus(n_utterances=16, duration=(4, 5), random_state=0)
X = make_features(sr=corpus.sr).fit_transform(corpus.audio)
y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
mlp = MLPHeadRegressor(max_iter=40, random_state=0).fit(X[1:], y[1:])
smooth = RandomHeadRegressor(strategy="smooth", random_state=0).fit(X[1:], y[1:])

# %%
# The tracks at 12.5 frames/s (every eighth frame of 100), four seconds.
to_video = Resampler(source_rate=100, target_rate=12.5)
tracks = {
    "true": to_video.fit_transform([y[0]])[0][:50],
    "MLP (paper)": to_video.fit_transform(mlp.predict(X[:1]))[0][:50],
    "smooth random": to_video.fit_transform(smooth.predict(X[:1]))[0][:50],
}
frames = list(head_motion_frames(tracks, size=160))

fig, ax = plt.subplots(figsize=(7.2, 2.9))
ax.set_axis_off()
image = ax.imshow(frames[0])
fig.tight_layout(pad=0)


def show(i):
    image.set_data(frames[i])
    return (image,)


animation = FuncAnimation(fig, show, frames=len(frames), interval=80, blit=True)

# %%
# The same as a video file with the sentence's speech, as a user would write it:
#
# .. code-block:: python
#
#     from sklearn_headmotion.visualization import render_head_motion
#     render_head_motion(tracks, "sentence0.mp4", 12.5, audio=corpus.audio[0],
#                        sr=corpus.sr)
#
# or from the command line, for a trained model and a WAV, beside the recorded motion::
#
#     headmotion render --model model.skops --audio speech.wav \
#         --motion speech.csv --title "natural" --title "recorded" -o speech.mp4
