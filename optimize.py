"""Command-line entry point: ``python optimize.py --help`` (also installed as ``pardesign``)."""

from __future__ import annotations

import sys

from pardesign.app.cli import main

if __name__ == "__main__":
    sys.exit(main())
