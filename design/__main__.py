"""``python -m pardesign ...``: the command line (as ``pardesign`` and ``optimize.py``)."""

import sys

from pardesign.app.cli import main

sys.exit(main())
