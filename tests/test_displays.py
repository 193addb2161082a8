"""The figures as displays: built from a result, drawn on the user's axes."""

import numpy as np
import pytest

from sklearn_headmotion.visualization import (
    CouplingAmplitudeDisplay,
    PitchCurvesDisplay,
    ScoresDisplay,
)

plt = pytest.importorskip("matplotlib.pyplot", reason="needs the [plot] extra (matplotlib)")


def _row(label, synchrony):
    return {
        "system": label,
        "label": label,
        "synchrony": synchrony,
        "synchrony_ci": [synchrony - 0.05, synchrony + 0.05],
        "speed_distance": 0.3,
        "speed_distance_ci": [0.2, 0.4],
        "amplitude": 0.8,
        "amplitude_ci": [0.7, 0.9],
        "coupling": synchrony,
        "coupling_ci": [synchrony - 0.1, synchrony + 0.1],
    }


def test_coupling_against_amplitude_draws_on_the_users_axes():
    figure, ax = plt.subplots()
    display = CouplingAmplitudeDisplay(
        [_row("a", 0.1), _row("b", 0.3)], {"coupling": 0.2, "amplitude": 2.8}
    )
    assert display.plot(ax=ax) is display
    assert display.ax_ is ax and display.figure_ is figure
    assert sorted(t.get_text() for t in ax.get_legend().get_texts()) == [
        "a",
        "b",
        "reference population",
    ]
    assert ax.get_xlabel() == "amplitude (degrees)"
    plt.close(figure)


def test_pitch_curves_one_panel_per_system_or_all_on_one_axes():
    t = np.arange(50) / 100
    display = PitchCurvesDisplay(t, np.sin(t), {"a": np.cos(t), "b": t}, title="one sentence")
    display.plot()
    assert [ax.get_title() for ax in display.ax_] == ["a", "b"]
    assert display.figure_._suptitle.get_text() == "one sentence"
    plt.close(display.figure_)
    figure, ax = plt.subplots()
    display.plot(ax=ax)  # every curve on the user's one axes, the layout left alone
    assert len(ax.lines) == 4 and display.figure_ is figure and display.figure_._suptitle is None
    plt.close(figure)
    three = PitchCurvesDisplay(t, np.sin(t), {"a": t, "b": t, "c": t})
    figure, axes = plt.subplots(1, 2)
    with pytest.raises(ValueError, match="ax holds 2 axes; this figure draws 3 panels"):
        three.plot(ax=axes)
    plt.close(figure)


def test_scores_need_two_panels_and_draw_each_system():
    display = ScoresDisplay([_row("a", 0.1), _row("b", 0.3)])
    figure, axes = plt.subplots(1, 2)
    display.plot(ax=axes)
    assert display.ax_[1].get_xscale() == "log" and len(display.ax_[0].texts) == 2
    plt.close(figure)


def test_the_displays_come_from_the_packages_results(small_corpus):
    from sklearn_headmotion.comparison import truth_free_scores

    motion = {"truth": list(small_corpus.head)}
    result = truth_free_scores(
        motion,
        {"truth": list(small_corpus.audio)},
        frame_rate=small_corpus.frame_rate,
        sr=small_corpus.sr,
    )
    display = CouplingAmplitudeDisplay.from_scores(result).plot()
    assert display.rows[0]["system"] == "truth" and display.reference is result.reference
    plt.close(display.figure_)
