"""
Model selection: GridSearchCV over labeller schemes and hidden sizes
====================================================================

One utterance is one scikit-learn sample, so ``GridSearchCV`` with ``GroupKFold``
splits utterances by speaker, and the ``cca`` and ``mse`` scorers score each held-out
utterance as the paper does. Here: the class scheme of the trajectory HMM, and the
hidden layer size of the BP network, on a three-speaker synthetic corpus.
"""

# %%
import matplotlib.pyplot as plt
from sklearn.model_selection import GridSearchCV, GroupKFold
from sklearn.pipeline import make_pipeline

from sklearn_headmotion import (
    AudioFeatures,
    DeltaStacker,
    HeadMotionLabeller,
    MLPHeadRegressor,
    Resampler,
    TrajectoryHMMRegressor,
    cca_scorer,
    make_talking_head_corpus,
    mse_scorer,
)

corpus = make_talking_head_corpus(n_utterances=30, n_speakers=3, duration=(4, 6), random_state=0)
# Features are computed once; the searches then run on them.
X = DeltaStacker(order=2).fit_transform(AudioFeatures(sr=corpus.sr).fit_transform(corpus.audio))
y = Resampler(source_rate=corpus.frame_rate, target_rate=100).fit_transform(corpus.head)
scoring = {"cca": cca_scorer, "mse": mse_scorer}

# %%
# The class scheme of the trajectory HMM.
hmm_search = GridSearchCV(
    TrajectoryHMMRegressor(n_states=5, max_iter=3, random_state=0),
    {
        "labeller": [
            HeadMotionLabeller(scheme="graf4"),
            HeadMotionLabeller(scheme="fine6"),
            HeadMotionLabeller(scheme="kmeans", n_clusters=4, random_state=0),
        ]
    },
    scoring=scoring,
    refit="mse",
    cv=GroupKFold(n_splits=3),
)
hmm_search.fit(X, y, groups=corpus.speakers)
for params, cca, mse in zip(
    hmm_search.cv_results_["params"],
    hmm_search.cv_results_["mean_test_cca"],
    hmm_search.cv_results_["mean_test_mse"],
):
    print(f"{params['labeller'].scheme:7s} CCA {cca:.3f}  MSE {-mse:.2f}")

# %%
# The hidden layer size of the BP network, inside a pipeline.
mlp_search = GridSearchCV(
    make_pipeline(MLPHeadRegressor(max_iter=200, random_state=0)),
    {"mlpheadregressor__hidden_layer_size": [10, 40, 80]},
    scoring=scoring,
    refit="mse",
    cv=GroupKFold(n_splits=3),
)
mlp_search.fit(X, y, groups=corpus.speakers)
sizes = [p["mlpheadregressor__hidden_layer_size"] for p in mlp_search.cv_results_["params"]]
fig, ax = plt.subplots(figsize=(5, 3))
ax.errorbar(
    sizes,
    -mlp_search.cv_results_["mean_test_mse"],
    yerr=mlp_search.cv_results_["std_test_mse"],
    marker="o",
)
ax.set_xlabel("hidden units")
ax.set_ylabel("MSE (deg$^2$), held-out speakers")
fig.tight_layout()
plt.show()
print("best:", mlp_search.best_params_)
