"""The command line: ``forcelfd`` / ``python -m forcelfd`` (:mod:`forcelfd.cli.commands`).

Exit status 0 on success; on bad input or usage 2, with one line on stderr starting ``forcelfd: error:``.
"""

from .commands import PROG, build_parser, main

__all__ = ["PROG", "build_parser", "main"]
