"""The paper's comparison: trajectory HMMs over three class schemes, the BP network, baselines.

:func:`run_comparison` trains and scores every system, on the paper's split of the
embedded corpus or cross-validated on a corpus of one's own (:func:`comparison_folds`);
:func:`score_predictions` scores other systems' predictions (:func:`read_predictions`
reads them from folders) with the same figures; :func:`write_report` writes the tables
(Markdown, CSV, JSON) and the figures. The ``headmotion compare`` and ``headmotion
score`` commands run them.
"""

from ._folds import comparison_folds
from ._predictions import read_predictions
from ._report import PAPER_TABLE, REPORT_FILES, check_report_folder, format_table, write_report
from ._run import (
    COMPARED_SYSTEMS,
    MAIN_SYSTEMS,
    run_comparison,
    score_predictions,
    split_corpus,
    split_features,
)
from ._scoring import system_label
from ._truth_free import speech_energy, truth_free_scores

__all__ = [
    "COMPARED_SYSTEMS",
    "MAIN_SYSTEMS",
    "PAPER_TABLE",
    "REPORT_FILES",
    "check_report_folder",
    "comparison_folds",
    "format_table",
    "read_predictions",
    "run_comparison",
    "score_predictions",
    "split_corpus",
    "speech_energy",
    "split_features",
    "system_label",
    "truth_free_scores",
    "write_report",
]
