"""``hil-bench busload``: worst-case load and response times of a DBC's cyclic messages."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from bench.cli.emulate_cmd import pairs
from bench.console import console, print_table
from bench.errors import ConfigError
from bench.timing.busload import BusLoad, bus_load


def add_parser(commands: Any) -> None:
    parser = commands.add_parser(
        "busload", help="static bus load and worst-case response times (Davis et al. 2007)",
    )
    parser.add_argument("dbc", type=Path, nargs="+",
                        help="one or more DBC files (one line each, one table each)")
    parser.add_argument("--bitrate", type=int, default=1_000_000,
                        help="the lines' bitrate in bit/s (default 1000000)")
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
    results = [bus_load(path, args.bitrate, jitter, check_jitter=len(args.dbc) == 1)
               for path in args.dbc]
    known = {r.name for result in results for r in result.results} | {
        name for result in results for name in result.event_messages}
    unknown = sorted(set(jitter) - known)
    if unknown:
        raise ConfigError(f"--jitter for unknown messages: {', '.join(unknown)}")
    out = console()
    misses = 0
    for result in results:
        print_result(out, result)
        misses += len(result.misses)
    return 1 if misses else 0


def print_result(out: Any, result: BusLoad) -> None:
    columns = [(name, "left" if name in ("message", "") else "right") for name in (
        "message", "ID", "DLC", "period ms", "bits", "C us", "load %", "R us", "slack us", "")]
    rows = [(r.name, f"0x{r.can_id:X}", str(r.dlc), f"{r.period_ns / 1e6:g}", str(r.bits),
             f"{r.wcet_ns / 1000:.0f}", f"{100 * r.utilisation:.2f}",
             "unbounded" if r.response_ns is None else f"{r.response_ns / 1000:.0f}",
             "-" if r.slack_ns is None else f"{r.slack_ns / 1000:.0f}",
             "MISS" if r.misses_deadline else "ok") for r in result.results]
    print_table(out, f"{result.dbc.name} at {result.bitrate} bit/s: worst-case load "
                     f"{100 * result.load:.1f} %", columns, rows)
    if not result.results:
        out.print(f"warning: no message of {result.dbc} has a GenMsgCycleTime: there is no "
                  "cyclic traffic to analyse, so the load is 0 %")
    if result.event_messages:
        out.print(f"not analysed (no GenMsgCycleTime): {some(result.event_messages)}")
    misses = result.misses
    if misses:
        out.print(f"{len(misses)} message(s) can miss their deadline: "
                  f"{some([r.name for r in misses])}")


NAMES_SHOWN = 20


def some(names: list[str]) -> str:
    """The first names, and how many more (the table has them all)."""
    more = len(names) - NAMES_SHOWN
    return ", ".join(names[:NAMES_SHOWN]) + (f" and {more} more (in the table)" if more > 0
                                             else "")
