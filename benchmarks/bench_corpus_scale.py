"""Corpora of hours on the command line: peak memory and time against the corpus's length.

Synthetic corpora of 0.5, 1, 2 and 4 hours (10-15 s sentences, 10 speakers) are written
to disk as an ordinary corpus folder (``<id>.wav``, ``<id>.csv``, ``speakers.csv``) and
read by the commands a researcher runs, each in a process of its own, whose memory is
sampled with its workers' every 0.25 s from ``/proc``: the anonymous memory of all the
processes (proportional set size, so a page that several share counts once), beside the
pages of mapped files (the feature cache, the training copies in mapped files: page
cache that the system drops when memory is short) and the summed resident sizes:

- ``headmotion compare --corpus DIR --split --n-jobs 2`` at every size;
- ``headmotion compare --corpus DIR --n-jobs 2`` (cross-validated, 5 folds) at the two
  smallest;
- ``headmotion train --model natural`` and ``--model mlp-context`` at every size.

Targets (printed met / not met):

1. peak memory of all processes, 4 h / 0.5 h <= 1.5 (each command); cross-validated,
   1 h / 0.5 h <= 1.2;
2. time: log-log slope of ``compare --split`` from 0.5 to 4 h <= 1.1 (the context
   network's epochs grow with the data until it trains by mini-batches; its share of
   the run is printed);
3. a second ``compare --split`` on the smallest corpus and the same cache: every
   utterance's features reused, and faster by at least the features' share of the
   first run;
4. results identical to the in-memory path: ``run_comparison`` on the smallest corpus
   loaded whole (``load_corpus``) gives the same results.json figures as the command.

Memory and time are projected to 12 h (IEMOCAP) and 76 h (BEAT) from the fitted lines.

The files axis (``--axis files``): corpora of 1,000, 3,000 and 10,000 utterances of 1 s
(BEAT's and IEMOCAP's sizes in files), each read by ``train --model natural``, and
corpora of 1,000 and 3,000 utterances of 2.5 s read by ``compare --split`` (its velocity
spectrum needs more than 2 s), with the most memory mappings any one process of the run held
(``/proc/PID/maps``; Linux stops a process at ``vm.max_map_count``, 65,530 by default),
the peak memory, the time, and the features' real-time factor (``compare --split``'s
features stage, two jobs). Target (#58): the peak mappings at 10,000 utterances minus
those at 1,000, at most 500.

Run: ``python benchmarks/bench_corpus_scale.py`` (both axes, over an hour on 2 cores;
``--sizes 0.5 1`` or ``--axis files --files 1000 3000`` for less); ``--quick``: two
corpora of 72 and 108 s (``compare --split`` alone) and two of 60 and 180 utterances.
"""

import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import soundfile
from _bench import benchmark_parser, quick_note, record_data, verdict

from sklearn_headmotion import load_corpus, make_talking_head_corpus
from sklearn_headmotion.comparison import run_comparison
from sklearn_headmotion.datasets import write_head_csv

#: Seconds between two samples of the process tree's memory.
SAMPLE_EVERY = 0.25
#: Speakers of the synthetic corpora.
N_SPEAKERS = 10
#: Utterances generated at once (the benchmark never holds a whole corpus).
CHUNK = 40
#: Figures of results.json that are not results (when and how long).
NOT_RESULTS = {"date", "seconds", "timings", "machine", "cache"}


def write_corpus(folder, hours, seed):
    """A synthetic corpus of about ``hours`` hours, written chunk by chunk; its size (s).

    A folder that a previous run wrote whole (its ``speakers.csv`` is written last) is
    kept as it is.
    """
    if (folder / "speakers.csv").exists():
        return sum(soundfile.info(p).duration for p in folder.glob("*.wav"))
    folder.mkdir(parents=True, exist_ok=True)
    rows, total, k = ["utterance_id,speaker"], 0.0, 0
    while total < hours * 3600:
        chunk = make_talking_head_corpus(
            n_utterances=CHUNK, duration=(10.0, 15.0), random_state=seed + k
        )
        for audio, head in zip(chunk.audio, chunk.head):
            uid = f"u{k:05d}"
            soundfile.write(folder / f"{uid}.wav", audio, chunk.sr, subtype="PCM_16")
            write_head_csv(folder / f"{uid}.csv", head, chunk.frame_rate)
            rows.append(f"{uid},s{k % N_SPEAKERS:02d}")
            total += len(audio) / chunk.sr
            k += 1
            if total >= hours * 3600:
                break
    (folder / "speakers.csv").write_text("\n".join(rows) + "\n")
    return total


def write_short_corpus(folder, n_utterances, seconds, seed):
    """``n_utterances`` of ``seconds`` each (the start of synthetic sentences of at
    least 2 s), written chunk by chunk; a folder a previous run wrote whole is kept."""
    if (folder / "speakers.csv").exists():
        return
    folder.mkdir(parents=True, exist_ok=True)
    rows, k = ["utterance_id,speaker"], 0
    while k < n_utterances:
        chunk = make_talking_head_corpus(
            n_utterances=CHUNK, duration=(max(seconds, 2.0),) * 2, random_state=seed + k
        )
        samples, frames = int(seconds * chunk.sr), int(seconds * chunk.frame_rate)
        for audio, head in zip(chunk.audio, chunk.head):
            if k == n_utterances:
                break
            uid = f"u{k:05d}"
            soundfile.write(folder / f"{uid}.wav", audio[:samples], chunk.sr, subtype="PCM_16")
            write_head_csv(folder / f"{uid}.csv", head[:frames], chunk.frame_rate)
            rows.append(f"{uid},s{k % N_SPEAKERS:02d}")
            k += 1
    (folder / "speakers.csv").write_text("\n".join(rows) + "\n")


def _mappings(pid):
    """How many memory mappings process ``pid`` holds (0 once it has ended)."""
    try:
        with open(f"/proc/{pid}/maps", "rb") as maps:
            return sum(1 for _ in maps)
    except OSError:
        return 0


def _children(pid):
    """Every descendant of ``pid`` (read from /proc)."""
    parents = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            parents.setdefault(int(stat.rsplit(")", 1)[1].split()[1]), []).append(int(entry))
    found, todo = [], [pid]
    while todo:
        for child in parents.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


#: The sizes read of every process (kB lines of /proc/PID/smaps_rollup).
SIZES = ("Pss_Anon", "Pss_File", "Rss")


def _memory(pid):
    """A process's anonymous and file-backed proportional sizes and its resident size
    in bytes (zeros once it has ended)."""
    try:
        text = Path(f"/proc/{pid}/smaps_rollup").read_text()
    except OSError:
        return np.zeros(len(SIZES))
    found = [re.search(rf"^{name}:\s+(\d+) kB", text, re.MULTILINE) for name in SIZES]
    return np.array([int(m.group(1)) * 1024 if m else 0 for m in found])


def run_measured(command):
    """Run ``command``; its wall time, peak memory (own, all processes) and stderr."""
    start = time.perf_counter()
    with tempfile.TemporaryFile("w+") as err:
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=err, text=True)
        own, total, maps = np.zeros(len(SIZES)), np.zeros(len(SIZES)), 0
        while process.poll() is None:
            mine = _memory(process.pid)
            own = np.maximum(own, mine)
            children = _children(process.pid)
            total = np.maximum(
                total, mine + sum((_memory(c) for c in children), np.zeros(len(SIZES)))
            )
            maps = max([maps, _mappings(process.pid)] + [_mappings(c) for c in children])
            time.sleep(SAMPLE_EVERY)
        seconds = time.perf_counter() - start
        err.seek(0)
        stderr = err.read()
    if process.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{stderr[-3000:]}")
    # The memory a run needs is its anonymous pages (proportional: a page several
    # processes share counts once). Pages of files mapped into memory (the feature
    # cache, the training copies of frame_buffer) are the system's page cache, dropped
    # and read again when memory is short: shown apart, as the summed resident sizes
    # that ``ps`` and ``top`` show, which count both and shared pages in each process.
    return {
        "seconds": seconds,
        "own": own[0],
        "total": total[0],
        "total_file": total[1],
        "total_rss": total[2],
        "mappings": maps,
        "stderr": stderr,
    }


def headmotion(*args):
    return [sys.executable, "-m", "sklearn_headmotion.cli", *args]


def _figures(path):
    """results.json without what is not a result."""

    def strip(value):
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if k not in NOT_RESULTS}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return value

    return strip(json.loads(Path(path).read_text()))


def _slope(hours, values):
    return float(np.polyfit(np.log(hours), np.log(values), 1)[0])


def _project(hours, values, target, slope=None):
    """``values`` at ``target`` hours: the log-log line (time) or the straight one."""
    if slope is not None:
        return values[-1] * (target / hours[-1]) ** slope
    fit = np.polyfit(hours, values, 1)
    return float(np.polyval(fit, target))


def measure(sizes, cv_sizes, work, train):
    """Every command at every size: a table of rows."""
    rows = []
    for hours in sizes:
        folder = work / f"corpus_{hours:g}h"
        seconds = write_corpus(folder, hours, seed=1000)
        print(f"\n{hours:g} h: {seconds / 3600:.2f} h of speech written to {folder}")
        cache = work / f"cache_{hours:g}h"
        common = ["--corpus", str(folder), "--cache", str(cache)]
        runs = [("compare --split", ["compare", "--split", "--n-jobs", "2", "--out"])]
        if hours in cv_sizes:
            runs.append(("compare (cross-validated)", ["compare", "--n-jobs", "2", "--out"]))
        if train:
            for model in ("natural", "mlp-context"):
                runs.append((f"train {model}", ["train", "--model", model, "--n-jobs", "2", "-o"]))
        for name, args in runs:
            out = work / f"{name.split()[0]}_{len(rows)}"
            target = f"{out}.skops" if name.startswith("train") else str(out)
            row = run_measured(headmotion(*args, target, *common))
            row.update(name=name, hours=hours)
            if name == "compare --split":
                timings = json.loads((out / "results.json").read_text())["timings"]
                row["features"], row["mlp_context"] = timings["features"], timings["mlp-context"]
                row["results"] = out / "results.json"
            if name == "compare --split" and hours == sizes[0]:  # the second run, once
                again = run_measured(headmotion(*args, f"{out}_again", *common))
                row["again"] = again
                row["again_same"] = _figures(out / "results.json") == _figures(
                    out.with_name(f"{out.name}_again") / "results.json"
                )
            rows.append(row)
            print(
                f"  {name:26s} {row['seconds']:7.1f} s  peak {row['total'] / 1e9:5.2f} GB all "
                f"processes, {row['own'] / 1e9:5.2f} GB the main one (mapped files "
                f"{row['total_file'] / 1e9:4.2f} GB; resident, summed: "
                f"{row['total_rss'] / 1e9:4.2f} GB)"
            )
    return rows


#: The commands of the files axis: the length of their utterances (s) and their options.
#: The comparison's velocity spectrum needs utterances longer than its Welch segment (2 s).
FILES_COMMANDS = {
    "train natural": (1.0, ["train", "--model", "natural", "--n-jobs", "2", "-o", "{out}.skops"]),
    "compare --split": (2.5, ["compare", "--split", "--n-jobs", "2", "--out", "{out}"]),
}


def measure_files(counts, compare_counts, work):
    """``train --model natural`` on corpora of ``counts`` utterances of 1 s and
    ``compare --split`` on ``compare_counts`` of 2.5 s, each on a new cache: a table of rows."""
    rows = []
    for name, (seconds, options) in FILES_COMMANDS.items():
        for count in counts if name.startswith("train") else compare_counts:
            folder = work / f"corpus_{count}x{seconds:g}s"
            write_short_corpus(folder, count, seconds, seed=2000)
            out = work / f"files_{name.split()[0]}_{count}"
            cache = work / f"cache_{name.split()[0]}_{count}"
            args = [o.format(out=out) for o in options]
            row = run_measured(headmotion(*args, "--corpus", str(folder), "--cache", str(cache)))
            row.update(name=name, files=count, utterance_seconds=seconds)
            features = ""
            if name == "compare --split":
                timings = json.loads((out / "results.json").read_text())["timings"]
                row["features"] = timings["features"]
                speed = count * seconds / row["features"]
                features = f", features {row['features']:.1f} s ({speed:.0f}x real time)"
            rows.append(row)
            print(
                f"  {name} on {count} utterances of {seconds:g} s: {row['seconds']:.1f} s"
                f"{features}; peak mappings of one process {row['mappings']}; peak memory "
                f"{row['total'] / 1e9:.2f} GB all processes"
            )
    return rows


def report_files(rows, counts):
    """The files axis's target, met or not."""
    ok = True
    print("\n== files axis")
    for name in dict.fromkeys(r["name"] for r in rows):
        mine = [r for r in rows if r["name"] == name]
        first, last = mine[0], mine[-1]
        growth = last["mappings"] - first["mappings"]
        met = growth <= 500
        if (first["files"], last["files"]) == (1000, 10000):  # the target's sizes
            ok &= met
            judged = f"(target <= 500): {verdict(met)}"
        else:
            judged = "(the target is judged from 1,000 to 10,000 utterances)"
        print(
            f"peak mappings {name}: {last['mappings']} at {last['files']} utterances - "
            f"{first['mappings']} at {first['files']} = {growth} {judged}"
        )
        per_file = [r["seconds"] / r["files"] * 1000 for r in mine]
        print(
            f"  {name}: ms per utterance "
            + ", ".join(f"{v:.1f} at {r['files']}" for v, r in zip(per_file, mine))
            + "; peak memory GB "
            + ", ".join(f"{r['total'] / 1e9:.2f}" for r in mine)
        )
    record_data(
        "files_axis",
        [
            {k: r[k] for k in ("name", "files", "seconds", "mappings", "total", "features")
             if k in r}
            for r in rows
        ],
    )  # fmt: skip
    return ok


def _twelve_hours(split):
    """#58's targets at 12 h against 1 h, where both were run: memory and time per hour."""
    at = {r["hours"]: r for r in split}
    if 1 not in at or 12 not in at:
        return True
    memory = at[12]["total"] / at[1]["total"]
    per_hour = (at[12]["seconds"] / 12) / at[1]["seconds"]
    print(
        f"12 h: peak memory {at[12]['total'] / 1e9:.2f} GB / {at[1]['total'] / 1e9:.2f} GB at "
        f"1 h = {memory:.2f} (target <= 1.5): {verdict(memory <= 1.5)}"
    )
    print(
        f"12 h: time per hour of speech {at[12]['seconds'] / 12:.0f} s / {at[1]['seconds']:.0f} "
        f"s at 1 h = {per_hour:.2f} (target <= 1.2): {verdict(per_hour <= 1.2)}; the 12-h "
        f"run took {at[12]['seconds'] / 60:.0f} min"
    )
    return memory <= 1.5 and per_hour <= 1.2


def report(rows, sizes, work):
    """The targets, met or not, and the projections."""
    ok = True
    print("\n== targets")
    for name in dict.fromkeys(r["name"] for r in rows):
        mine = [r for r in rows if r["name"] == name]
        if len(mine) < 2:
            continue
        first, last = mine[0], mine[-1]
        ratio = last["total"] / first["total"]
        limit = 1.2 if "cross" in name else 1.5
        met = ratio <= limit
        ok &= met
        print(
            f"peak memory {name}: {last['total'] / 1e9:.2f} GB at {last['hours']:g} h / "
            f"{first['total'] / 1e9:.2f} GB at {first['hours']:g} h = {ratio:.2f} "
            f"(target <= {limit}, the largest size over the smallest): "
            f"{verdict(met)}"
        )
    split = [r for r in rows if r["name"] == "compare --split"]
    hours = np.array([r["hours"] for r in split])
    for r in split:
        print(
            f"  compare --split at {r['hours']:g} h: {r['seconds']:.0f} s, of which features "
            f"{r['features']:.0f} s and mlp-context {r['mlp_context']:.0f} s (its epochs grow "
            "with the data until it trains by mini-batches)"
        )
    if len(split) >= 2:
        slope = _slope(hours, [r["seconds"] for r in split])
        ok &= slope <= 1.1
        print(
            f"time slope of compare --split over {hours.tolist()} h: {slope:.2f} "
            f"(target <= 1.1): {verdict(slope <= 1.1)}"
        )
        for target in (12, 76):
            memory = _project(hours, [r["total"] for r in split], target)
            wall = _project(hours, [r["seconds"] for r in split], target, slope=slope)
            print(
                f"  projected at {target} h: {wall / 3600:.1f} h of wall time, "
                f"{memory / 1e9:.2f} GB peak memory (all processes)"
            )
    ok &= _twelve_hours(split)
    for r in split[:1]:
        again = r["again"]
        computed = re.search(r"(\d+) utterance\(s\) computed, (\d+) reused", again["stderr"])
        reused = computed is not None and int(computed.group(1)) == 0
        faster = r["seconds"] - again["seconds"]
        met = reused and faster >= r["features"] and r["again_same"]
        ok &= met
        print(
            f"second run at {r['hours']:g} h: {computed.group(0) if computed else '?'}; "
            f"{again['seconds']:.1f} s against {r['seconds']:.1f} s (features took "
            f"{r['features']:.1f} s of the first); same figures: {r['again_same']}: "
            f"{verdict(met)}"
        )
    smallest = split[0]
    corpus = load_corpus(work / f"corpus_{smallest['hours']:g}h")
    in_memory = run_comparison(corpus, evaluation="split", n_jobs=2, verbose=0)
    from sklearn_headmotion.comparison import write_report

    write_report(in_memory, work / "in_memory", overwrite=True)
    same = _figures(work / "in_memory" / "results.json") == _figures(smallest["results"])
    ok &= same
    print(
        f"results of the command equal to run_comparison on the corpus in memory "
        f"({smallest['hours']:g} h): {verdict(same)}"
    )
    return ok


def main():
    parser = benchmark_parser(__doc__)
    parser.add_argument("--sizes", type=float, nargs="+", default=[0.5, 1, 2, 4])
    parser.add_argument("--cv-sizes", type=float, nargs="+", default=[0.5, 1])
    parser.add_argument("--work", help="folder for the corpora and outputs (default: temporary)")
    parser.add_argument(
        "--no-train", action="store_true", help="leave out the train commands (compare only)"
    )
    parser.add_argument("--files", type=int, nargs="+", default=[1000, 3000, 10000])
    parser.add_argument("--compare-files", type=int, nargs="+", default=[1000, 3000])
    parser.add_argument("--axis", choices=("hours", "files", "both"), default="both")
    args = parser.parse_args()
    quick_note(args.quick)
    sizes, cv_sizes = (args.sizes, args.cv_sizes) if not args.quick else ([0.02, 0.03], [])
    counts = args.files if not args.quick else [60, 180]
    compare_counts = args.compare_files if not args.quick else [60]
    ok = True
    with tempfile.TemporaryDirectory(prefix="bench-corpus-scale-") as temporary:
        work = Path(args.work or temporary)
        if args.axis in ("hours", "both"):
            rows = measure(sizes, cv_sizes, work, train=not (args.quick or args.no_train))
            ok &= report(rows, sizes, work)
        if args.axis in ("files", "both"):
            ok &= report_files(measure_files(counts, compare_counts, work), counts)
    print(f"\nall targets: {verdict(ok)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
