"""How a comparison splits its corpus: the paper's one split, or cross-validation.

The paper's single split of 163 sentences (133/30) is right for its own corpus and for
the embedded one; on a researcher's corpus a single split scores a handful of
recordings, so a comparison on a given corpus is cross-validated, as researchers report
it (:func:`comparison_folds`):

- three or more speakers: folds of whole speakers (``GroupKFold``, or one speaker per
  fold), so that no test speaker is ever trained on;
- one or two speakers: folds of contiguous utterances (``KFold`` without shuffling, in
  the corpus's order), since neighbouring sentences share a session.

Every utterance is then predicted exactly once, by models that never saw it. Intervals
resample speakers where three or more are scored (:data:`MIN_CLUSTERS`), utterances
otherwise.
"""

from numbers import Integral

import numpy as np
from sklearn.model_selection import GroupKFold, KFold, LeaveOneGroupOut
from sklearn.utils import Bunch

from .._compat import Interval, StrOptions, validate_params

__all__ = ["DEFAULT_FOLDS", "MIN_CLUSTERS", "comparison_folds", "split_corpus"]

#: Folds of a cross-validated comparison unless told otherwise.
DEFAULT_FOLDS = 5
#: Speakers needed for folds grouped by speaker and for intervals over speakers.
MIN_CLUSTERS = 3
# Test share of the paper's split: 30 of 163 sentences.
_TEST_SHARE = 30 / 163


@validate_params(
    {"corpus": [Bunch], "random_state": ["random_state"]}, prefer_skip_nested_validation=True
)
def split_corpus(corpus, random_state=0):
    """Train and test utterance indices: the paper's fixed split, or by speaker.

    With one speaker the last ``round(n * 30 / 163)`` utterances (at least two) are the
    test set (for the default corpus: utterances 133-162, the paper's 133/30 split). With
    several speakers, whole speakers are held out (about the same share of utterances),
    so no test speaker is seen in training.

    Parameters
    ----------
    corpus : Bunch
        With ``audio`` and ``speakers``.
    random_state : int, default=0
        Seeds the speaker split.

    Returns
    -------
    train, test : ndarray of int
        Utterance indices.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.utils import Bunch
    >>> from sklearn_headmotion.comparison import split_corpus
    >>> speakers = np.array(["ann", "bob", "cy", "dee"] * 3)  # 12 utterances
    >>> train, test = split_corpus(Bunch(audio=[None] * 12, speakers=speakers))
    >>> sorted(set(speakers[train]) & set(speakers[test]))  # no test speaker trains
    []
    """
    from sklearn.model_selection import GroupShuffleSplit

    n = len(corpus.audio)
    if n < 6:
        raise ValueError(
            f"The corpus has {n} utterances; a train/test split needs at least 6 "
            "(two to test, with intervals over them, and four to train): cross-validate "
            "instead (evaluation='cross-validation')."
        )
    speakers = np.asarray(corpus.speakers)
    if len(np.unique(speakers)) == 1:
        n_test = max(2, int(round(n * _TEST_SHARE)))
        return np.arange(n - n_test), np.arange(n - n_test, n)
    splitter = GroupShuffleSplit(n_splits=1, test_size=_TEST_SHARE, random_state=random_state)
    train, test = next(splitter.split(np.zeros(n), groups=speakers))
    return np.sort(train), np.sort(test)


def _fold_count(folds, units, what):
    """The number of folds: ``folds`` (None: the default, at most ``units``)."""
    if folds is None:
        return min(DEFAULT_FOLDS, units)
    if folds > units:
        raise ValueError(
            f"{folds} folds need at least {folds} {what}; the corpus has {units}. Give at "
            f"most {units} folds."
        )
    return folds


@validate_params(
    {
        "corpus": [Bunch],
        "evaluation": [StrOptions({"split", "cross-validation"})],
        "folds": [Interval(Integral, 2, None, closed="left"), StrOptions({"speakers"}), None],
        "random_state": ["random_state"],
    },
    prefer_skip_nested_validation=True,
)
def comparison_folds(corpus, *, evaluation="cross-validation", folds=None, random_state=0):
    """The folds of a comparison: who trains, who is scored, how intervals resample.

    Parameters
    ----------
    corpus : Bunch
        With ``audio`` and ``speakers``.
    evaluation : {"cross-validation", "split"}, default="cross-validation"
        ``"split"``: the one train/test split of :func:`split_corpus`.
        ``"cross-validation"``: folds grouped by speaker with three or more speakers,
        folds of contiguous utterances otherwise; every utterance is scored once.
    folds : int >= 2, "speakers" or None, default=None
        The number of folds (None: 5, or one per utterance or speaker where there are
        fewer); ``"speakers"``: one fold per speaker (leave-one-speaker-out, three or
        more speakers).
    random_state : int, default=0
        Seeds the speaker split of ``"split"`` (the folds themselves are not random).

    Returns
    -------
    Bunch
        ``folds`` (list of (train, test) index arrays), ``scored`` (the indices of the
        scored utterances, sorted), ``fold_of`` (the fold of each scored utterance),
        ``grouped`` (folds of whole speakers), ``clustered`` (intervals resample the
        speakers) and ``description`` (one sentence for the report).

    Raises
    ------
    ValueError
        Too few utterances or speakers for the folds asked for (the message names the
        corpus's size and the folds).

    Examples
    --------
    >>> from sklearn_headmotion import make_talking_head_corpus as make_corpus
    >>> corpus = make_corpus(n_utterances=6, n_speakers=3, duration=(2, 3), random_state=0)
    >>> from sklearn_headmotion.comparison import comparison_folds
    >>> folds = comparison_folds(corpus)
    >>> len(folds.folds), folds.grouped
    (3, True)
    >>> folds.description
    '3-fold cross-validation grouped by speaker (no test speaker is ever trained on)'
    """
    n = len(corpus.audio)
    speakers = np.asarray(corpus.speakers)
    n_speakers = len(np.unique(speakers))
    if evaluation == "split":
        train, test = split_corpus(corpus, random_state=random_state)
        splits = [(train, test)]
        grouped = n_speakers > 1
        description = (
            f"one train/test split ({len(train)} utterances for training, {len(test)} for "
            "testing" + (", whole speakers held out)" if grouped else ", the last ones)")
        )
    elif n_speakers >= MIN_CLUSTERS:
        if folds == "speakers":
            splits = list(LeaveOneGroupOut().split(np.zeros(n), groups=speakers))
            description = f"leave-one-speaker-out cross-validation ({n_speakers} folds)"
        else:
            k = _fold_count(folds, n_speakers, "speakers")
            splits = list(GroupKFold(n_splits=k).split(np.zeros(n), groups=speakers))
            description = (
                f"{k}-fold cross-validation grouped by speaker (no test speaker is ever "
                "trained on)"
            )
        grouped = True
    else:
        if folds == "speakers":
            raise ValueError(
                f"Folds of one speaker each need at least {MIN_CLUSTERS} speakers; the corpus "
                f"has {n_speakers} ({n} utterances). Give a number of folds instead."
            )
        if n < 3:
            raise ValueError(
                f"The corpus has {n} utterance(s); cross-validation needs at least 3 (two to "
                "train on in every fold)."
            )
        k = _fold_count(folds, n, "utterances")
        splits = list(KFold(n_splits=k).split(np.zeros(n)))
        grouped = False
        description = (
            f"{k}-fold cross-validation over contiguous utterances ({n_speakers} "
            f"speaker{'s' if n_speakers > 1 else ''}: neighbouring sentences stay together)"
        )
    splits = [(np.sort(train), np.sort(test)) for train, test in splits]
    scored = np.sort(np.concatenate([test for _, test in splits]))
    fold_of = np.empty(n, dtype=int)
    for k, (_, test) in enumerate(splits):
        fold_of[test] = k
    clustered = len(np.unique(speakers[scored])) >= MIN_CLUSTERS
    return Bunch(
        folds=splits,
        scored=scored,
        fold_of=fold_of[scored],
        grouped=grouped,
        clustered=clustered,
        description=description,
    )
