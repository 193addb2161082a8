"""Print the project's requirements (one per line): its dependencies and those of EXTRAS.

CI installs them into the oldest-dependency environment ahead of the project itself, so
that the slow part of that install runs in the background without building the project
while another install builds it.

``--extras-only`` leaves the project's own dependencies out (CI downloads the extras'
ahead of their install with it).

Run: ``python3 .ci/requirements.py [--extras-only] plot secure test``
"""

import sys
from pathlib import Path

import tomllib

project = tomllib.loads(
    Path(__file__).resolve().parent.parent.joinpath("pyproject.toml").read_text()
)
project = project["project"]
extras = project.get("optional-dependencies", {})
names = [name for name in sys.argv[1:] if name != "--extras-only"]
unknown = [name for name in names if name not in extras]
if unknown:
    sys.exit(f"pyproject.toml has no extra {unknown}")
own = [] if "--extras-only" in sys.argv[1:] else project["dependencies"]


def requirements_of(name):
    """An extra's requirements; one that names another of the project's own extras
    (``sklearn-headmotion[render]``) brings that one's, not the project from an index."""
    for requirement in extras[name]:
        if requirement.startswith(project["name"] + "["):
            inner = requirement.split("[", 1)[1].split("]", 1)[0].split(",")
            yield from (r for other in inner for r in requirements_of(other.strip()))
        else:
            yield requirement


listed = [r for name in names for r in requirements_of(name)]
print("\n".join(dict.fromkeys(own + listed)))
