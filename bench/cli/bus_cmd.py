"""``hil-bench bus``: run a kernel in the foreground that owns CAN lines and the clock."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from bench.bus.config import CLOCKS, KernelConfig, LineSpec, SerialSpec
from bench.bus.fault_spec import parse_fault
from bench.bus.paths import resolve_socket_path
from bench.bus.server.kernel_main import serve
from bench.bus.server.summary import print_summary
from bench.errors import ConfigError
from bench.units import NS_PER_S
from bench.user_files import output_file, output_log, seconds


def add_parser(commands: Any) -> None:
    parser = commands.add_parser(
        "bus",
        help="run the simulated CAN network (the kernel) in the foreground",
        description="Own named CAN lines and the bus clock; participants connect over a "
        "Unix socket. Stops cleanly on SIGINT/SIGTERM or at --until.",
    )
    parser.add_argument(
        "--line", action="append", default=[], metavar="NAME[:BITRATE]",
        help="a CAN line, e.g. palexo.left:1000000 (repeat for more lines)",
    )
    parser.add_argument("--no-lines", action="store_true",
                        help="no CAN line: the plant's signals, serial links and the run's "
                             "clock only (what a run keeps when every line is on a python-can "
                             "bus)")
    parser.add_argument(
        "--serial", action="append", default=[], metavar="NAME[:BAUD]",
        help="a serial link (UART, 8N1), e.g. gui:115200 (repeat for more)",
    )
    parser.add_argument("--clock", choices=CLOCKS, default="virtual",
                        help="virtual: as fast as the participants allow, deterministic; "
                             "realtime: paced to the wall clock")
    parser.add_argument("--socket", type=Path, help="socket path (default: $HIL_BENCH_SOCKET "
                        "or the per-user default)")
    parser.add_argument("--participants", type=int, default=0, metavar="N",
                        help="hold bus time at 0 until N timed participants have joined")
    parser.add_argument("--until", type=float, metavar="SECONDS",
                        help="end the run at this bus time")
    parser.add_argument("--watchdog", type=float, default=10.0, metavar="SECONDS",
                        help="wall time a woken participant may take before it is removed")
    parser.add_argument("--tx-queue", type=int, default=64, metavar="FRAMES",
                        help="transmit queue slots per participant and line (default 64)")
    parser.add_argument("--log", type=Path, help="bus log of all lines (.log, .asc, .blf, ...)")
    parser.add_argument("--stats", type=Path, help="write the end-of-run report as JSON")
    parser.add_argument("--fault", action="append", default=[], metavar="SPEC",
                        help="a fault the kernel injects, KIND:TARGET@TIME[+DURATION][,k=v] "
                             "(crash, hang, babble, bus-off, error-frames; docs/faults.md)")
    parser.add_argument("--config", metavar="JSON", help="the whole configuration as the "
                        "bench's runner writes it (KernelConfig.to_json), instead of the options")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    config = KernelConfig.from_json(args.config) if args.config else from_options(args)
    if config.log_path is not None:
        output_log(config.log_path, "--log")
    if config.stats_path is not None:
        output_file(config.stats_path, "--stats")
    report = serve(config, announce=True)
    print_summary(report)
    if config.stats_path:
        config.stats_path.write_text(json.dumps(report, indent=2, sort_keys=True))
    return 0


def from_options(args: argparse.Namespace) -> KernelConfig:
    if bool(args.line) == args.no_lines:
        raise ConfigError("hil-bench bus: give at least one --line NAME[:BITRATE], or "
                          "--no-lines (and no --line) for a kernel of signals and serial links")
    if args.until is not None:
        seconds(args.until, "--until", zero=True)
    seconds(args.watchdog, "--watchdog")
    return KernelConfig(
        lines=[LineSpec.parse(text) for text in args.line],
        clock=args.clock,
        socket_path=resolve_socket_path(args.socket),
        participants=args.participants,
        until_ns=None if args.until is None else round(args.until * NS_PER_S),
        watchdog_s=args.watchdog,
        log_path=args.log,
        stats_path=args.stats,
        tx_queue=args.tx_queue,
        serial=[SerialSpec.parse(text) for text in args.serial],
        faults=[parse_fault(text) for text in args.fault],
    )
