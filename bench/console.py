"""The console every command prints its tables on.

On a terminal, rich fits tables to its width. Anywhere else (a pipe, a file, a CI log) rich
would assume 80 columns and cut or fold values to fit; there the console is as wide as the
widest table needs instead, so piped output is complete. ``COLUMNS``, when set, still wins.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from typing import TextIO

from rich.console import Console
from rich.table import Table

UNBOUNDED_WIDTH = 10_000  # wider than any table the bench prints; tables take what they need


class _Console(Console):
    def on_broken_pipe(self) -> None:
        """rich exits 1 when the reader goes away (``| head``), as a failed verdict does: the
        bench's one rule for a closed pipe is in ``bench.cli.main`` instead."""
        self.quiet = True
        raise BrokenPipeError


def console(file: TextIO | None = None) -> Console:
    out = file or sys.stdout
    terminal = out.isatty()
    width = None if terminal or os.environ.get("COLUMNS") else UNBOUNDED_WIDTH
    return _Console(file=out, width=width, soft_wrap=not terminal)


RICH_ROWS = 500  # rich lays a table out at about 1 ms a row: longer ones are aligned text


def print_table(out: Console, title: str, columns: Sequence[tuple[str, str]],
                rows: Sequence[Sequence[str]]) -> None:
    """A table of plain-text cells (``columns``: name and ``left`` or ``right``): rich's up to
    :data:`RICH_ROWS` rows, the same columns as aligned text beyond (a DBC of 10,000 messages
    took rich 34 s to print)."""
    if len(rows) <= RICH_ROWS:
        table = Table(title=title)
        for name, justify in columns:
            table.add_column(name, justify="left" if justify == "left" else "right")
        for row in rows:
            table.add_row(*row)
        out.print(table)
        return
    widths = [max(len(name), *(len(row[k]) for row in rows))
              for k, (name, _) in enumerate(columns)]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(cell.ljust(w) if justify == "left" else cell.rjust(w)
                         for cell, w, (_, justify) in zip(cells, widths, columns, strict=True)
                         ).rstrip()

    text = [title, line([name for name, _ in columns]), line(["-" * w for w in widths])]
    out.file.write("\n".join([*text, *map(line, rows)]) + "\n")
