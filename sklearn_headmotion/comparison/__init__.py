"""The paper's comparison: trajectory HMMs over three class schemes, the BP network, baselines.

:func:`run_comparison` trains and scores every system on one train/test split of a
corpus; :func:`write_report` writes the tables (Markdown, CSV, JSON) and the figures.
The ``headmotion compare`` command runs both.
"""

from ._report import PAPER_TABLE, REPORT_FILES, check_report_folder, format_table, write_report
from ._run import COMPARED_SYSTEMS, run_comparison, split_corpus, split_features
from ._scoring import system_label

__all__ = [
    "COMPARED_SYSTEMS",
    "PAPER_TABLE",
    "REPORT_FILES",
    "check_report_folder",
    "format_table",
    "run_comparison",
    "split_corpus",
    "split_features",
    "system_label",
    "write_report",
]
