"""The reports' files: the comparison's and the truth-free scores', written whole or not at all.

:func:`write_report` writes a comparison's folder (``report.md``, ``results.csv``,
``results.json``, ``utterances.csv`` and the figures), :func:`write_truth_free_report`
the truth-free scores' (``truth_free.md``, ``truth_free.csv``, its JSON and a figure).
The tables come from ``_tables``, the figures from the displays of
:mod:`sklearn_headmotion.visualization`; this module adds the report's prose and puts
each file in place through a temporary, by the output folders' rules.
"""

import os
import sys

from sklearn.utils import Bunch

from .._compat import validate_params
from .._files import OutputFolder, atomic_output
from ..systems import GLOBAL_VARIANCE_TWINS
from ._tables import (
    csv_text,
    details_table,
    fmt,
    format_table,
    format_truth_free,
    group_table,
    has_groups,
    results_csv,
    results_json,
    truth_free_csv,
    truth_free_json,
    with_ci,
)

__all__ = [
    "REPORT_FILES",
    "TRUTH_FREE_FILES",
    "check_report_folder",
    "truth_free_files",
    "write_report",
    "write_truth_free_report",
]


def _adaptation_text(result):
    """What adapting the built-in model changed, paired, as a paragraph (or nothing)."""
    rows = {row["system"]: row for row in result.rows}
    adapted = rows.get("builtin-natural-adapted")
    if adapted is None or adapted.get("omitted"):
        return []
    pairs = [
        (ref, label)
        for ref, label in (
            ("builtin-natural", "as shipped"),
            ("energy-timed", "the energy-timed rule"),
        )
        if ref in adapted["differences"]
    ]
    shown = [
        "{:+.3f} [{:+.3f}, {:+.3f}] against {}".format(
            *adapted["differences"][ref]["speed_synchrony"], label
        )
        for ref, label in pairs
    ]
    units = f"{result.settings['n_interval_units']} {result.settings['intervals_over']}"
    return [
        "Adapting the built-in model on the training utterances (of each fold): speed synchrony "
        f"{'; '.join(shown)} (paired differences, 95% intervals over {units}).",
        "",
    ]


def _global_variance_text(result):
    """What global variance changed in each system, paired with its twin (or nothing)."""
    rows = {row["system"]: row for row in result.rows}
    lines = []
    for variant, twin in GLOBAL_VARIANCE_TWINS.items():
        row = rows.get(variant)
        if row is None or row.get("omitted") or twin not in row["differences"]:
            continue
        change = row["differences"][twin]
        shown = ", ".join(
            "{} {:+.3f} [{:+.3f}, {:+.3f}]".format(label, *change[figure])
            for figure, label in (
                ("speed_distance", "speed distance"),
                ("speed_synchrony", "speed synchrony"),
                ("mse_standardised", "MSE"),
            )
        )
        lines.append(
            f"- {row['label']}: amplitude {with_ci(row, 'amplitude', 2)} against "
            f"{with_ci(rows[twin], 'amplitude', 2)} without; {shown}."
        )
    if not lines:
        return []
    units = f"{result.settings['n_interval_units']} {result.settings['intervals_over']}"
    return [
        "Global variance (the same fitted models, generating as HTS does), paired with each "
        f"system without it (differences, 95% intervals over {units}); MSE rises by "
        "design, as a person's amplitude is paid for in squared error:",
        *lines,
        "",
    ]


#: The files :func:`write_report` writes into its folder (figures need matplotlib).
REPORT_FILES = (
    "results.csv",
    "results.json",
    "utterances.csv",
    "pitch_curves.png",
    "scores.png",
    "speed_synchrony_per_speaker.png",
    "report.md",
)


@validate_params(
    {"out_dir": [str, os.PathLike], "overwrite": ["boolean"], "inputs": ["array-like"]},
    prefer_skip_nested_validation=True,
)
def check_report_folder(out_dir, *, overwrite=False, inputs=()):
    """Refuse, before any work, a folder the report cannot be written in.

    Parameters
    ----------
    out_dir : str or path-like
        The report's folder.
    overwrite : bool, default=False
        Allow replacing the report files that the package wrote there before.
    inputs : list of str or path-like, default=()
        The folders and files the comparison reads (the corpus, predictions): the
        report is never written into or over them.

    Returns
    -------
    OutputFolder
        The folder, checked (see the page on model files and your recordings).

    Raises
    ------
    FileExistsError
        A report file exists and ``overwrite`` is False.
    ValueError
        The folder holds files but was not written by the package, or a report name
        there is a file the package did not write.

    Examples
    --------
    >>> import tempfile
    >>> from sklearn_headmotion.comparison import check_report_folder
    >>> folder = tempfile.TemporaryDirectory()
    >>> _ = check_report_folder(folder.name)  # an empty folder takes a report
    >>> folder.cleanup()
    """
    folder = OutputFolder(out_dir, overwrite=overwrite, inputs=inputs)
    folder.check(REPORT_FILES)
    return folder


def _write_text(path, text):
    """Write a whole file or nothing: a half-written report is never left behind."""
    with (
        atomic_output(path, overwrite=True) as temporary,
        open(temporary, "w", encoding="utf-8", newline="") as handle,
    ):
        handle.write(text)


@validate_params(
    {"result": [Bunch], "out_dir": [str, os.PathLike], "overwrite": ["boolean"]},
    prefer_skip_nested_validation=True,
)
def write_report(result, out_dir, *, overwrite=False):
    """Write ``report.md``, ``results.csv``, ``results.json`` and the figures.

    Figures (with matplotlib): ``pitch_curves.png``, the pitch of one test sentence, true
    and predicted by every system (the paper's Figure 4), and ``scores.png``, synchrony
    above chance against two figures of naturalness (speed-histogram distance and
    amplitude ratio) with their intervals, so that the systems that both follow the
    speech and move like a person stand out.

    Parameters
    ----------
    result : Bunch
        From :func:`run_comparison`.
    out_dir : str or path-like
        Output folder (created if needed).
    overwrite : bool, default=False
        Replace the report files that the package wrote in ``out_dir`` before; without
        it they are an error (checked before anything is written). Other files in the
        folder are never touched, and a non-empty folder the package did not write is
        refused.

    Returns
    -------
    list of str
        Paths written.

    Examples
    --------
    >>> from sklearn_headmotion.comparison import run_comparison, write_report
    >>> result = run_comparison(quick=True)  # doctest: +SKIP
    >>> write_report(result, "results/", overwrite=True)  # doctest: +SKIP
    """
    folder = check_report_folder(out_dir, overwrite=overwrite)
    texts = {
        "results.csv": results_csv(result),
        "results.json": results_json(result),
        "utterances.csv": csv_text(result.per_utterance),
    }
    written = []
    for name, text in texts.items():
        written.append(folder.claim(name))
        _write_text(written[-1], text)
    figures = _figures(result, folder)
    written += figures
    written.append(folder.claim("report.md"))
    _write_text(written[-1], _report_text(result, figures))
    return written


_HOW_TO_READ = """\
How to read it. Synchrony above chance is the per-sentence CCA between the prediction and
the true motion minus the CCA of the same prediction against the true motion shifted in
time by 1/4, 1/2 and 3/4 of the sentence: zero for motion unrelated to the speech, however
smooth. Amplitude is the within-sentence standard deviation of the prediction over the
truth's (0 for a still head, 1 for the truth's); speed distance is the Hellinger distance
between the histograms of frame-to-frame speed (0 for the truth's). MSE and CCA are the
paper's scores; a still head wins MSE, and smooth curves reach a high CCA without any link
to the speech (unrelated test sentences: {chance}). Intervals are 95% bootstrap intervals
over the test sentences; "beyond noise" marks differences from the mean pose (MSE), from
smooth random motion (synchrony) and from the energy-timed rule (speed synchrony, below)
whose paired interval excludes zero. Recognition is
the frame accuracy of the recognized classes against the labeller's, with Cohen's kappa
and the accuracy of always answering the commonest training class.
"""


def _evaluation_text(s):
    """How the corpus was split and what the intervals rest on, for the report."""
    described = s.get("evaluation_description", "one train/test split")
    units, n_units = s.get("intervals_over", "utterances"), s.get("n_interval_units", s["n_test"])
    text = [
        f"Corpus: {s['corpus']}, {s['n_utterances']} utterances, {s['n_speakers']} "
        f"speaker(s); {described}"
        f"{' (quick settings)' if s['quick'] else ''}. {s['n_test']} utterances of "
        f"{s.get('n_scored_speakers', 1)} speaker(s) are scored, each predicted by models "
        "that never saw it. Head motion and features at "
        f"{s['frame_rate']:.0f} frames/s; intervals from {s['n_resamples']} bootstrap "
        f"resamples of the {n_units} scored {units}"
        + (" (whole speakers, with all their utterances)" if units == "speakers" else "")
        + "; paired differences on the same resamples."
    ]
    if not s.get("beyond_noise_claimed", True):
        text.append(
            f"The intervals rest on {n_units} {units}: too few to claim a difference "
            "beyond noise, so none is claimed (the paired intervals are in results.json)."
        )
    return " ".join(text)


def _report_text(result, figures):
    s = result.settings
    mlp = s.get("mlp")
    models = []
    if "hmm" in s:
        models.append(
            f"HMMs: {s['hmm']['n_states']} states, at most {s['hmm']['max_iter']} EM iterations."
        )
    if mlp:
        models.append(
            f"BP network: {mlp['hidden_layer_size']} tanh units, {mlp['epochs_run']} epochs "
            "of SCG" + (" (first fold)." if len(mlp["epochs_run_per_fold"]) > 1 else ".")
        )
    if "builtin-natural-adapted" in {row["system"] for row in result.rows}:
        where = "each fold's training utterances" if len(s["folds"]) > 1 else "the training set"
        models.append(
            "The built-in natural model: as shipped (never trained on this corpus), and "
            f"adapted on {where} only."
        )
    text = [
        "# Speech-driven head motion: comparison of systems",
        "",
        f"Run {s['date']} on {s['machine']}, sklearn_headmotion {s['version']}.",
        _evaluation_text(s),
        " ".join(models),
        "",
        format_table(result),
        "",
        *_adaptation_text(result),
        *_global_variance_text(result),
        _HOW_TO_READ.format(chance=fmt(result.cca_chance)),
        "More figures. Timing, whatever the direction: speed synchrony (the correlation "
        "of the predicted and the true head speed minus its chance level against the "
        "other test sentences' speeds), beat alignment (how close the head's stops come "
        "to the speech's onsets, sigma 0.1 s; the recorded motion's own score is the "
        "reference) and the lag of the peak of the speed-energy cross-correlation "
        "(positive: the head moves before the voice). Then global CCA over pooled frames, "
        "per-angle correlation, acceleration histogram distance and jerk ratio against "
        "the truth's; rhythm: the L1 distance of the normalised velocity spectra (Welch, "
        "0-10 Hz) and the mean difference of the angles' pairwise velocity correlations, "
        "whose floors are the recorded motion's own figures between two halves of the "
        "test sentences:",
        "",
        details_table(result),
        "",
        "The paper's figures come from 163 news sentences of a real anchor and hand "
        "labels; these come from the data above, so only the shape of the comparison "
        "is comparable.",
        "",
    ]
    if has_groups(result):
        key, table = group_table(result)
        text += [
            f"Speed synchrony per {key} (the mean over its utterances; the interval "
            "resamples them, none for one utterance):",
            "",
            table,
            "",
        ]
    if result.notes:
        text += ["Notes from training:", ""] + [f"- {note}" for note in result.notes] + [""]
    for fig in figures:
        text.append(f"![{os.path.basename(fig)}]({os.path.basename(fig)})")
    return "\n".join(text) + "\n"


def _pyplot(quiet=False):
    """pyplot on the Agg back end, or None (said on stderr unless ``quiet``) without it."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        if not quiet:
            sys.stderr.write(
                "matplotlib is not installed: no figures "
                "(pip install 'sklearn-headmotion[plot]').\n"
            )
        return None
    return plt


def _figures(result, folder):
    """The comparison's figures, drawn by the displays, saved in ``folder``."""
    plt = _pyplot()
    if plt is None:
        return []
    from ..visualization import GroupSynchronyDisplay, PitchCurvesDisplay, ScoresDisplay

    displays = {
        "pitch_curves.png": PitchCurvesDisplay.from_comparison(result),
        "scores.png": ScoresDisplay.from_comparison(result),
    }
    if has_groups(result):
        displays["speed_synchrony_per_speaker.png"] = GroupSynchronyDisplay.from_comparison(result)
    return [_save(plt, d.plot().figure_, folder.claim(name)) for name, d in displays.items()]


def _save(plt, fig, path, dpi=90):
    with atomic_output(path, overwrite=True) as temporary:
        fig.savefig(temporary, dpi=dpi, format="png")
    plt.close(fig)
    return path


#: The files a truth-free report writes (beside a report against a truth, its JSON is
#: ``truth_free.json``: ``results.json`` is that report's).
TRUTH_FREE_FILES = ("truth_free.md", "truth_free.csv", "results.json", "coupling_amplitude.png")


def truth_free_files(beside_a_truth=False):
    """The names :func:`write_truth_free_report` writes."""
    if not beside_a_truth:
        return TRUTH_FREE_FILES
    return tuple("truth_free.json" if n == "results.json" else n for n in TRUTH_FREE_FILES)


def write_truth_free_report(result, folder, *, overwrite=False, inputs=(), beside_a_truth=False):
    """Write the truth-free report into ``folder``: table, CSV, JSON and the figure.

    Parameters
    ----------
    result : Bunch
        From :func:`~sklearn_headmotion.comparison.truth_free_scores`.
    folder : str or path-like
        The output folder (the package's rules of :class:`~sklearn_headmotion._files.
        OutputFolder`: a new, empty or package-written folder).
    overwrite : bool, default=False
        Replace the files a previous report wrote there.
    inputs : iterable of path-like, default=()
        The folders read (never written into).
    beside_a_truth : bool, default=False
        The folder also holds a report against a truth (its ``results.json``): the JSON
        is then ``truth_free.json``.

    Returns
    -------
    list of str
        The files written (the figure only where matplotlib is installed).
    """
    output = OutputFolder(folder, overwrite=overwrite, inputs=inputs)
    names = truth_free_files(beside_a_truth)
    plt = _pyplot(quiet=True)
    if plt is None:
        names = names[:-1]
    output.check(names)
    texts = {
        "truth_free.md": format_truth_free(result) + "\n",
        "truth_free.csv": truth_free_csv(result),
        names[2]: truth_free_json(result),
    }
    written = []
    for name, text in texts.items():
        written.append(output.claim(name))
        _write_text(written[-1], text)
    if plt is not None:
        from ..visualization import CouplingAmplitudeDisplay

        figure = CouplingAmplitudeDisplay.from_scores(result).plot().figure_
        written.append(_save(plt, figure, output.claim(names[3]), dpi=120))
    return written
