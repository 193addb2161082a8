"""Rebuild the built-in models (``sklearn_headmotion/systems/pretrained/*.json``).

They are fitted on every real development recording: the clips with pose
(``hdtf_clips`` and ``cnn_anchor``) and the real talking videos, tracked by the
package's tracker (those among the clips left out). Neither is in the repository: give
their folders. Needs the ``video`` extra. The files hold fitted parameters only;
``tests/systems/test_pretrained.py`` checks that the shipped files equal what this
script writes from the same recordings.

Run: python scripts/build_pretrained.py [REAL_DEV_FOLDER [VIDEOS_FOLDER]]
(default: ../shared/data/real_dev and ../shared/data/real_dev_videos beside the
repository)
"""

import argparse
import sys
from pathlib import Path

from sklearn_headmotion.systems._pretrained import build_pretrained, write_pretrained

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("real_dev", nargs="?", default=ROOT.parent / "shared/data/real_dev")
    parser.add_argument("videos", nargs="?", default=ROOT.parent / "shared/data/real_dev_videos")
    args = parser.parse_args(argv)
    for folder in (args.real_dev, args.videos):
        if not Path(folder).is_dir():
            print(f"the real development recordings are not at {folder}", file=sys.stderr)
            return 1
    systems, data = build_pretrained(args.real_dev, videos=args.videos)
    out = ROOT / "sklearn_headmotion" / "systems" / "pretrained"
    for name, system in systems.items():
        path = write_pretrained(system, out / f"{name}.json", data=data, overwrite=True)
        print(f"wrote {path} ({Path(path).stat().st_size} bytes)")
    print(f"trained on {data}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
