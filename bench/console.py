"""The console every command prints its tables on.

On a terminal, rich fits tables to its width. Anywhere else (a pipe, a file, a CI log) rich
would assume 80 columns and cut or fold values to fit; there the console is as wide as the
widest table needs instead, so piped output is complete. ``COLUMNS``, when set, still wins.
"""

from __future__ import annotations

import os
import sys
from typing import TextIO

from rich.console import Console

UNBOUNDED_WIDTH = 10_000  # wider than any table the bench prints; tables take what they need


def console(file: TextIO | None = None) -> Console:
    out = file or sys.stdout
    terminal = out.isatty()
    width = None if terminal or os.environ.get("COLUMNS") else UNBOUNDED_WIDTH
    return Console(file=out, width=width, soft_wrap=not terminal)
