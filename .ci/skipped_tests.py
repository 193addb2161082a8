"""Print the node ids of the tests a pytest run skipped, from its JUnit XML report.

CI runs the README's test command first (no extras, no slow tests), then, with the
extras installed, exactly the tests that it skipped, slow ones included: every test runs
once, in the environment that can run it.

Run: ``python3 .ci/skipped_tests.py REPORT.xml``
"""

import sys
import xml.etree.ElementTree as ET

for case in ET.parse(sys.argv[1]).getroot().iter("testcase"):
    if case.find("skipped") is None:
        continue
    if not case.get("classname"):  # a whole module skipped at collection: its name
        print(case.get("name").replace(".", "/") + ".py")
        continue
    module = case.get("classname").replace(".", "/")
    # A test in a class: its classname ends with the class, which is not part of the path.
    parts = module.split("/")
    path = "/".join(p for p in parts if not p[:1].isupper())
    classes = [p for p in parts if p[:1].isupper()]
    print("::".join([f"{path}.py", *classes, case.get("name")]))
