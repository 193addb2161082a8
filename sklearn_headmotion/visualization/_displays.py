"""Figures of the results as scikit-learn-style displays: built from a result, drawn on axes.

As :class:`sklearn.metrics.ConfusionMatrixDisplay`: ``Display.from_...(result)`` takes
what a function of the package returned, ``display.plot(ax=None)`` draws it on the
user's axes when given (on a new figure otherwise) and returns the display, whose
``figure_`` and ``ax_`` are then set. The reports draw their figures with these, so a
figure of the report can be drawn again, on any axes, from Python.
"""

import numpy as np

from .._docstrings import Substitution

__all__ = [
    "CouplingAmplitudeDisplay",
    "GroupSynchronyDisplay",
    "PitchCurvesDisplay",
    "ScoresDisplay",
]


#: The figure a display has drawn on, for the Attributes of the displays' docstrings.
FIGURE_ATTRIBUTE = """Attributes
    ----------
    figure_ : matplotlib Figure
        The figure drawn on (after :meth:`plot`)."""
#: The Attributes of a display that draws on one Axes.
ONE_AXES_ATTRIBUTES = (
    FIGURE_ATTRIBUTE
    + """
    ax_ : matplotlib Axes
        The axes drawn on."""
)


def _pyplot():
    """matplotlib's pyplot, or an error naming the extra that brings it."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as err:
        raise ImportError(
            "Drawing figures needs matplotlib: pip install 'sklearn-headmotion[plot]'."
        ) from err
    return plt


def _axes_list(ax, n, make):
    """``n`` axes: the user's (one Axes or an array of them), or ``make()``'s."""
    if ax is None:
        figure, axes = make()
        return figure, list(np.ravel(axes))
    axes = list(np.ravel(ax))
    if len(axes) == 1:
        axes = axes * n
    if len(axes) < n:
        raise ValueError(f"ax holds {len(axes)} axes; this figure draws {n} panels")
    return axes[0].figure, axes


def _errorbar(ax, x, y, x_ci, y_ci, **style):
    """A point with its two intervals."""
    (xl, xh), (yl, yh) = x_ci, y_ci
    return ax.errorbar(x, y, xerr=[[x - xl], [xh - x]], yerr=[[y - yl], [yh - y]], **style)


@Substitution(figure_attribute=FIGURE_ATTRIBUTE)
class PitchCurvesDisplay:
    """The nodding angle of one sentence: the truth beside each system's prediction.

    Parameters
    ----------
    times : ndarray of shape (n_frames,)
        Seconds of each frame.
    true_pitch : ndarray of shape (n_frames,)
        The recorded pitch (degrees).
    predicted_pitch : dict of str to ndarray of shape (n_frames,)
        Each system's label -> its predicted pitch.
    title : str, default=""
        The figure's title.

    {figure_attribute}
    ax_ : list of matplotlib Axes
        One panel per system.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_headmotion.visualization import PitchCurvesDisplay
    >>> t = np.arange(100) / 100
    >>> display = PitchCurvesDisplay(t, np.sin(6 * t), {"mine": np.sin(6 * t - 0.3)})
    >>> display.plot().ax_[0].get_title()  # doctest: +SKIP
    'mine'
    """

    def __init__(self, times, true_pitch, predicted_pitch, *, title=""):
        self.times = np.asarray(times)
        self.true_pitch = np.asarray(true_pitch)
        self.predicted_pitch = {k: np.asarray(v) for k, v in predicted_pitch.items()}
        self.title = title

    @classmethod
    def from_comparison(cls, result, *, sentence=0):
        """The pitch of one scored sentence of a comparison.

        Parameters
        ----------
        result : Bunch
            :func:`~sklearn_headmotion.comparison.run_comparison`'s (or
            :func:`~sklearn_headmotion.comparison.score_predictions`') result.
        sentence : int, default=0
            Which of the scored sentences.

        Returns
        -------
        display : PitchCurvesDisplay
            Not drawn yet: call :meth:`plot`.
        """
        from ..comparison import system_label
        from ..systems import FRAME_RATE

        true = result.y_test[sentence]
        names = [row["system"] for row in result.rows if not row.get("omitted")]
        return cls(
            np.arange(len(true)) / FRAME_RATE,
            true[:, 0],
            {system_label(name): result.predictions[name][sentence][:, 0] for name in names},
            title=f"Pitch of test sentence {result.test_ids[sentence]}: true and predicted",
        )

    def plot(self, ax=None):
        """Draw the truth and each prediction, one panel per system.

        Parameters
        ----------
        ax : matplotlib Axes or array of them, default=None
            One Axes per system (or one Axes for every curve); None: a new figure with
            a grid of panels, two per row.

        Returns
        -------
        display : PitchCurvesDisplay
            With ``figure_`` and ``ax_`` set.
        """
        plt = _pyplot()
        n = len(self.predicted_pitch)
        n_rows = int(np.ceil(n / 2))

        def grid():
            return plt.subplots(n_rows, 2, figsize=(11, 1.9 * n_rows), sharex=True, sharey=True)

        figure, axes = _axes_list(ax, n, grid)
        for panel, (label, pitch) in zip(axes, self.predicted_pitch.items()):
            panel.plot(self.times, self.true_pitch, color="0.3", lw=1.2, label="true")
            panel.plot(self.times, pitch, color="C3", lw=1.2, label="predicted")
            panel.set_title(label, fontsize=9)
            panel.set_ylabel("pitch (deg)", fontsize=8)
        axes[0].legend(fontsize=8, loc="upper right")
        if ax is None:
            for panel in axes[n:]:
                panel.axis("off")
            for panel in axes[-2:]:
                panel.set_xlabel("time (s)")
            # Margins in inches, set, not measured: tight_layout's measuring of every
            # panel's text took longer than drawing them.
            height = figure.get_figheight()
            figure.suptitle(self.title, fontsize=11, y=1 - 0.2 / height)
            figure.subplots_adjust(
                left=0.07,
                right=0.98,
                top=1 - 0.75 / height,
                bottom=0.5 / height,
                hspace=0.5,
                wspace=0.1,
            )
        self.figure_, self.ax_ = figure, axes[:n]
        return self


#: The scores figure's two panels: the figure on x, its axis label, its natural value.
_SCORE_PANELS = (
    ("speed_distance", "speed-histogram distance from the truth (0 is natural)", 0.0),
    ("amplitude", "amplitude ratio (1 is natural; log scale, 0 shown at 0.03)", 1.0),
)


@Substitution(figure_attribute=FIGURE_ATTRIBUTE)
class ScoresDisplay:
    """Each system's synchrony against how it moves: speed distance and amplitude.

    Parameters
    ----------
    rows : list of dict
        One per system: ``label``, ``synchrony``, ``speed_distance``, ``amplitude`` and
        each one's ``_ci`` (as :func:`~sklearn_headmotion.comparison.run_comparison`'s
        ``rows``).

    {figure_attribute}
    ax_ : list of matplotlib Axes
        The speed-distance panel and the amplitude panel.

    Examples
    --------
    >>> from sklearn_headmotion.visualization import ScoresDisplay
    >>> row = {"label": "mine", "synchrony": 0.1, "synchrony_ci": [0.0, 0.2],
    ...        "speed_distance": 0.3, "speed_distance_ci": [0.2, 0.4],
    ...        "amplitude": 0.8, "amplitude_ci": [0.7, 0.9]}
    >>> ScoresDisplay([row]).plot()  # doctest: +SKIP
    """

    def __init__(self, rows):
        self.rows = list(rows)

    @classmethod
    def from_comparison(cls, result):
        """The systems of :func:`~sklearn_headmotion.comparison.run_comparison`'s result.

        Parameters
        ----------
        result : Bunch
            :func:`~sklearn_headmotion.comparison.run_comparison`'s (or
            :func:`~sklearn_headmotion.comparison.score_predictions`') result.

        Returns
        -------
        display : ScoresDisplay
            Not drawn yet: call :meth:`plot`.
        """
        return cls([row for row in result.rows if not row.get("omitted")])

    def plot(self, ax=None):
        """Draw synchrony against the speed distance and against the amplitude.

        Parameters
        ----------
        ax : array of two matplotlib Axes, default=None
            The two panels; None: a new figure.

        Returns
        -------
        display : ScoresDisplay
            With ``figure_`` and ``ax_`` set.
        """
        plt = _pyplot()
        figure, axes = _axes_list(
            ax, 2, lambda: plt.subplots(1, 2, figsize=(12, 5.2), sharey=True)
        )
        for panel, (name, label, ideal) in zip(axes, _SCORE_PANELS):
            # Amplitude on a log axis (half and twice are as far from 1); a still head
            # at 0.03.
            floor = 0.03 if name == "amplitude" else -np.inf
            for k, row in enumerate(self.rows):
                x, y = max(row[name], floor), row["synchrony"]
                x_ci = np.maximum(row[f"{name}_ci"], floor)
                _errorbar(
                    panel, x, y, x_ci, row["synchrony_ci"], fmt="o", color=f"C{k % 10}",
                    ms=5, capsize=2,
                )  # fmt: skip
                panel.annotate(
                    row["label"], (x, y), fontsize=7, xytext=(4, 3), textcoords="offset points"
                )
            if name == "amplitude":
                panel.set_xscale("log")
            panel.axhline(0.0, color="k", lw=0.8, ls="--")
            panel.axvline(ideal, color="0.5", lw=0.8, ls=":")
            panel.set_xlabel(label)
        axes[0].set_ylabel("synchrony above chance (chance-corrected CCA)")
        if ax is None:
            figure.suptitle(
                "Follows the speech (up) and moves like a person (towards the dotted "
                "line); 95% intervals",
                fontsize=10,
            )
            figure.tight_layout()
        self.figure_, self.ax_ = figure, axes[:2]
        return self


def _draw_real_people(axes, reference):
    """One point per real speaker, the box of their range and its median."""
    speakers = reference.get("speakers") or []
    real = reference.get("range") or {}
    if not speakers or "amplitude" not in real or "coupling" not in real:
        axes.scatter([reference["amplitude"]], [reference["coupling"]], marker="*", s=200,
                     color="black", label="reference population", zorder=5)  # fmt: skip
        return
    x = [s["amplitude"] for s in speakers]
    y = [s["coupling"] for s in speakers]
    axes.scatter(x, y, s=14, color="grey", alpha=0.6, zorder=2,
                 label=f"real people ({len(speakers)} speakers)")  # fmt: skip
    amplitude, coupling = real["amplitude"], real["coupling"]
    box = axes.add_patch(
        _pyplot().Rectangle(
            (amplitude["low"], coupling["low"]),
            amplitude["high"] - amplitude["low"],
            coupling["high"] - coupling["low"],
            fill=False,
            ls="--",
            color="grey",
            zorder=1,
        )  # fmt: skip
    )
    box.set_label(f"their range ({amplitude['kind'].split(' of ')[0]})")
    axes.scatter([amplitude["median"]], [coupling["median"]], marker="+", s=120,
                 color="black", label="their median", zorder=5)  # fmt: skip


@Substitution(attributes=ONE_AXES_ATTRIBUTES)
class CouplingAmplitudeDisplay:
    """Every system and the reference population on speech coupling against amplitude.

    Parameters
    ----------
    rows : list of dict
        One per system: ``system``, ``coupling``, ``amplitude`` and their ``_ci`` (as
        :func:`~sklearn_headmotion.comparison.truth_free_scores`' ``rows``).
    reference : dict
        The reference population: its ``speakers`` (each speaker's ``coupling`` and
        ``amplitude``, drawn as a cloud) and ``range`` (each figure's ``low``,
        ``median`` and ``high``, drawn as a box); a population without them (only its
        ``coupling`` and ``amplitude``) is drawn as one point.

    {attributes}

    Examples
    --------
    >>> from sklearn_headmotion.visualization import CouplingAmplitudeDisplay
    >>> row = {"system": "mine", "coupling": 0.1, "coupling_ci": [0.0, 0.2],
    ...        "amplitude": 2.0, "amplitude_ci": [1.5, 2.5]}
    >>> from sklearn_headmotion.metrics import reference_population
    >>> display = CouplingAmplitudeDisplay([row], reference_population())
    >>> display.plot()  # doctest: +SKIP
    """

    def __init__(self, rows, reference):
        self.rows = list(rows)
        self.reference = reference

    @classmethod
    def from_scores(cls, result):
        """The systems of a truth-free scoring.

        Parameters
        ----------
        result : Bunch
            :func:`~sklearn_headmotion.comparison.truth_free_scores`' or
            :func:`~sklearn_headmotion.comparison.score_systems`' result.

        Returns
        -------
        display : CouplingAmplitudeDisplay
            Not drawn yet: call :meth:`plot`.
        """
        return cls(result.rows, result.reference)

    def plot(self, ax=None):
        """Draw each system with its intervals, and the real people with their range.

        Parameters
        ----------
        ax : matplotlib Axes, default=None
            The axes to draw on; None: a new figure.

        Returns
        -------
        display : CouplingAmplitudeDisplay
            With ``figure_`` and ``ax_`` set.
        """
        plt = _pyplot()
        figure, axes = _axes_list(ax, 1, lambda: plt.subplots(figsize=(6, 4.5)))
        axes = axes[0]
        for row in self.rows:
            _errorbar(
                axes, row["amplitude"], row["coupling"], row["amplitude_ci"],
                row["coupling_ci"], fmt="o", capsize=3, label=row["system"],
            )  # fmt: skip
        _draw_real_people(axes, self.reference)
        axes.axhline(0, color="grey", lw=0.8, ls=":")
        axes.set_xlabel("amplitude (degrees)")
        axes.set_ylabel("speech coupling above chance")
        axes.legend(fontsize=8)
        if ax is None:
            figure.tight_layout()
        self.figure_, self.ax_ = figure, axes
        return self


@Substitution(attributes=ONE_AXES_ATTRIBUTES)
class GroupSynchronyDisplay:
    """Speed synchrony per speaker (or per fold) with its interval, a marker per system.

    Parameters
    ----------
    key : {"speaker", "fold"}
        What the groups are.
    entries : list of dict
        One per group: ``key`` and, per system, ``{"value": ..., "ci": [low, high] or
        None}`` (as :func:`~sklearn_headmotion.comparison.run_comparison`'s
        ``per_speaker`` or ``per_fold``).
    systems : list of str
        The systems drawn, in order.
    labels : dict, default=None
        Each system's label (its name where missing).

    {attributes}

    Examples
    --------
    >>> from sklearn_headmotion.visualization import GroupSynchronyDisplay
    >>> entries = [{"speaker": "A", "mine": {"value": 0.2, "ci": [0.1, 0.3]}},
    ...            {"speaker": "B", "mine": {"value": 0.1, "ci": None}}]
    >>> GroupSynchronyDisplay("speaker", entries, ["mine"]).plot()  # doctest: +SKIP
    """

    def __init__(self, key, entries, systems, labels=None):
        self.key, self.entries, self.systems = key, list(entries), list(systems)
        self.labels = dict(labels or {})

    @classmethod
    def from_comparison(cls, result):
        """The groups of :func:`~sklearn_headmotion.comparison.run_comparison`'s result.

        Parameters
        ----------
        result : Bunch
            :func:`~sklearn_headmotion.comparison.run_comparison`'s result: speakers
            where it scored several, else its folds.

        Returns
        -------
        display : GroupSynchronyDisplay
            Not drawn yet: call :meth:`plot`.
        """
        from ..comparison._tables import group_breakdown

        return cls(*group_breakdown(result))

    def plot(self, ax=None):
        """Draw each system's speed synchrony in each group.

        Parameters
        ----------
        ax : matplotlib Axes, default=None
            Where to draw; None: a new figure.

        Returns
        -------
        display : GroupSynchronyDisplay
            With ``figure_`` and ``ax_`` set.
        """
        plt = _pyplot()
        size = (max(6.0, 0.6 * len(self.entries) + 3), 4.8)
        figure, panels = _axes_list(ax, 1, lambda: plt.subplots(figsize=size))
        axes = panels[0]
        width = 0.8 / max(len(self.systems), 1)
        for j, name in enumerate(self.systems):
            x, y, low, high = [], [], [], []
            for i, entry in enumerate(self.entries):
                figure_of = entry.get(name)
                if figure_of is None:
                    continue
                x.append(i - 0.4 + width * (j + 0.5))
                y.append(figure_of["value"])
                ci = figure_of["ci"] or [figure_of["value"]] * 2
                low.append(figure_of["value"] - ci[0])
                high.append(ci[1] - figure_of["value"])
            label = self.labels.get(name, name)
            axes.errorbar(
                x, y, yerr=[low, high], fmt="o", ms=4, capsize=2, color=f"C{j % 10}",
                label=label,
            )  # fmt: skip
        axes.axhline(0.0, color="k", lw=0.8, ls="--")
        axes.set_xticks(range(len(self.entries)))
        ticks = [str(e[self.key]) for e in self.entries]
        axes.set_xticklabels(ticks, rotation=45, ha="right", fontsize=7)
        axes.set_ylabel("speed synchrony (0: unrelated to the speech)")
        axes.set_title(
            f"Speed synchrony per {self.key}, 95% intervals over its utterances", fontsize=10
        )
        axes.legend(fontsize=7, loc="best")
        if ax is None:
            figure.tight_layout()
        self.figure_, self.ax_ = figure, axes
        return self
