"""``hil-bench bridge``: a line of a realtime kernel joined to an external python-can bus both
ways (:mod:`bench.bridge`), so that a real board or an adapter takes part in an emulated
network. Runs until the kernel's run ends, ``--duration`` seconds, or SIGINT/SIGTERM, then
prints what crossed."""

from __future__ import annotations

import argparse
from contextlib import nullcontext
from pathlib import Path
from typing import Any

from bench.bridge import READY_PREFIX
from bench.cli.emulate_cmd import pairs
from bench.errors import ConfigError
from bench.user_files import seconds


def add_parser(commands: Any) -> None:
    parser = commands.add_parser(
        "bridge", help="join a line of a realtime kernel to a python-can bus (both ways)")
    parser.add_argument("--line", required=True, help="the kernel's CAN line, e.g. palexo.left")
    parser.add_argument("--to", required=True, metavar="INTERFACE:CHANNEL",
                        help="the external bus, e.g. socketcan:vcan0, pcan:PCAN_USBBUS1, "
                             "udp_multicast:239.74.0.1")
    parser.add_argument("--bus-kwarg", action="append", default=[], metavar="KEY=VALUE",
                        help="an option of the external bus (e.g. bitrate=1000000); repeat")
    parser.add_argument("--filter", action="append", default=[], metavar="ID:MASK[:std|ext]",
                        help="only frames matching one of these cross (both ways); repeat")
    parser.add_argument("--log", type=Path, metavar="FILE.csv",
                        help="every crossing frame with the host's time and the bus time")
    parser.add_argument("--duration", type=float, metavar="SECONDS",
                        help="stop after this many seconds of wall time")
    parser.add_argument("--socket", help="kernel socket (default: $HIL_BENCH_SOCKET)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bench.bridge import Bridge, log_file, open_external, open_line, parse_filter
    from bench.interrupts import stop_requests
    from bench.user_files import output_file

    filters = [parse_filter(text) for text in args.filter] or None
    if args.duration is not None:
        seconds(args.duration, "--duration")
    if args.log is not None:
        output_file(args.log, "--log")
    line = open_line(args.line, args.socket)
    try:
        if not line.realtime:
            raise ConfigError("hil-bench bridge needs a kernel in --clock realtime: a virtual "
                              "line runs ahead of the wall clock the external bus lives in")
        external = open_external(args.to, pairs(args.bus_kwarg, "--bus-kwarg"))
        try:
            with log_file(args.log) or nullcontext() as log:
                bridge = Bridge(line, external, filters, log)
                stopping = stop_requests()
                print(f"{READY_PREFIX}line {args.line} <-> {args.to}", flush=True)
                bridge.run(args.duration, lambda: bool(stopping))
        finally:
            external.shutdown()
    finally:
        line.shutdown()
    counts = bridge.counts
    print(f"line {args.line} <-> {args.to}: {counts['to_external']} frames to the external bus, "
          f"{counts['to_line']} onto the line, {counts['echoes_dropped']} echoes dropped, "
          f"{counts['filtered']} filtered out" + (f"; {line.ended}" if line.ended else ""))
    return 0
