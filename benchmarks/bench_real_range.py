"""Real people's range in the truth-free report, the tracker's effect, and the built-ins refit.

Four parts, each printing its targets, met or not:

1. **The reference population**: built from every real development recording (the
   clips with pose and the tracked development videos), one entry per speaker; it must
   carry each figure's range and every speaker's values.
2. **Verdicts**: ``headmotion score`` on real videos with ``--builtin``: every row has a
   verdict per figure (in results.json, the Markdown table and the CSV), and the
   coupling-against-amplitude figure draws one point per real speaker.
3. **The tracker's effect**: the face videos with reference angles (a 3D morphable-model
   fit, frame by frame) tracked by the package's tracker; each figure through the
   tracker over the same from the reference angles, printed. Then a check of
   :func:`~sklearn_headmotion.metrics.as_tracked`: fitted on two of the three speakers,
   applied to the third's reference angles, against that speaker's tracked angles.
4. **The built-ins refit, leave speakers out**: the development recordings' speakers in
   five folds; in each, ``natural`` (and ``energy-timed``) trained as before (the clips
   with pose of the training speakers) and as refit (from every recording of the
   training speakers, which recordings and how many seconds of each speaker chosen by
   cross-validation by speaker inside them, as the shipped models are built), both
   predicting every clip of the held-out speakers.
   Targets, for ``natural`` refit: speed synchrony at least the former recipe's (refit
   - former at least zero, printed with its paired 95% interval, speakers resampled),
   and its
   coupling, amplitude and mean frequency inside the held-out speakers' real range (per
   speaker, 5th-95th percentile). The shipped ``natural`` of before the refit cannot be
   scored on held-out clips (it saw every clip with pose); it is scored on the tracked
   videos' clips, which it never saw, beside the refit recipe's held-out predictions of
   the same clips.

Needs the shared data and the ``video`` extra. ``--quick``: the clips with pose alone (the
development videos untracked), three of the videos scored, six of the videos with angles,
two folds choosing between two candidates, 200 resamples.

Run: ``python benchmarks/bench_real_range.py`` (about 3 minutes on 2 cores).
"""

import importlib.util
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from _bench import benchmark_parser, quick_note, record_data, verdict
from sklearn.model_selection import GroupKFold

from sklearn_headmotion.comparison._truth_free import truth_free_scores
from sklearn_headmotion.datasets._development import load_development_recordings
from sklearn_headmotion.features import speech_energy
from sklearn_headmotion.metrics import (
    as_tracked,
    bootstrap_interval,
    fit_tracker_effect,
    reference_population,
    speed_synchrony,
)
from sklearn_headmotion.metrics._tracker_effect import figures_through_tracker
from sklearn_headmotion.metrics._truth_free import RANGED_FIGURES
from sklearn_headmotion.systems import train_system
from sklearn_headmotion.systems._pretrained import (
    TRAINING_DATA_CANDIDATES,
    clips_of,
    train_builtin,
)

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "data"
RATE = 25.0
#: The figures the refit built-in must have inside the held-out speakers' range.
JUDGED = ("coupling", "amplitude", "mean_frequency")


def reference_part(corpus, energy):
    print("1. The reference population, one entry per speaker")
    population = reference_population(
        corpus.head, energy, frame_rate=RATE, speakers=corpus.speakers, source="development"
    )
    for name in RANGED_FIGURES:
        real = population.range[name]
        print(f"  {name:18s} median {real['median']:.3f}  range {real['low']:.3f} to "
              f"{real['high']:.3f}  ({real['kind']})")  # fmt: skip
    complete = len(population.speakers) >= 20 and all(
        np.isfinite([population.range[f]["low"], population.range[f]["high"]]).all()
        and all(np.isfinite(s[f]) for s in population.speakers)
        for f in RANGED_FIGURES
    )
    print(f"  range and per-speaker values of {len(population.speakers)} speakers: "
          f"{verdict(complete)}")  # fmt: skip
    record_data("reference", {"range": population.range, "n_speakers": len(population.speakers)})
    return population


def verdicts_part(work, quick):
    print("\n2. Verdicts in the report of `headmotion score`")
    folder = work / "videos"
    folder.mkdir()
    videos = sorted((SHARED / "real_dev_videos").glob("*.mp4"), key=lambda p: p.stat().st_size)
    for video in videos[: 3 if quick else 6]:
        (folder / video.name).symlink_to(video)
    out = work / "scores"
    command = [sys.executable, "-m", "sklearn_headmotion.cli", "score", "--predictions",
               f"real={folder}", "--builtin", "-o", str(out), "--quiet"]  # fmt: skip
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    result = json.loads((out / "results.json").read_text())
    judged = all(
        set(row["verdicts"]) == set(RANGED_FIGURES)
        and all(v["position"] in ("inside", "below", "above") for v in row["verdicts"].values())
        for row in result["rows"]
    )
    table = (out / "truth_free.md").read_text()
    in_table = all(f"| {row['system']} |" in table for row in result["rows"])
    csv_header = (out / "truth_free.csv").read_text().splitlines()[0]
    for row in result["rows"]:
        marks = ", ".join(f"{f} {row['verdicts'][f]['position']}" for f in JUDGED)
        print(f"  {row['system']:32s} ({row['measured']}): {marks}")
    everywhere = judged and in_table and "coupling_verdict" in csv_header
    print(f"  every row ({len(result['rows'])}) has a verdict per figure in results.json, "
          f"the table and the CSV: {verdict(everywhere)}")  # fmt: skip
    cloud = _cloud_points(result)
    print(f"  the figure draws {cloud} real speakers' points "
          f"(the reference has {result['reference']['n_speakers']}): "
          f"{verdict(cloud == result['reference']['n_speakers'])}")  # fmt: skip


def _cloud_points(result):
    import matplotlib

    matplotlib.use("Agg")
    from sklearn.utils import Bunch

    from sklearn_headmotion.visualization import CouplingAmplitudeDisplay

    display = CouplingAmplitudeDisplay.from_scores(Bunch(**result)).plot()
    labels = [c for c in display.ax_.collections if c.get_label().startswith("real people")]
    return sum(len(c.get_offsets()) for c in labels)


def tracker_part(quick):
    print("\n3. The tracker's effect (videos with reference angles)")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    from build_tracker_effect import tracked_and_reference

    with tempfile.TemporaryDirectory() as work:
        folder = SHARED / "video_pose_ref"
        if quick:  # two clips of each speaker
            folder = Path(work)
            for video in sorted((SHARED / "video_pose_ref").glob("*_level*_001.mp4"))[::4]:
                (folder / video.name).symlink_to(video)
                (folder / video.with_suffix(".csv").name).symlink_to(video.with_suffix(".csv"))
        tracked, reference, speakers = tracked_and_reference(folder)
    effect = fit_tracker_effect(tracked, reference, frame_rate=RATE)
    gain, noise, correlation = (
        np.round(effect[k], 3).tolist() for k in ("gain", "noise_std", "noise_correlation")
    )
    print(f"  {len(tracked)} clips of {len(set(speakers))} speakers; gain per angle {gain}, "
          f"noise {noise} deg, frame-to-frame correlation {correlation}")  # fmt: skip
    measured = figures_through_tracker(tracked, reference, frame_rate=RATE)
    for name, values in measured.items():
        print(f"  {name:18s} through the tracker {values['tracked']:.3f}, from the reference "
              f"angles {values['reference']:.3f}: ratio {values['ratio']:.3f}")  # fmt: skip
    print("  speech coupling: not measurable here (these videos have no sound)")
    printed = all(np.isfinite(v["ratio"]) for v in measured.values())
    print(f"  the tracker's effect on each figure measured and printed: {verdict(printed)}")
    record_data("tracker", measured)
    print("  as_tracked, fitted without the speaker it is applied to:")
    for held in sorted(set(speakers)):
        train = [i for i, s in enumerate(speakers) if s != held]
        test = [i for i, s in enumerate(speakers) if s == held]
        fitted = fit_tracker_effect(
            [tracked[i] for i in train], [reference[i] for i in train], frame_rate=RATE
        )
        seen, truth = [tracked[i] for i in test], [reference[i] for i in test]
        simulated = as_tracked(truth, frame_rate=RATE, effect=fitted)
        check = figures_through_tracker(seen, simulated, frame_rate=RATE)
        plain = figures_through_tracker(seen, truth, frame_rate=RATE)
        ratios = [d[f]["ratio"] for d in (check, plain) for f in ("amplitude", "mean_frequency")]
        print(
            f"    {held}: tracked / as tracked: amplitude {ratios[0]:.2f}, mean frequency "
            f"{ratios[1]:.2f} (tracked / reference: {ratios[2]:.2f}, {ratios[3]:.2f})"
        )


def _held_out_predictions(corpus, names, n_folds, candidates):
    """Every clip predicted by models trained without its speaker, by the two recipes.

    The former recipe: the training speakers' clips with pose, every clip. The refit:
    from every recording of the training speakers, the training data chosen by
    cross-validation inside them (:func:`train_builtin`, as the shipped models are).
    """
    speakers = np.array(corpus.speakers)
    with_pose = np.array([not s.startswith("videos/") for s in speakers])
    predicted = {(name, recipe): [None] * len(speakers) for name in names
                 for recipe in ("former", "refit")}  # fmt: skip
    folds = GroupKFold(n_splits=n_folds).split(np.zeros(len(speakers)), groups=speakers)
    for k, (train, test) in enumerate(folds):
        former = {
            name: train_system(name, clips_of(corpus, train[with_pose[train]]), random_state=0)
            for name in names
        }
        refit, choice = train_builtin(names, clips_of(corpus, train), candidates=candidates)
        for recipe, systems in (("former", former), ("refit", refit)):
            for name, system in systems.items():
                for i in test:
                    predicted[name, recipe][i] = system.take(corpus.audio[i], frame_rate=RATE)
        print(f"  fold {k + 1}/{n_folds}: {len(set(speakers[test]))} speakers held out; "
              f"the refit's training data chosen inside the others: "
              f"{choice['training_data']}")  # fmt: skip
    return predicted


def _synchrony(y_true, y_pred, average=True):
    return speed_synchrony(y_true, y_pred, frame_rate=RATE, average=average)


def refit_part(corpus, energy, population, quick):
    print("\n4. The built-ins refit, leave speakers out")
    n_folds = 2 if quick else 5
    resamples = 200 if quick else 1000
    # A quick run chooses between two candidates only (every recording, the clips with pose).
    candidates = TRAINING_DATA_CANDIDATES[::3] if quick else TRAINING_DATA_CANDIDATES
    predicted = _held_out_predictions(corpus, ("natural", "energy-timed"), n_folds, candidates)
    head, speakers = corpus.head, np.array(corpus.speakers)
    rows = {}
    for (name, recipe), motion in predicted.items():
        interval = bootstrap_interval(_synchrony, head, motion, n_resamples=resamples,
                                      random_state=0, groups=speakers)  # fmt: skip
        row = truth_free_scores(
            {name: motion}, energy={name: energy}, frame_rate=RATE, reference=population,
            n_resamples=resamples,
        ).rows[0]  # fmt: skip
        rows[name, recipe] = (interval.estimate, row)
        figures = ", ".join(f"{f} {row[f]:.3f} ({row['verdicts'][f]['position']})" for f in JUDGED)
        print(f"  {name:12s} {recipe:6s} speed synchrony {interval.estimate:+.3f} "
              f"[{interval.low:+.3f}, {interval.high:+.3f}]; {figures}")  # fmt: skip
    paired = bootstrap_interval(
        _synchrony, head, predicted["natural", "refit"],
        y_pred_reference=predicted["natural", "former"], n_resamples=resamples,
        random_state=0, groups=speakers,
    )  # fmt: skip
    print(f"  natural refit - former: speed synchrony {paired.difference:+.3f} "
          f"[{paired.difference_low:+.3f}, {paired.difference_high:+.3f}] (paired, speakers "
          f"resampled, {len(head)} held-out clips): at least the former's: "
          f"{verdict(paired.difference >= 0)}")  # fmt: skip
    natural = rows["natural", "refit"][1]
    for f in JUDGED:
        real = population.range[f]
        print(f"  natural refit {f} {natural[f]:.3f} inside the held-out speakers' range "
              f"{real['low']:.3f} to {real['high']:.3f}: "
              f"{verdict(natural['verdicts'][f]['position'] == 'inside')}")  # fmt: skip
    record_data("refit", {f"{n} {r}": float(v[0]) for (n, r), v in rows.items()})
    _shipped_before_on_unseen(corpus, predicted, resamples)


def _shipped_before_on_unseen(corpus, predicted, resamples):
    """The built-in shipped before the refit, on the clips it never saw (the videos')."""
    from sklearn_headmotion.systems._pretrained import read_pretrained

    before = Path(__file__).resolve().parent / "data" / "natural_before_refit.json"
    if not before.is_file():
        print("  (the built-in of before the refit is not kept beside the benchmark)")
        return
    system = read_pretrained(json.loads(before.read_text()), "natural before the refit")
    unseen = [i for i, s in enumerate(corpus.speakers) if s.startswith("videos/")]
    if len(unseen) < 2:
        print("  (no tracked video's clips to score the built-in of before on)")
        return
    truth = [corpus.head[i] for i in unseen]
    old = [system.take(corpus.audio[i], frame_rate=RATE) for i in unseen]
    new = [predicted["natural", "refit"][i] for i in unseen]
    paired = bootstrap_interval(
        _synchrony, truth, new, y_pred_reference=old, n_resamples=resamples, random_state=0,
        groups=[corpus.speakers[i] for i in unseen],
    )  # fmt: skip
    shipped = json.loads(
        (Path(__file__).resolve().parents[1] / "sklearn_headmotion" / "systems" / "pretrained"
         / "natural.json").read_text()
    )  # fmt: skip
    change = _largest_change(json.loads(before.read_text())["pipeline"], shipped["pipeline"])
    print(f"  the shipped natural, fitted on {shipped['data']['training_data']}: its parameters "
          f"differ from those of before by at most {change:.1e} (relative)")  # fmt: skip
    print(f"  on the {len(unseen)} tracked videos' clips (never seen by it): the shipped "
          f"natural of before {paired.estimate - paired.difference:+.3f}, the refit recipe "
          f"held out {paired.estimate:+.3f}; difference {paired.difference:+.3f} "
          f"[{paired.difference_low:+.3f}, {paired.difference_high:+.3f}]")  # fmt: skip


def _largest_change(before, now):
    """The largest relative difference between the numbers of two model documents (of
    numbers below 1e-6, which are rounding's zeros, the absolute one over 1e-6)."""
    if isinstance(before, dict):
        return max((_largest_change(before[k], now.get(k)) for k in before), default=0.0)
    if isinstance(before, list) and isinstance(now, list) and len(before) == len(now):
        return max((_largest_change(a, b) for a, b in zip(before, now)), default=0.0)
    if isinstance(before, float) and isinstance(now, (int, float)):
        return abs(now - before) / max(abs(before), 1e-6)
    return 0.0 if before == now else float("inf")


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    needed = [SHARED / d for d in ("real_dev", "real_dev_videos", "video_pose_ref")]
    missing = [str(p) for p in needed if not p.is_dir()]
    if missing:
        print(f"skipped: the shared data is not here ({', '.join(missing)})")
        return
    if importlib.util.find_spec("mediapipe") is None:
        print("skipped: tracking the videos needs the video extra (pip install "
              "'sklearn-headmotion[video]')")  # fmt: skip
        return
    # A quick run leaves the development videos untracked: the clips with pose alone.
    videos = None if args.quick else SHARED / "real_dev_videos"
    corpus = load_development_recordings(SHARED / "real_dev", videos, frame_rate=RATE)
    energy = [speech_energy(a, corpus.sr, RATE, len(h)) for a, h in zip(corpus.audio, corpus.head)]
    print(f"{len(corpus.head)} clips of {len(set(corpus.speakers))} speakers, "
          f"{corpus.data['seconds']} s\n")  # fmt: skip
    population = reference_part(corpus, energy)
    with tempfile.TemporaryDirectory() as work:
        verdicts_part(Path(work), args.quick)
    tracker_part(args.quick)
    refit_part(corpus, energy, population, args.quick)


if __name__ == "__main__":
    main()
