"""``hil-bench monitor``: a live table of one or more lines (any python-can bus): per message
count, rate, period and jitter against GenMsgCycleTime, last values and the frame-content
checker's violations; per line load and error frames. ``--snapshot SECONDS`` watches that long
and prints the table once (or ``--format json``), for scripts and tests without a terminal."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any

from bench.cli.dbc_args import HELP, DbcMap
from bench.errors import ConfigError
from bench.interrupts import stop_requests
from bench.user_files import seconds

READY_PREFIX = "hil-bench monitor: watching "


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("monitor", help="live table of the traffic on one or more lines")
    parser.add_argument("--dbc", action="append", required=True,
                        metavar="[CHANNEL[:NAME]=]FILE", help=HELP)
    parser.add_argument("--interface", default="simcan", help="python-can interface")
    parser.add_argument("--socket", help="on simcan: the kernel's socket (default: "
                        "$HIL_BENCH_SOCKET, else the per-user default)")
    parser.add_argument("--channel", action="append", required=True,
                        help="a line or channel to watch (repeat for more)")
    parser.add_argument("--snapshot", type=float, metavar="SECONDS",
                        help="watch this long, print once and exit (no live display)")
    parser.add_argument("--format", choices=("table", "json"), default="table",
                        help="with --snapshot: a table or JSON")
    parser.add_argument("--refresh", type=float, default=4.0, help="live updates per second")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import can

    from bench.monitor.stats import BusMonitor
    from bench.monitor.table import render

    if args.snapshot is not None:
        seconds(args.snapshot, "--snapshot")
    if not math.isfinite(args.refresh) or args.refresh <= 0:
        raise ConfigError(f"--refresh {args.refresh:g}: give a number of updates per second, "
                          "more than 0")
    described = DbcMap.parse(args.dbc).require(args.channel)
    monitor = BusMonitor({channel: item.db for channel, item in described.items()})
    if args.socket and args.interface != "simcan":
        raise ConfigError("--socket is the simcan kernel's; other interfaces take --channel")
    extra: dict[str, Any] = {"quiet_end": True} if args.interface == "simcan" else {}
    if args.socket:
        extra["socket"] = args.socket
    buses = []
    try:
        for channel in args.channel:
            try:
                buses.append(can.Bus(interface=args.interface, channel=channel, **extra))
            except (can.CanError, ValueError, OSError) as exc:
                raise ConfigError(f"cannot open {args.interface} channel {channel}: {exc}") \
                    from None
        notifier = can.Notifier(buses, [monitor], timeout=0.1)
        try:
            watch(monitor, render, args)
        finally:
            notifier.stop(timeout=2)
    finally:
        for bus in buses:
            bus.shutdown()
    return 0


def watch(monitor: Any, render: Any, args: argparse.Namespace) -> None:
    from rich.live import Live

    from bench.console import console

    stopping = stop_requests()
    print(f"{READY_PREFIX}{', '.join(args.channel)}", file=sys.stderr, flush=True)
    if args.snapshot is not None:
        deadline = time.monotonic() + args.snapshot
        while not stopping and time.monotonic() < deadline:
            time.sleep(0.05)
        snapshot = monitor.snapshot()
        if args.format == "json":
            print(json.dumps(snapshot, indent=1, default=str))
        else:
            console().print(render(snapshot, expand=sys.stdout.isatty()))
        return
    with Live(render(monitor.snapshot()), refresh_per_second=args.refresh,
              screen=False) as live:
        while not stopping:
            time.sleep(1.0 / args.refresh)
            live.update(render(monitor.snapshot()))
