"""The paper's comparison: trajectory HMMs over three class schemes, the BP network, baselines.

:func:`run_comparison` trains and scores every system, on the paper's split of the
embedded corpus or cross-validated on a corpus of one's own (:func:`comparison_folds`);
:func:`score_predictions` scores other systems' predictions (:func:`read_predictions`
reads them from folders, by the rules of every reader of a system's outputs,
:func:`read_system_outputs`) with the same figures; :func:`write_report` writes the tables
(Markdown, CSV, JSON) and the figures. :func:`score_systems` scores other systems' output
folders (pose files or videos) on their own speech, with or without a truth, and
:func:`write_scores` writes its report. The ``headmotion compare`` and ``headmotion
score`` commands run them.
"""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._folds": [
            "comparison_folds",
        ],
        "._system_outputs": [
            "read_predictions",
            "read_system_outputs",
        ],
        "._report": [
            "REPORT_FILES",
            "check_report_folder",
            "write_report",
        ],
        "._run": [
            "COMPARED_SYSTEMS",
            "MAIN_SYSTEMS",
            "run_comparison",
            "score_predictions",
            "split_corpus",
            "split_features",
        ],
        "._score_systems": [
            "score_systems",
            "write_scores",
        ],
        "._tables": [
            "PAPER_TABLE",
            "format_table",
        ],
        "._scoring": [
            "system_label",
        ],
        "._truth_free": [
            "speech_energy",
            "truth_free_scores",
        ],
    },
)
