"""``hil-bench busload``: worst-case load and response times of a DBC's cyclic messages."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from bench.cli.emulate_cmd import pairs
from bench.errors import ConfigError
from bench.timing.busload import bus_load


def add_parser(commands: Any) -> None:
    parser = commands.add_parser(
        "busload", help="static bus load and worst-case response times (Davis et al. 2007)",
    )
    parser.add_argument("dbc", type=Path)
    parser.add_argument("--bitrate", type=int, default=1_000_000)
    parser.add_argument("--jitter", action="append", default=[], metavar="MSG=US",
                        help="queuing jitter of a message in microseconds")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    try:
        jitter = {name: float(us) for name, us in pairs(args.jitter, "--jitter").items()}
    except ValueError:
        raise ConfigError("--jitter MSG=US takes a number of microseconds") from None
    if not 5_000 <= args.bitrate <= 1_000_000:
        raise ConfigError("--bitrate must be within classic CAN's 5000..1000000 bit/s")
    result = bus_load(args.dbc, args.bitrate, jitter)
    table = Table(title=f"{args.dbc.name} at {args.bitrate} bit/s: worst-case load "
                  f"{100 * result.load:.1f} %")
    for column in ("message", "ID", "DLC", "period ms", "bits", "C us", "load %", "R us",
                   "slack us", ""):
        table.add_column(column, justify="left" if column in ("message", "") else "right")
    for r in result.results:
        table.add_row(
            r.name, f"0x{r.can_id:X}", str(r.dlc), f"{r.period_ns / 1e6:g}", str(r.bits),
            f"{r.wcet_ns / 1000:.0f}", f"{100 * r.utilisation:.2f}",
            "unbounded" if r.response_ns is None else f"{r.response_ns / 1000:.0f}",
            "-" if r.slack_ns is None else f"{r.slack_ns / 1000:.0f}",
            "MISS" if r.misses_deadline else "ok",
        )
    console = Console()
    console.print(table)
    if result.event_messages:
        console.print(f"not analysed (no GenMsgCycleTime): {', '.join(result.event_messages)}")
    misses = result.misses
    if misses:
        console.print(f"{len(misses)} message(s) can miss their deadline: "
                      f"{', '.join(r.name for r in misses)}")
        return 1
    return 0
