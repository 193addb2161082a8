"""Rebuild the built-in models (``sklearn_headmotion/systems/pretrained/*.json``).

They are fitted on the real development clips (``hdtf_clips`` and ``cnn_anchor``),
which are not in the repository: give their folder. The files hold fitted parameters
only; ``tests/systems/test_pretrained.py`` checks that the shipped files equal what
this script writes from the same clips.

Run: python scripts/build_pretrained.py [REAL_DEV_FOLDER]
(default: ../shared/data/real_dev beside the repository)
"""

import argparse
import sys
from pathlib import Path

from sklearn_headmotion.systems._pretrained import build_pretrained, write_pretrained

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("real_dev", nargs="?", default=ROOT.parent / "shared/data/real_dev")
    args = parser.parse_args(argv)
    if not Path(args.real_dev).is_dir():
        print(f"the real development clips are not at {args.real_dev}", file=sys.stderr)
        return 1
    systems, data = build_pretrained(args.real_dev)
    out = ROOT / "sklearn_headmotion" / "systems" / "pretrained"
    for name, system in systems.items():
        path = write_pretrained(system, out / f"{name}.json", data=data, overwrite=True)
        print(f"wrote {path} ({Path(path).stat().st_size} bytes)")
    print(f"trained on {data}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
