"""What an install weighs: the package and each extra in a fresh virtual environment.

Builds a wheel of this checkout, installs it into a new virtual environment as a user
would (``pip install sklearn_headmotion-*.whl``, no pip cache), measures the environment's
size on disk, then installs each extra on top (:data:`EXTRAS`, in that order) and
measures what it added. The README's install table is written from this benchmark's
results file (``benchmarks/readme_tables.py``).

No target: the figures are what a user downloads and keeps. With ``--quick``: the
package alone (``--no-deps``: nothing downloaded, the dependencies not measured), into a
temporary folder; CI installs the wheel with its dependencies in a fresh environment of
its own anyway.

Run: ``python benchmarks/bench_install.py`` (a few minutes, most of it downloading).
"""

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _bench import benchmark_parser, quick_note, record_data

ROOT = Path(__file__).resolve().parent.parent
#: The extras measured, in the order they are installed (each on top of the last).
EXTRAS = ("plot", "secure", "render", "video", "cluster", "avatar", "microphone")


def _size_mb(folder):
    """Bytes of every file under ``folder``, in MB (10**6)."""
    total = 0
    for root, _, files in os.walk(folder):
        for name in files:
            path = os.path.join(root, name)
            if not os.path.islink(path):
                total += os.path.getsize(path)
    return total / 1e6


def _pip(venv, *args):
    environment = {**os.environ, "PIP_NO_CACHE_DIR": "1", "PIP_DISABLE_PIP_VERSION_CHECK": "1"}
    start = time.perf_counter()
    subprocess.run(
        [str(venv / "bin" / "pip"), "install", "--quiet", *args], check=True, env=environment
    )
    return time.perf_counter() - start


def main():
    args = benchmark_parser(__doc__).parse_args()
    quick_note(args.quick)
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        subprocess.run(
            [sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", folder, ROOT],
            check=True,
        )
        wheel = next(folder.glob("sklearn_headmotion-*.whl"))
        venv = folder / "venv"
        subprocess.run([sys.executable, "-m", "venv", venv], check=True)
        empty = _size_mb(venv)
        seconds = _pip(venv, *(["--no-deps"] if args.quick else []), str(wheel))
        core = _size_mb(venv) - empty
        print(f"{'install':28s}{'adds (MB)':>10s}{'seconds':>9s}")
        label = "the package alone" if args.quick else "the package (core)"
        print(f"{label:28s}{core:10.1f}{seconds:9.0f}")
        sizes = [{"install": "core", "mb": round(core, 1), "seconds": round(seconds)}]
        previous = _size_mb(venv)
        for extra in () if args.quick else EXTRAS:
            seconds = _pip(venv, f"{wheel}[{extra}]")
            now = _size_mb(venv)
            print(f"{'+ [' + extra + ']':28s}{now - previous:10.0f}{seconds:9.0f}")
            added = round(now - previous, 1)
            sizes.append({"install": extra, "mb": added, "seconds": round(seconds)})
            previous = now
    print("(each extra: what it adds on top of the ones above it)")
    record_data("sizes", sizes)


if __name__ == "__main__":
    main()
