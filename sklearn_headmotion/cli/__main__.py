"""``python -m sklearn_headmotion.cli``: the ``headmotion`` command."""

import sys

from ._main import main

sys.exit(main())
