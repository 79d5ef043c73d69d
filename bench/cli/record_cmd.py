"""``hil-bench record --line LINE [--line LINE2] -o run.blf``: write a running kernel's
traffic to a log in any python-can format (the suffix picks it; BLF keeps every field, see
docs/logs.md), until the run ends, ``--duration`` passes, or SIGINT/SIGTERM."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from bench.errors import ConfigError
from bench.interrupts import stop_requests
from bench.user_files import output_log, seconds


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("record", help="log a running kernel's lines to a file")
    parser.add_argument("--line", action="append", required=True, help="a line (repeat)")
    parser.add_argument("-o", "--output", type=Path, required=True,
                        help="the log (.blf, .asc, .log, .csv, .trc)")
    parser.add_argument("--duration", type=float, metavar="SECONDS",
                        help="stop after this many seconds of wall time (not bus time)")
    parser.add_argument("--socket", help="kernel socket (default: $HIL_BENCH_SOCKET)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import can

    from bench.bus.client.observers import LineObservers

    output_log(args.output, "-o")
    if args.duration is not None:
        seconds(args.duration, "--duration")
    try:
        writer = can.Logger(str(args.output))
    except ValueError as exc:
        raise ConfigError(f"-o {args.output}: {exc}") from None
    numbered = args.output.suffix.lower() in (".blf", ".asc", ".trc", ".mf4")
    index = {line: i for i, line in enumerate(args.line)}
    count = [0]

    def write(msg: can.Message) -> None:
        if numbered:  # as the kernel's own logs: a line is its index there
            msg.channel = index.get(str(msg.channel), msg.channel)
        writer.on_message_received(msg)
        count[0] += 1

    stopping = stop_requests()
    observers = LineObservers(args.line, [write], "record")
    try:
        observers.attach(args.socket)
    except BaseException:  # no kernel, no such line: no log file either
        writer.stop()
        args.output.unlink(missing_ok=True)
        raise
    try:
        print(f"hil-bench record: {', '.join(args.line)} -> {args.output}", file=sys.stderr,
              flush=True)
        started = time.monotonic()
        end = None if args.duration is None else started + args.duration
        while not stopping and not observers.ended and (end is None or time.monotonic() < end):
            time.sleep(0.1)  # polling the stop conditions; frames flow on the Notifier
    finally:
        observers.detach(0)  # hands over everything already received; the run goes on
        writer.stop()
    print(f"hil-bench record: {count[0]} frames written to {args.output} in "
          f"{time.monotonic() - started:.1f} s of wall time", file=sys.stderr)
    return 0
