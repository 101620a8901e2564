"""Runs the CLI: `python -m leaftwin ...`."""

import sys

from leaftwin.cli import main

sys.exit(main())
