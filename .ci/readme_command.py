"""Print the README's command number N (1: install and compare, 2: the tests), or with
``python`` its Python example.

The commands are the first two ``bash`` blocks under the README's "Two commands"
heading, so CI runs exactly what a new user copies; the Python example is the first
``python`` block.
"""

import re
import sys
from pathlib import Path

text = Path(__file__).resolve().parent.parent.joinpath("README.md").read_text()
if sys.argv[1] == "python":
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    if not blocks:
        sys.exit("README.md has no ```python block")
    print(blocks[0].strip())
    sys.exit()
section = text.split("## Two commands", 1)[1].split("\n## ", 1)[0]
blocks = re.findall(r"```bash\n(.*?)```", section, flags=re.S)
if len(blocks) < 2:
    sys.exit("README.md: the 'Two commands' section needs two ```bash blocks")
print(blocks[int(sys.argv[1]) - 1].strip())
