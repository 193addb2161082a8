"""What the named systems are called and what they are, without building any.

The command line's ``--help`` lists the systems; this module holds that list with no
import of scikit-learn or of the models, so that ``--help`` starts at once. How each
system is built is in ``_registry``.
"""

__all__ = [
    "DEFAULT_TAKE_SEED",
    "GLOBAL_VARIANCE_TWINS",
    "NAMED_SYSTEMS",
    "PAPER_MOS",
    "PAPER_TABLE2_SYSTEMS",
    "SYSTEMS",
    "describe_systems",
]

#: The seed of the take shown when none is given (``TrainedSystem.take``): the same
#: speech gives the same take in ``predict``, ``stream``, ``render`` and ``score``.
DEFAULT_TAKE_SEED = 0

#: ``(name, label in reports, one-line description)`` of every named system, in the
#: order of the reports.
NAMED_SYSTEMS = (
    ("hmm-graf4", "graf4", "trajectory HMMs over Graf et al.'s classes (paper)"),
    ("hmm-fine6", "fine6", "trajectory HMMs over the finer hand-label classes"),
    ("hmm-kmeans8", "kmeans8", "trajectory HMMs over 8 K-means postures"),
    (
        "hmm-graf4-gv",
        "graf4 + GV",
        "hmm-graf4 generating with global variance (HTS): a person's amplitude",
    ),
    ("hmm-fine6-gv", "fine6 + GV", "hmm-fine6 generating with global variance (HTS)"),
    ("hmm-kmeans8-gv", "kmeans8 + GV", "hmm-kmeans8 generating with global variance (HTS)"),
    ("mlp-paper", "MLP (paper)", "the paper's BP network: 80 tanh units, SCG"),
    (
        "mlp-context",
        "MLP + context (lowest MSE)",
        "the network with +-250 ms of context (12 principal components of the features), "
        "predicting angles and their deltas, trajectory by MLPG, trained by mini-batches "
        "(Adam): the lowest MSE",
    ),
    (
        "mlp-context-gv",
        "MLP + context + GV",
        "mlp-context generating its trajectory with global variance (HTS)",
    ),
    (
        "natural",
        "natural (speech-timed)",
        "speed predicted from the voice's loudness up to 400 ms ahead, direction and "
        "posture sampled: moves when the speech says so, with a person's amplitude, for "
        "avatars",
    ),
    ("random-uniform", "random (uniform)", "uniform within the training range"),
    ("random-smooth", "random (smooth)", "AR(1) motion with the training statistics"),
    (
        "energy-timed",
        "energy-timed (rule)",
        "smooth random motion whose speed follows the log energy 200 ms ahead: the bar for timing",
    ),
    ("mean-pose", "mean pose", "the constant mean pose of the training frames"),
)

#: Names accepted by :func:`make_system`, mapped to their labels in reports.
SYSTEMS = {name: label for name, label, _ in NAMED_SYSTEMS}

#: Systems that are another system generating with global variance: variant -> the
#: system it is the same fitted model of (``global_variance="generation"`` at predict
#: time). The comparison fits each such pair once and predicts both ways.
GLOBAL_VARIANCE_TWINS = {
    "hmm-graf4-gv": "hmm-graf4",
    "hmm-fine6-gv": "hmm-fine6",
    "hmm-kmeans8-gv": "hmm-kmeans8",
    "mlp-context-gv": "mlp-context",
}

#: The paper's subjective test (its Table 2): mean opinion scores (5 points, 10 raters)
#: of its five systems and of the recorded motion (``"truth"``).
PAPER_MOS = {
    "hmm-graf4": 2.79,
    "hmm-fine6": 2.96,
    "hmm-kmeans8": 2.85,
    "mlp-paper": 3.2,
    "random-uniform": 2.68,
    "truth": 3.65,
}

#: The systems of ``headmotion rating-kit --paper-table2``: the paper's five and its
#: HMMs generating with global variance.
PAPER_TABLE2_SYSTEMS = (
    *(name for name in PAPER_MOS if name != "truth"),
    "hmm-graf4-gv",
    "hmm-fine6-gv",
    "hmm-kmeans8-gv",
)


def describe_systems():
    """One line per named system: name, report label and description.

    Returns
    -------
    list of str
        For ``--help`` texts and the documentation.
    """
    return [f"{name}: {label} ({description})" for name, label, description in NAMED_SYSTEMS]
