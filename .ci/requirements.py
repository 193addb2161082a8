"""Print the project's requirements (one per line): its dependencies and those of EXTRAS.

CI installs them into the oldest-dependency environment ahead of the project itself, so
that the slow part of that install runs in the background without building the project
while another install builds it.

Run: ``python3 .ci/requirements.py plot secure test``
"""

import sys
from pathlib import Path

import tomllib

project = tomllib.loads(
    Path(__file__).resolve().parent.parent.joinpath("pyproject.toml").read_text()
)
project = project["project"]
extras = project.get("optional-dependencies", {})
unknown = [name for name in sys.argv[1:] if name not in extras]
if unknown:
    sys.exit(f"pyproject.toml has no extra {unknown}")
print("\n".join(project["dependencies"] + [r for name in sys.argv[1:] for r in extras[name]]))
