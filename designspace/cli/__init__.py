"""Command line: one sub-command per public capability, each a thin call into the library.

Errors print one line to stderr and exit with status 2; ``--json`` prints machine-readable output.
May import: everything below it; nothing imports the CLI (the app calls the library and
:mod:`designspace.reporting` directly).
"""

from .main import build_parser, main

__all__ = ["build_parser", "main"]
