"""``hil-bench record --line LINE [--line LINE2] -o run.blf``: write a running kernel's
traffic to a log in any python-can format (the suffix picks it; BLF keeps every field, see
docs/logs.md), until the run ends, ``--duration`` passes, or SIGINT/SIGTERM."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path
from types import FrameType
from typing import Any

from bench.errors import ConfigError


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("record", help="log a running kernel's lines to a file")
    parser.add_argument("--line", action="append", required=True, help="a line (repeat)")
    parser.add_argument("-o", "--output", type=Path, required=True,
                        help="the log (.blf, .asc, .log, .csv, .trc)")
    parser.add_argument("--duration", type=float, metavar="SECONDS",
                        help="stop after this many seconds of wall time")
    parser.add_argument("--socket", help="kernel socket (default: $HIL_BENCH_SOCKET)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import can

    if not args.output.parent.is_dir():
        raise ConfigError(f"-o {args.output}: no directory {args.output.parent}")
    if args.duration is not None and args.duration <= 0:
        raise ConfigError("--duration must be a positive number of seconds")
    buses = [can.Bus(interface="simcan", channel=line, socket=args.socket, quiet_end=True,
                     name=f"record-{line}") for line in args.line]
    numbered = args.output.suffix.lower() in (".blf", ".asc", ".trc", ".mf4")
    index = {line: i for i, line in enumerate(args.line)}
    try:
        writer = can.Logger(str(args.output))
    except ValueError as exc:
        for bus in buses:
            bus.shutdown()
        raise ConfigError(f"-o {args.output}: {exc}") from None
    count = [0]

    def write(msg: can.Message) -> None:
        if numbered:  # as the kernel's own logs: a line is its index there
            msg.channel = index.get(str(msg.channel), msg.channel)
        writer.on_message_received(msg)
        count[0] += 1

    stopping: list[int] = []

    def stop(signum: int, _frame: FrameType | None) -> None:
        stopping.append(signum)

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, stop)
    notifier = can.Notifier(buses, [write], timeout=0.1)
    end = None if args.duration is None else time.monotonic() + args.duration
    print(f"hil-bench record: {', '.join(args.line)} -> {args.output}", file=sys.stderr,
          flush=True)
    try:
        while not stopping and (end is None or time.monotonic() < end):
            if all(getattr(bus, "ended", None) for bus in buses):
                time.sleep(0.3)  # let the notifier hand over what was already received
                break
            time.sleep(0.1)
    finally:
        notifier.stop(timeout=5)
        for bus in buses:
            bus.shutdown()
        writer.stop()
    print(f"hil-bench record: {count[0]} frames written to {args.output}", file=sys.stderr)
    return 0
