"""``hil-bench emulate``: run one emulated board (its firmware) as a participant, foreground."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bench.errors import ConfigError
from bench.user_files import seconds

if TYPE_CHECKING:
    from firmware_emulators.c_firmware import CFirmware


def add_parser(commands: Any) -> None:
    parser = commands.add_parser(
        "emulate", help="run one emulated board with its firmware on the simulated network",
    )
    parser.add_argument("--board", required=True, help="f28335 or f28379d")
    firmware = parser.add_mutually_exclusive_group(required=True)
    firmware.add_argument("--firmware", help="a firmware app, e.g. sampler")
    firmware.add_argument("--firmware-c", action="append", metavar="SOURCE", type=Path,
                          help="C firmware: a source file (repeat for more; docs/c-firmware.md)")
    parser.add_argument("--include", action="append", default=[], type=Path, metavar="DIR",
                        help="C firmware: an include directory")
    parser.add_argument("--define", action="append", default=[], metavar="NAME=VALUE",
                        help="C firmware: -DNAME=VALUE")
    parser.add_argument("--isr-cycles", action="append", default=[], metavar="ISR=CYCLES",
                        help="C firmware: the CPU cycles one run of an ISR takes")
    parser.add_argument("--dbc", action="append", default=[], type=Path, metavar="FILE",
                        help="C firmware: a DBC whose generated C it includes")
    parser.add_argument("--spi", action="append", default=[], metavar="MODULE=SIGNAL",
                        help="C firmware: an absolute encoder on SPISTE, its angle that signal")
    parser.add_argument("--can", action="append", default=[], metavar="MODULE=LINE",
                        help="attach a CAN module to a kernel line (A=palexo.left) or, in real "
                        "time, to any python-can bus (A=socketcan:vcan0)")
    parser.add_argument("--sci", action="append", default=[], metavar="PORT=LINK",
                        help="attach an SCI to a serial link, e.g. A=gui")
    parser.add_argument("--node-id", type=int, default=1,
                        help="the node's number (CAN IDs and the name derive from it)")
    parser.add_argument("--name", help="participant name (default: BOARD-NODE_ID)")
    parser.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                        help="a firmware parameter (repeat for more)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the board's noise")
    parser.add_argument("--socket", help="kernel socket (default: $HIL_BENCH_SOCKET); with "
                        "--can on python-can buses: a realtime kernel whose plant signals the "
                        "board takes (its clock then is the kernel's bus time)")
    parser.add_argument("--report", type=Path, help="write the board's counters as JSON")
    parser.add_argument("--duration", type=float, metavar="SECONDS",
                        help="real-time runs on a real bus (A=socketcan:vcan0): stop after this "
                             "many seconds of wall time")
    parser.add_argument("--fault", action="append", default=[], metavar="SPEC",
                        help="a fault inside this board, KIND:NAME@TIME[+DURATION][,k=v] "
                             "(silent, delay; docs/faults.md)")
    parser.set_defaults(run=run)


def pairs(items: list[str], what: str) -> dict[str, str]:
    result = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key or not value:
            raise ConfigError(f"{what} {item!r}: write KEY=VALUE")
        result[key] = value
    return result


def user_c_firmware(args: argparse.Namespace) -> CFirmware:
    """``--firmware-c`` and its build options."""
    from firmware_emulators.c_firmware import CFirmware

    try:
        cycles = tuple(sorted((k, int(v)) for k, v in pairs(args.isr_cycles,
                                                            "--isr-cycles").items()))
    except ValueError:
        raise ConfigError("--isr-cycles ISR=CYCLES: give a whole number of cycles") from None
    for flag, path in [*(("--firmware-c", p) for p in args.firmware_c),
                       *(("--dbc", p) for p in args.dbc)]:
        if not path.is_file():
            raise ConfigError(f"{flag} {path}: no such file")
    return CFirmware(tuple(p.resolve() for p in args.firmware_c),
                     tuple(p.resolve() for p in args.include),
                     tuple(sorted(pairs(args.define, "--define").items())), cycles,
                     dbc=tuple(p.resolve() for p in args.dbc))


def run_c(args: argparse.Namespace, firmware: CFirmware, adc: dict[str, str],
          params: dict[str, str]) -> int:
    """The board with C firmware: built (cached by content), then run as this process on the
    kernel, or on a private kernel bridged to its python-can buses (bench/cli/emulate_c.py)."""
    from bench.cli.emulate_c import exec_on_kernel, run_on_buses
    from firmware_emulators.boards.spec import board_spec
    from firmware_emulators.c_firmware import board_argv, build

    if args.fault:
        raise ConfigError("--fault is not emulated for C firmware yet")
    can = pairs(args.can, "--can")
    on_buses = [":" in line for line in can.values()]
    if any(on_buses) and not all(on_buses):
        raise ConfigError("--can: give every module a real bus (INTERFACE:CHANNEL) or none; "
                          "mixing the kernel's lines with real buses is not supported")
    if params and not any(on_buses):
        raise ConfigError("--param signal.NAME=VALUE is for a C board on a python-can bus (its "
                          "held inputs); on the kernel its inputs are the plant's")
    if args.duration is not None and not any(on_buses):
        raise ConfigError("--duration is for boards on python-can buses; a C board runs "
                          "until the kernel's run ends")
    spec = board_spec(args.board)
    name = args.name or f"{args.board}-{args.node_id}"
    report = None if args.report is None else str(args.report)
    wiring = [part for module, signal in sorted(pairs(args.spi, "--spi").items())
              for part in ("--encoder", f"{module.upper()}={signal}")]
    wiring += [part for pin, signal in sorted(adc.items()) for part in ("--adc", f"{pin}={signal}")]
    wiring += [part for port, link in sorted(pairs(args.sci, "--sci").items())
               for part in ("--sci", f"{spec.sci_port(port)}={link}")]
    if any(on_buses):
        return run_on_buses(firmware, spec, name, can, wiring, params, report, args.seed,
                            args.socket, args.duration)
    argv = board_argv(build(firmware, spec), firmware, spec, name, can, report, args.seed)
    return exec_on_kernel(firmware, [*argv, *wiring], args.socket)


def run(args: argparse.Namespace) -> int:
    from bench.bus.fault_spec import parse_fault
    from firmware_emulators.processes.board_jobs import BoardJob
    from firmware_emulators.processes.runner import run_board

    if args.duration is not None:
        seconds(args.duration, "--duration")
    if args.report is not None:
        from bench.user_files import output_file

        output_file(args.report, "--report")
    if args.firmware_c:
        return run_c(args, user_c_firmware(args), {}, pairs(args.param, "--param"))
    for flag in ("include", "define", "isr_cycles", "dbc", "spi"):
        if getattr(args, flag):
            raise ConfigError(f"--{flag.replace('_', '-')} is for C firmware (--firmware-c)")
    for text in args.fault:  # (each is a mistake here, before the board joins the run)
        parse_fault(text)
    job = BoardJob(args.board, args.firmware, args.name or f"{args.board}-{args.node_id}",
                   args.node_id, args.seed, pairs(args.can, "--can"), pairs(args.sci, "--sci"),
                   pairs(args.param, "--param"),
                   None if args.report is None else str(args.report), list(args.fault))
    return run_board(job, args.socket, args.duration)
