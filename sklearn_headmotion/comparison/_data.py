"""The comparison's data: folds, every utterance's cached features, the scoring inputs."""

import numpy as np
from sklearn.utils import Bunch

from ..metrics._bootstrap import resampling_indices
from ..models._hmm_engine import column_mean_std
from ..systems import load_pretrained, make_features
from ..systems._corpus_cache import cache_corpus, cache_summary
from ._folds import comparison_folds

__all__ = ["comparison_data", "scoring_inputs"]


def comparison_data(corpus, *, evaluation, folds, builtin, cache, n_jobs, random_state, verbose=0):
    """The folds, the scored utterances, and every utterance's cached features and motion.

    Each utterance is computed once, on the workers, into the feature cache ``cache``
    (:func:`~sklearn_headmotion.systems.cache_corpus`); what comes back refers to the
    cache's files, memory-mapped when read, so that the comparison's tasks carry file
    names and utterance indices, never the corpus.

    Returns
    -------
    Bunch
        ``X``, ``y`` (every utterance, 100 frames/s), ``X_builtin`` (the built-in
        model's own features where they differ from ``X``, else None), ``onsets`` (each
        utterance's speech onsets), ``cache`` (the folder and how many utterances were
        computed and reused) and the fields of
        :func:`~sklearn_headmotion.comparison.comparison_folds`.
    """
    data = comparison_folds(corpus, evaluation=evaluation, folds=folds, random_state=random_state)
    builtin = load_pretrained("natural") if builtin else None
    cached = cache_corpus(corpus, cache, builtin=builtin, n_jobs=n_jobs, verbose=verbose)
    data.X, data.y, data.X_builtin = cached.X, cached.y, cached.X_builtin
    data.onsets, data.cache = cached.onsets, cache_summary(cached)
    return data


def scoring_inputs(corpus, data, *, evaluation, n_resamples, random_state):
    """What every system's figures need: the MSE scale, the resamples, the timing inputs.

    The bootstrap resamples are drawn once, from ``random_state``, and shared by every
    system: the paired differences pair the same resamples, whatever ran where. They
    resample speakers where three or more are scored, utterances otherwise.
    """
    names = list(make_features(sr=corpus.sr).steps[0][1].get_feature_names_out())
    scored = data.scored
    # The cache's pack and the utterances' bounds: a task reads the motion itself.
    y = data.y.subset(scored)
    column = names.index("log_energy")
    energy = [np.array(data.X[i][:, column]) for i in scored]
    onsets = [data.onsets[i] for i in scored]
    # The split standardises by its training motion; cross-validation by every
    # utterance's, the same scale for every fold.
    scale_from = data.folds[0][0] if evaluation == "split" else scored
    speakers = np.asarray(corpus.speakers)[scored]
    return Bunch(
        y=y,
        # Two passes over the utterances, without a copy of their frames.
        scale=column_mean_std(lambda: (data.y[i] for i in scale_from))[1],
        indices=resampling_indices(
            len(scored), n_resamples, random_state, groups=speakers if data.clustered else None
        ),
        timing=(onsets, energy),
    )
