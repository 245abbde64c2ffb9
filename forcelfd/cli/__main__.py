"""``python -m forcelfd.cli`` (the same as ``python -m forcelfd``)."""

import sys

from .commands import main

sys.exit(main())
