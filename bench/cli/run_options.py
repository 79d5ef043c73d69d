"""The options every command that runs a network shares (``run SCENARIO``, ``up SYSTEM``):
the clock, where the log, the report and the recording go, and the kernel's socket."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from bench.bus.paths import check_listen_path
from bench.cli.exit_codes import INTERRUPTED
from bench.errors import BoardFailed, ConfigError, RunInterrupted
from bench.systems.machine import MachineOptions, parse_buses
from bench.systems.placement import parse_placement


def add_run_options(parser: argparse.ArgumentParser, report: str, record: str) -> None:
    parser.add_argument("--clock", choices=("virtual", "realtime"),
                        help="virtual: as fast as the boards allow, deterministic; "
                             "realtime: paced to the wall clock (default: virtual; realtime "
                             "with --bus)")
    parser.add_argument("--bus", action="append", default=[],
                        metavar="LINE=INTERFACE:CHANNEL[,...]",
                        help="run LINE on a python-can bus instead of the simulated one "
                             "(socketcan:vcan0, pcan:PCAN_USBBUS1, udp_multicast:239.74.0.1), "
                             "in real time; its boards on the real-time board runner")
    parser.add_argument("--rt-priority", type=int, metavar="N",
                        help="with --clock realtime: SCHED_FIFO priority N (1-98) for the "
                             "run's processes, the kernel at N+1, where the machine grants it")
    parser.add_argument("--mlock", action="store_true",
                        help="with --clock realtime: every process of the run locks its memory")
    parser.add_argument("--placement", metavar="per-board|packed|N",
                        help="which boards share a process: one process per board, packed "
                             "(the default), or N processes; the bus log is the same for every "
                             "placement")
    parser.add_argument("--cpus", choices=("one", "all"),
                        help="one: every process of the run on one CPU (the default in "
                             "virtual time: the network hands control from process to "
                             "process); all: where the scheduler puts them (the default in "
                             "real time); the bus log is the same either way")
    parser.add_argument("--fault", action="append", default=[], metavar="SPEC",
                        help="inject a fault, KIND:TARGET@TIME[+DURATION][,key=value] "
                             "(repeatable), e.g. crash:MotorL1@2.0, babble:palexo.left@1.5+0.5;"
                             " kinds and reactions: docs/faults.md")
    parser.add_argument("--log", type=Path, metavar="FILE",
                        help="write the bus traffic here (.blf, .asc, .log, .csv, .trc)")
    parser.add_argument("--report", type=Path, metavar="FILE.json", help=report)
    parser.add_argument("--record", type=Path, metavar="FILE.rrd", help=record)
    parser.add_argument("--html", type=Path, metavar="FILE.html",
                        help="write the run's page here: verdict, timing, figures, provenance "
                             "(one self-contained file)")
    parser.add_argument("--history", type=Path, metavar="DIR",
                        help="add the run's timing report to this history (hil-bench trend "
                             "DIR shows it across runs)")
    parser.add_argument("--socket", type=Path, metavar="PATH",
                        help="the kernel's socket (in a directory only you can open), so "
                             "that hil-bench decode, monitor, record and python-can tools "
                             "can attach to the run")


def machine_from_args(args: argparse.Namespace) -> MachineOptions:
    """The run's use of the machine; resolves ``args.clock`` (realtime when --bus is given)."""
    buses = parse_buses(args.bus)
    if args.clock is None:
        args.clock = "realtime" if buses else "virtual"
    if buses and args.clock != "realtime":
        raise ConfigError("--bus: a python-can bus runs in real time; drop --clock virtual")
    if args.rt_priority is not None and not 1 <= args.rt_priority <= 98:
        raise ConfigError(f"--rt-priority {args.rt_priority}: give 1..98 (the kernel runs "
                          "one above)")
    if (args.rt_priority is not None or args.mlock) and args.clock != "realtime":
        raise ConfigError("--rt-priority and --mlock are for --clock realtime runs")
    placement = None if args.placement is None else parse_placement(args.placement)
    if args.socket is not None:  # said before the kernel starts, not by it
        check_listen_path(args.socket, "--socket")
    return MachineOptions(buses, args.rt_priority, args.mlock, placement, cpus=args.cpus)




def keep_what_was_run(args: argparse.Namespace, kind: str, name: str,
                      options: dict[str, Any], stop: RunInterrupted) -> int:
    """An interrupted ``run`` or ``up`` (``kind`` "scenario" or "system"): the log up to the
    interruption, a report of the same shape as a whole run's, marked incomplete, with no
    verdict, and one line that says so."""
    from bench.decode.logs import copy_log
    from bench.verdict import Verdict

    report = Verdict(name, options).to_json(kind)
    kept = []
    if args.log is not None and stop.log_path is not None:
        copy_log(Path(str(stop.log_path)), args.log, stop.lines)
        kept.append(f"log {args.log} up to {stop.bus_s:g} s")
    if args.report is not None:
        args.report.write_text(json.dumps({
            **report, "complete": False, "passed": None, "interrupted_by": stop.signal_name,
            "bus_s": stop.bus_s, "duration_s": args.duration, "timing": None}, indent=1) + "\n")
        kept.append(f"report {args.report} (marked incomplete)")
    of = f" of {args.duration:g}" if args.duration is not None else ""
    print(f"{name}: interrupted by {stop.signal_name} at {stop.bus_s:g}{of} s of bus time; "
          "no verdict" + (f"; kept {', '.join(kept)}" if kept else ""), file=sys.stderr)
    return INTERRUPTED


def keep_log_of_failed(args: argparse.Namespace, failed: BoardFailed) -> BoardFailed:
    """A run whose board failed went on to its end: its ``--log`` is kept (what led to the
    failure is in it), and the error says so."""
    from bench.decode.logs import copy_log

    if getattr(args, "log", None) is None or failed.log_path is None:
        return failed
    copy_log(Path(str(failed.log_path)), args.log, failed.lines)
    return BoardFailed(f"{failed}\n(the run went on to its end: its log is kept in {args.log})",
                       failed.log_path, failed.lines)


def keep_history(args: argparse.Namespace, source: str, report: Any,
                 files: Sequence[Path] = ()) -> None:
    """``--history DIR``: the run's timing report appended, with its provenance."""
    if getattr(args, "history", None) is None or not report:
        return
    from bench.provenance import provenance
    from bench.timing.history import append

    append(args.history, report, source, args.clock, provenance(files))


def check_history(args: argparse.Namespace) -> None:
    """Before the run: a ``--history`` that cannot take the report is said now, not after."""
    where = getattr(args, "history", None)
    if where is not None and where.exists() and not where.is_dir():
        raise ConfigError(f"--history {where}: not a directory")


def keep_html(args: argparse.Namespace, verdict: Any, kind: str, log: Path, seed: int,
              files: Sequence[Path] = ()) -> None:
    """``--html FILE``: the run's page, made while its log still exists, linking to the
    ``--log`` and ``--record`` files it wrote; with ``--history`` (kept first) the trend of
    its runs."""
    if getattr(args, "html", None) is None:
        return
    import os

    from bench.html.run_page import RunInputs, write_run
    from bench.provenance import command_line, provenance, system_files

    links = {label: os.path.relpath(target, args.html.resolve().parent)
             for label, target in (("bus log", getattr(args, "log", None)),
                                   ("Rerun recording", getattr(args, "record", None)))
             if target is not None and Path(target).exists()}
    write_run(args.html, RunInputs(
        verdict, kind, args.clock, seed, log, command_line(),
        provenance([*files, *system_files(verdict.system)]),
        tuple(getattr(args, "fault", ())), links,
        getattr(args, "history", None) if verdict.report else None, verdict.scenario))
