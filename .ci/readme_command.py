"""Print the README's command number N (1: install and compare, 2: the tests).

The commands are the first two ``bash`` blocks under the README's "Two commands"
heading, so CI runs exactly what a new user copies.
"""

import re
import sys
from pathlib import Path

text = Path(__file__).resolve().parent.parent.joinpath("README.md").read_text()
section = text.split("## Two commands", 1)[1].split("\n## ", 1)[0]
blocks = re.findall(r"```bash\n(.*?)```", section, flags=re.S)
if len(blocks) < 2:
    sys.exit("README.md: the 'Two commands' section needs two ```bash blocks")
print(blocks[int(sys.argv[1]) - 1].strip())
