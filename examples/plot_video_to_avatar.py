"""
From a talking video to a BVH for an avatar
===========================================

A video of your speaker is enough to train on: :func:`~sklearn_headmotion.datasets.
extract_corpus` tracks the head in every frame (MediaPipe's face mesh and a rigid fit of
its canonical face), takes the speech, cuts the recording at pauses into utterances and
writes a corpus folder; :func:`~sklearn_headmotion.datasets.load_corpus` reads it back
for any pipeline of the package, and the trained model writes BVH for an avatar.

The video here is built from a 4-second clip of the MEAD corpus (MIT licence, in the
package's test data) played back and forth, with two CMU ARCTIC sentences as its speech
and a second without a face in the middle: far too little to learn from, but every step
is the one you would run on hours of your own videos. Needs the ``video`` extra: a
documentation built without it shows this example without running it, so no output
appears below.
"""

# %%
import tempfile
from pathlib import Path

import av
import matplotlib.pyplot as plt
import numpy as np
import soundfile

from sklearn_headmotion import make_features, make_system
from sklearn_headmotion.datasets import extract_corpus, load_corpus, write_bvh
from sklearn_headmotion.features import Resampler
from sklearn_headmotion.visualization import write_video

data = Path("..", "tests", "data")  # run from examples/, as the gallery does
work = Path(tempfile.mkdtemp())
with av.open(str(data / "W011_front_neutral_level1_001.mp4")) as container:
    clip = [frame.to_ndarray(format="rgb24") for frame in container.decode(video=0)]
clip = clip + clip[::-1]
frames = clip * 2 + [np.zeros_like(clip[0])] * 25 + clip * 2  # 1 s without a face
speech = [soundfile.read(data / f"arctic_a000{k}.wav", dtype="float32")[0] for k in (7, 9)]
sr = 16000
audio = np.zeros(len(frames) * sr // 25, np.float32)
for start, k in ((0.3, 0), (4.6, 1), (9.4, 0), (17.0, 1), (21.4, 0)):
    audio[int(start * sr) : int(start * sr) + len(speech[k])] = speech[k]
video = work / "talk.mp4"
write_video(video, frames, 25, audio=audio, sr=sr)

# %%
# Extract: one utterance per stretch of speech between pauses, the faceless second left
# out.
(report,) = extract_corpus([video], work / "corpus", split_at_pauses=True)
print(report)
corpus = load_corpus(work / "corpus")
print(corpus.utterance_ids, [round(len(h) / corpus.frame_rate, 1) for h in corpus.head])

# %%
# Train the natural configuration on the extracted utterances (features at 100
# frames/s, so the head motion is resampled to it) and write its prediction for one
# sentence as BVH.
X = make_features(sr=corpus.sr).fit_transform(corpus.audio)
y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
model = make_system("natural", random_state=0)
model.fit(X[1:], y[1:])
predicted = model.predict(X[:1])[0]
write_bvh(work / "predicted.bvh", predicted, 100)
print((work / "predicted.bvh").read_text().splitlines()[:3])

# %%
# The tracked head of the first utterance and the prediction from its speech alone.
t_true = np.arange(len(y[0])) / 100
fig, axes = plt.subplots(3, 1, figsize=(8, 5), sharex=True)
for d, (ax, name) in enumerate(zip(axes, ("pitch", "yaw", "roll"))):
    ax.plot(t_true, y[0][:, d], label="tracked from the video")
    ax.plot(t_true[: len(predicted)], predicted[:, d], label="predicted from the speech")
    ax.set_ylabel(f"{name} (deg)")
axes[0].legend(fontsize=8)
axes[-1].set_xlabel("time (s)")
fig.tight_layout()
plt.show()
