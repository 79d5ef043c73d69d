"""The options every command that runs a network shares (``run SCENARIO``, ``up SYSTEM``):
the clock, where the log, the report and the recording go, and the kernel's socket."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_run_options(parser: argparse.ArgumentParser, report: str, record: str) -> None:
    parser.add_argument("--clock", choices=("virtual", "realtime"), default="virtual",
                        help="virtual: as fast as the boards allow, deterministic; "
                             "realtime: paced to the wall clock")
    parser.add_argument("--log", type=Path, metavar="FILE",
                        help="write the bus traffic here (.blf, .asc, .log, .csv, .trc)")
    parser.add_argument("--report", type=Path, metavar="FILE.json", help=report)
    parser.add_argument("--record", type=Path, metavar="FILE.rrd", help=record)
    parser.add_argument("--socket", type=Path, metavar="PATH",
                        help="the kernel's socket (in a directory only you can open), so "
                             "that hil-bench decode, monitor, record and python-can tools "
                             "can attach to the run")
