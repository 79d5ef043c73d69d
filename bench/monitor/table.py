"""The monitor's table (rich): one section per line, one row per message."""

from __future__ import annotations

from typing import Any

from rich.console import Group
from rich.table import Table

MAX_VALUES = 4


def fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def render(snapshot: dict[str, Any], expand: bool = True) -> Group:
    """``expand``: as wide as the terminal (the live view); a snapshot printed to a file or a
    pipe takes the width its columns need (expanded, it took the console's 10,000)."""
    tables = []
    for line, stats in snapshot.items():
        table = Table(title=f"{line}: load {stats['load_percent']:.1f} %, {stats['frames']} "
                            f"frames, {stats['error_frames']} error frames over "
                            f"{stats['span_s']:.2f} s", title_justify="left", expand=expand)
        for column, justify in (("message", "left"), ("count", "right"), ("rate Hz", "right"),
                                ("period ms", "right"), ("cycle ms", "right"),
                                ("jitter p99 us", "right"), ("last values", "left"),
                                ("violations", "left")):
            table.add_column(column, justify=justify)  # type: ignore[arg-type]
        for name, row in stats["messages"].items():
            values = ", ".join(f"{k}={fmt(v)}" for k, v in list(row["last"].items())[:MAX_VALUES])
            bad = ", ".join(f"{k} {n}" for k, n in row["violations"].items())
            table.add_row(name, str(row["count"]), fmt(row.get("rate_hz", "")),
                          fmt(row.get("period_mean_ms", "")), fmt(row["cycle_ms"] or "-"),
                          fmt(row.get("jitter_p99_us", "")), values,
                          f"[red]{bad}[/]" if bad else "")
        for frame_id, kinds in stats["unknown"].items():
            table.add_row(f"[yellow]{frame_id} (unknown)[/]", str(sum(kinds.values())), "", "",
                          "", "", "", "")
        tables.append(table)
    return Group(*tables)
