"""``hil-bench run SCENARIO [options]``: run one scenario, print its verdict table, exit 0 on
pass and 1 on fail. Virtual time by default; ``--log FILE`` keeps the bus traffic of both lines
in the python-can format its suffix names (.blf keeps every field)."""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Any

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
from bench.errors import BoardFailed, ConfigError, RunInterrupted
from bench.interrupts import interrupting_signal, raise_on_termination
from bench.systems.fault_plan import parse_faults
from bench.systems.request import RunRequest
from bench.user_files import output_file, output_log, seconds

VERDICT_FAIL = 1
MAX_LAG = 0.25  # of the control cycle: PALExo's 4 ms -> 1 ms, TRANSP's 2 ms -> 0.5 ms


def add_parser(commands: Any) -> None:
    from bench.scenarios.registry import SCENARIOS

    parser = commands.add_parser("run", help="run a HIL scenario and print its verdict")
    scenarios = parser.add_subparsers(dest="scenario", required=True, metavar="SCENARIO")
    for s in SCENARIOS.values():
        sub = scenarios.add_parser(s.name, help=s.summary, description=s.summary)
        for option in s.options:
            sub.add_argument(f"--{option.name.replace('_', '-')}", dest=option.name,
                             default=option.default, type=option.kind,
                             choices=option.choices, help=option.help or None)
        defaults = {o.name: o.default for o in s.options}
        sub.add_argument("--duration", type=float, default=s.duration_s, metavar="SECONDS",
                         help=f"bus time to run (default {s.duration_s:g} s; at least "
                              f"{s.shortest.of(s.name, defaults):.2f} s: {s.shortest.why})")
        sub.add_argument("--seed", type=int, default=1,
                         help="seed of the boards' noise and of the wearer's variation "
                              "(same seed, same bus log byte for byte)")
        if s.network:
            add_run_options(sub, "write the verdict and the timing report here (JSON)",
                            "record every signal, the bus, the plant and the verdict for Rerun")
            sub.add_argument("--spawn", action="store_true",
                             help="stream the recording to a Rerun viewer started here "
                                  "(needs a display)")
            sub.add_argument("--max-lag", type=float, default=MAX_LAG, metavar="FRACTION",
                             help="with --clock realtime: the verdict fails when the delivery "
                                  "lag's p99 exceeds this fraction of the control cycle "
                                  f"(default {MAX_LAG:g})")
            sub.add_argument("--connect", metavar="URL",
                             help="stream the recording to a running Rerun viewer, e.g. "
                                  "rerun+http://127.0.0.1:9876/proxy")
        sub.set_defaults(run=run)


def print_verdict(verdict: Any) -> None:
    from rich.markup import escape
    from rich.table import Table

    from bench.console import console

    options = " ".join(f"--{k} {v}" for k, v in verdict.options.items())
    table = Table(title=f"{verdict.scenario} {options}".strip())
    for column in ("measurement", "value", "unit", "limits", "verdict"):
        table.add_column(column, justify="right" if column == "value" else "left")
    notes: list[str] = []  # under the table, so that a row is one line: [k] marks its note
    for m in verdict.measurements:
        if m.note:
            notes.append(m.note)
        mark = f" [dim]\\[{len(notes)}][/]" if m.note else ""
        table.add_row(escape(m.name) + mark, f"{m.value:.4g}", m.unit, m.limits,
                      {"pass": "[green]pass[/]", "FAIL": "[red bold]FAIL[/]",
                       "info": "[dim]info[/]"}[m.outcome])
    out = console()
    out.print(table)
    for k, note in enumerate(notes, 1):
        out.print(f"[dim]\\[{k}][/] {escape(note)}", highlight=False)
    out.print(f"{verdict.scenario}: {'PASS' if verdict.passed else 'FAIL'} "
                  f"({verdict.bus_s:g} s of bus time in {verdict.wall_s:.1f} s)")
    if verdict.failures():
        from bench.provenance import at_commit, command_line, commit

        out.print(f"reproduce: {escape(command_line())}"
                  + at_commit(commit()), highlight=False)


def run(args: argparse.Namespace) -> int:
    from bench.scenarios.registry import scenario

    s = scenario(args.scenario)
    options = {o.name: getattr(args, o.name) for o in s.options}
    seconds(args.duration, "--duration")
    shortest = s.shortest.of(s.name, options)
    if args.duration < shortest:
        raise ConfigError(f"{s.name}: --duration {args.duration:g}: give at least "
                          f"{shortest:.2f} s ({s.shortest.why})")
    request = RunRequest(Path("."), args.duration, args.seed)
    if s.network:
        if args.spawn:
            require_display()
        record = None
        if args.record or args.spawn or args.connect:
            from bench.record.spec import RecordSpec

            record = RecordSpec(args.record, args.spawn, args.connect)
        machine = machine_from_args(args)  # (it settles args.clock: realtime with --bus)
        request = replace(request, clock=args.clock, machine=machine,
                          faults=parse_faults(args.fault), progress=sys.stderr.isatty(),
                          record=record, socket=args.socket)
    if s.network and not 0 < args.max_lag <= 10:
        raise ConfigError(f"--max-lag {args.max_lag:g}: give a fraction of the control cycle, "
                          "more than 0 (0.25 is a quarter of it)")
    if options.get("gui_log") is not None:
        output_file(options["gui_log"], "--gui-log")
    for option in ("log", "report", "record", "html"):
        path = getattr(args, option, None)
        if path is not None:
            (output_log if option == "log" else output_file)(path, f"--{option}")
    check_history(args)
    raise_on_termination()  # SIGTERM and SIGHUP end a run as Ctrl-C does: what it has is kept
    with tempfile.TemporaryDirectory(prefix="hil-run-") as tmp:
        try:
            verdict = s.run(replace(request, workdir=Path(tmp)), **options)
        except RunInterrupted as stop:
            return keep_what_was_run(args, "scenario", s.name, options, stop)
        except BoardFailed as failed:
            raise keep_log_of_failed(args, failed) from None
        except KeyboardInterrupt:
            print(f"{s.name}: interrupted by {interrupting_signal()} before bus time started; "
                  "nothing was run", file=sys.stderr)
            return INTERRUPTED
        if getattr(args, "log", None) is not None:
            copy_log(Path(tmp) / "run.blf", args.log, verdict.lines)
        if s.network and args.clock == "realtime":
            from bench.systems.report import judge_realtime_lag

            judge_realtime_lag(verdict, s.cycle_ms(options), args.max_lag)
        if s.network:
            keep_history(args, s.name, verdict.report)
            keep_html(args, verdict, "scenario", Path(tmp) / "run.blf", request.seed)
    if getattr(args, "report", None) is not None:
        args.report.write_text(json.dumps(verdict.to_json("scenario"), indent=1) + "\n")
    print_verdict(verdict)
    return 0 if verdict.passed else VERDICT_FAIL


def require_display() -> None:
    """``--spawn`` starts a Rerun viewer window: on Linux that needs X11 or Wayland."""
    import os

    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                 or os.environ.get("WAYLAND_DISPLAY")):
        raise ConfigError("--spawn starts a viewer window, and there is no display here "
                          "(neither DISPLAY nor WAYLAND_DISPLAY is set): record with --record "
                          "FILE.rrd and open it with `rerun FILE.rrd` where there is one, or "
                          "stream to a viewer elsewhere with --connect URL")
