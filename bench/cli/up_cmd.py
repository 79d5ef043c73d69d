"""``hil-bench up SYSTEM.toml``: run a system described in a TOML file (docs/writing-systems.md)
on the same runner as the scenarios, with the same logs, recordings, attachment and timing
report; print a summary per line and per board, and the verdict of the file's limits; exit 0
when every process ended cleanly and every limit holds, 1 when a limit fails."""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bench.cli.c_variants import add_variant_options, with_variant
from bench.cli.exit_codes import INTERRUPTED
from bench.cli.run_options import (
    add_run_options,
    check_history,
    keep_history,
    keep_html,
    keep_log_of_failed,
    keep_what_was_run,
    machine_from_args,
)
from bench.decode.logs import copy_log
from bench.errors import BoardFailed, RunInterrupted
from bench.interrupts import interrupting_signal, raise_on_termination
from bench.systems.report import add_realtime_conditions, system_report, system_verdict
from bench.systems.request import RunRequest

if TYPE_CHECKING:
    from bench.timing.report import TimingReport
from bench.user_files import output_file, output_log, seconds


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("up", help="run a system described in a TOML file")
    parser.add_argument("system", type=Path, help="the system's TOML file")
    parser.add_argument("--duration", type=float, metavar="SECONDS",
                        help="bus time to run (default: the file's duration, else 2 s)")
    parser.add_argument("--seed", type=int, metavar="N",
                        help="seed of the boards' noise (default: the file's seed, else 1)")
    add_run_options(parser, "write the timing report and the verdict here (JSON)",
                    "record the lines that have a DBC for Rerun")
    add_variant_options(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from bench.systems.toml_file import load_system

    system = with_variant(load_system(args.system), args)
    machine = machine_from_args(args)
    if args.debug is not None:
        machine = replace(machine, debugging=True)
    if args.duration is not None:
        system = replace(system, duration_s=seconds(args.duration, "--duration"))
    if args.seed is not None:
        system = replace(system, seed=args.seed)
    if args.fault:
        from bench.systems.fault_plan import parse_faults

        system = replace(system, faults=(*system.faults, *parse_faults(args.fault)))
    if args.log is not None:
        output_log(args.log, "--log")
    for option in ("report", "record", "html"):
        if getattr(args, option) is not None:
            output_file(getattr(args, option), f"--{option}")
    check_history(args)
    raise_on_termination()
    with tempfile.TemporaryDirectory(prefix="hil-up-") as tmp:
        request = RunRequest(Path(tmp), system.duration_s, system.seed, args.clock, machine,
                             progress=sys.stderr.isatty(), socket=args.socket)
        try:
            done = execute(system, request, args.record)
        except RunInterrupted as stop:
            args.duration = system.duration_s
            return keep_what_was_run(args, "system", system.name, {}, stop)
        except BoardFailed as failed:
            raise keep_log_of_failed(args, failed) from None
        except KeyboardInterrupt:
            print(f"{system.name}: interrupted by {interrupting_signal()} before bus time "
                  "started", file=sys.stderr)
            return INTERRUPTED
        if args.log is not None:
            copy_log(done.log_path, args.log, [line.name for line in system.lines])
        report = system_report(done)
        verdict = system_verdict(system, report, args.clock)
        add_realtime_conditions(verdict, done.kernel, args.clock)
        verdict.wall_s, verdict.bus_s, verdict.report = (done.wall_s + done.startup_s,
                                                         system.duration_s, report)
        keep_history(args, system.name, report, [args.system])
        keep_html(args, verdict, "system", done.log_path, system.seed, [args.system])
    if args.report is not None:
        args.report.write_text(json.dumps(verdict.to_json("system"), indent=1) + "\n")
    print_summary(done, report)
    if args.coverage is not None:
        print_coverage(system)
    if not verdict.measurements:
        return 0
    from bench.cli.run_cmd import print_verdict

    print_verdict(verdict)
    return 0 if verdict.passed else 1


def print_coverage(system: Any) -> None:
    """Each C board's line coverage over the run (gcov), and where its annotated sources are."""
    from firmware_emulators.c_coverage import line_coverage
    from firmware_emulators.c_firmware import CFirmware

    for board in system.boards:
        if isinstance(board.firmware, CFirmware):
            for cover in line_coverage(board.firmware, board.name):
                print(f"coverage {board.name} {cover.source.name}: {cover.executed} of "
                      f"{cover.lines} lines ({cover.percent:.1f} %), {cover.annotated}")


def execute(system: Any, request: RunRequest, record: Path | None) -> Any:
    from bench.contract.dbc import load_dbc
    from bench.systems.runner import run_system

    session = None
    if record is not None:
        from bench.record.session import RecordingSession

        session = RecordingSession(record, {line.name: load_dbc(line.dbc)
                                                 for line in system.lines if line.dbc},
                                   {"boards": [board.name for board in system.boards]},
                                   name=system.name)
    try:
        return run_system(system, request.workdir, request.clock, progress=request.progress,
                          session=session, socket=request.socket, machine=request.machine,
                          faults=request.faults)
    finally:
        if session is not None:
            session.close()


def print_summary(done: Any, report: TimingReport) -> None:
    from rich.table import Table

    from bench.bus.server.summary import print_summary as print_kernel_summary
    from bench.console import console

    out = console()
    print_kernel_summary(done.kernel, out)
    boards = Table(title="boards")
    # C boards: what main()'s background loop did (docs/c-firmware.md)
    loops = {name: b["background"] for name, b in done.boards.items() if "background" in b}
    columns = ("board", "CPU load", "overruns", "lost interrupts", *(("main()",) if loops else ()))
    for column in columns:
        boards.add_column(column, justify="left" if column in ("board", "main()") else "right")
    crashed = sorted(name for name, entry in report["boards"].items() if "crashed" in entry)
    for name, entry in report["boards"].items():
        loop = loops.get(name)
        main = (f"{loop['state']}, {loop['turns']} turns" if loop else "-",) if loops else ()
        if name in crashed:
            boards.add_row(name, "crashed (fault)", "-", "-", *main)
            continue
        boards.add_row(name, f"{entry['cpu_load_percent']:.1f} %", str(entry["overruns"]),
                       str(entry["lost_interrupts"]), *main)
    out.print(boards)
    if done.system.faults:
        from bench.systems.fault_events import fault_events, print_fault_events
        from bench.systems.fault_plan import FaultPlan

        print_fault_events(fault_events(FaultPlan(done.system.faults), done.kernel,
                                        done.boards), out)
    but = f" but the one crashed on purpose ({', '.join(crashed)})" if crashed else ""
    out.print(f"{done.system.name}: every process ended cleanly{but} ({done.wall_s:.1f} s of "
              f"wall time, start-up {done.startup_s:.1f} s)")
