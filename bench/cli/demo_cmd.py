"""``hil-bench demo``: the demo network on the simulated bus, with a short summary."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from bench.bus.config import CLOCKS
from bench.bus.server.summary import print_summary
from bench.console import console
from bench.demo import run_demo
from bench.errors import ConfigError
from bench.user_files import output_log, seconds


def add_parser(commands: Any) -> None:
    parser = commands.add_parser(
        "demo",
        help="run the demo network: N periodic node processes on one 1 Mbit/s line",
    )
    parser.add_argument("--nodes", type=int, default=16, help="node processes (1..64)")
    parser.add_argument("--duration", type=float, default=2.0, metavar="SECONDS",
                        help="bus time to run (default 2 s)")
    parser.add_argument("--seed", type=int, default=1,
                        help="seed of the nodes' payloads and phases")
    parser.add_argument("--clock", choices=CLOCKS, default="virtual",
                        help="virtual (deterministic, as fast as it goes) or realtime")
    parser.add_argument("--log", type=Path, help="bus log file (.log, .asc, .blf, ...)")
    parser.add_argument("--aligned", action="store_true",
                        help="give each node one phase for both frames (one wake per period)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if not 1 <= args.nodes <= 64:
        raise ConfigError("--nodes takes 1..64")
    seconds(args.duration, "--duration")
    if args.log is not None:
        output_log(args.log, "--log")
    out = console()
    out.print(f"demo: {args.nodes} node processes, 2 frames each at 250 Hz, "
              f"{args.duration:g} s of bus time, {args.clock} clock, seed {args.seed}")
    result = run_demo(args.nodes, args.duration, args.seed, args.clock, args.log, args.aligned)
    print_summary(result.report, out)
    failed = [code for code in result.node_exit_codes if code != 0]
    out.print(f"wall time {result.wall_s:.2f} s including process start-up; "
              f"{len(result.node_exit_codes) - len(failed)}/{args.nodes} nodes ended cleanly")
    return 1 if failed or result.report["departures"] else 0
