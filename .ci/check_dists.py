"""Check what the built sdist and wheel in folder ARGV[1] hold (CI runs this).

The wheel: the package, its data and the licences, no test package. The sdist: what
``pytest`` needs from it unpacked (the conftest, the helpers, the test data, every test
subfolder), the documentation, the examples, the benchmarks and the licence. Exits 1
with the missing or unwanted paths.
"""

import sys
import tarfile
import zipfile
from pathlib import Path

folder = Path(sys.argv[1])
(wheel,) = folder.glob("*.whl")
(sdist,) = folder.glob("*.tar.gz")
problems = []

wheel_names = zipfile.ZipFile(wheel).namelist()
problems += [f"wheel holds a test package: {n}" for n in wheel_names if "/tests/" in n]
if not any(n.endswith(".dist-info/licenses/LICENSE") for n in wheel_names):
    problems.append("wheel has no LICENSE in its .dist-info/licenses")
for data in ("systems/pretrained/natural.json", "metrics/data/reference_population.json"):
    if not any(n.endswith(data) for n in wheel_names):
        problems.append(f"wheel lacks {data}")

with tarfile.open(sdist) as archive:
    sdist_names = {name.split("/", 1)[1] for name in archive.getnames() if "/" in name}
tests = sorted(p.relative_to("tests").as_posix() for p in Path("tests").rglob("*") if p.is_file())
needed = [f"tests/{name}" for name in tests if "__pycache__" not in name]
needed += ["LICENSE", "CHANGES.rst", "CITATION.cff", "README.md", "docs/conf.py"]
needed += [f"examples/{p.name}" for p in Path("examples").glob("*.py")]
needed += [f"benchmarks/{p.name}" for p in Path("benchmarks").glob("*.py")]
problems += [f"sdist lacks {name}" for name in needed if name not in sdist_names]

print(f"{wheel.name}: {len(wheel_names)} files; {sdist.name}: {len(sdist_names)} files")
if problems:
    print("\n".join(problems), file=sys.stderr)
    sys.exit(1)
