"""A system from a TOML file (stdlib ``tomllib``), checked whole before anything runs: each
mistake is one :class:`~bench.errors.ConfigError` naming the file, the key and what is allowed.
The keys are in ``docs/writing-systems.md``. Paths (DBC files, ``pythonpath``) are relative to
the file; user firmware is ``module:function`` imported from ``pythonpath``.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Any

from bench.bus.config import LineSpec, SerialSpec
from bench.bus.fault_spec import FaultSpec, parse_fault
from bench.contract.dbc import dbc_bitrate, load_dbc, resolve_dbc
from bench.errors import ConfigError
from bench.systems.fault_plan import check as check_fault
from bench.systems.firmware_import import importable
from bench.systems.firmware_table import build_boards, c_firmware
from bench.systems.model import Board, CanLine, Limit, Process, SerialLink, System
from bench.systems.placement import parse_placement
from bench.user_files import input_file
from firmware_emulators.c_firmware import CFirmware

TOP = {"name", "duration", "seed", "pythonpath", "placement", "line", "serial", "board", "process",
       "limit", "faults"}
KEYS = {"line": {"name", "bitrate", "dbc"}, "serial": {"name", "baud"},
        "board": {"name", "model", "firmware", "can", "sci", "node_id", "params", "spi", "adc",
                  "adc_noise_v"},
        "process": {"name", "module", "args", "can_line", "simcan_args"},
        "limit": {"line", "message", "board", "field", "low", "high", "clock", "req"}}
LIMIT_CLOCKS = ("any", "virtual", "realtime")


class Checker:
    """Reads values out of the parsed file, each mistake one error naming where it is."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, where: str, what: str) -> ConfigError:
        return ConfigError(f"{self.path}: {where}: {what}")

    def table(self, data: Any, where: str, allowed: set[str]) -> dict[str, Any]:
        if not isinstance(data, dict):
            raise self.fail(where, "must be a table")
        unknown = sorted(set(data) - allowed)
        if unknown:
            raise self.fail(where, f"unknown key {unknown[0]!r} (allowed: "
                                   f"{', '.join(sorted(allowed))})")
        return data

    def get(self, data: dict[str, Any], key: str, where: str, kind: type | tuple[type, ...],
            default: Any = ..., positive: bool = False) -> Any:
        if key not in data:
            if default is ...:
                raise self.fail(where, f"{key!r} is required")
            return default
        value: Any = data[key]
        if (isinstance(value, bool) and kind is not bool) or not isinstance(value, kind):
            names = kind.__name__ if isinstance(kind, type) else " or ".join(
                k.__name__ for k in kind)
            raise self.fail(f"{where}.{key}", f"must be {names}, not {value!r}")
        if isinstance(value, float) and not math.isfinite(value):  # TOML has nan and inf
            raise self.fail(f"{where}.{key}", f"must be a finite number, not {value!r}")
        if positive and data[key] <= 0:
            raise self.fail(f"{where}.{key}", f"must be positive, not {value!r}")
        return value

    def strings(self, data: dict[str, Any], key: str, where: str) -> dict[str, str]:
        table = self.get(data, key, where, dict, {})
        for name, value in table.items():
            if not isinstance(value, str | int | float) or isinstance(value, bool):
                raise self.fail(f"{where}.{key}.{name}", f"must be a string or number, not "
                                                         f"{value!r}")
        return {str(k): str(v) for k, v in table.items()}


def load_system(path: Path) -> System:
    input_file(path, "system file")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not a text file: {exc}") from None
    check = Checker(path)
    check.table(data, "the file", TOP)
    base = path.resolve().parent
    entries = check.get(data, "pythonpath", "the file", list, ["."])
    if not all(isinstance(entry, str) for entry in entries):
        raise check.fail("the file.pythonpath", "must be a list of directory names")
    pythonpath = tuple(base / entry for entry in entries)
    lines = tuple(can_line(check, item, f"line[{i}]", base)
                  for i, item in enumerate(check.get(data, "line", "the file", list)))
    links = tuple(serial_link(check, item, f"serial[{i}]")
                  for i, item in enumerate(check.get(data, "serial", "the file", list, [])))
    for kind, named in (("line", lines), ("serial link", links)):
        names = [item.name for item in named]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise check.fail("the file", f"{kind} {twice[0]!r} is named twice")
    boards = tuple(board(check, item, f"board[{i}]", {x.name for x in lines},
                         {x.name for x in links}, pythonpath, base)
                   for i, item in enumerate(check.get(data, "board", "the file", list)))
    names = [b.name for b in boards]
    if len(set(names)) != len(names):
        raise check.fail("the file", f"board {next(n for n in names if names.count(n) > 1)!r} "
                                     "is named twice")
    from firmware_emulators.boards.spec import board_spec

    build_boards(check, [(f"board[{i}].firmware", b.firmware, board_spec(b.model))
                         for i, b in enumerate(boards) if isinstance(b.firmware, CFirmware)])
    processes = tuple(process(check, item, f"process[{i}]")
                      for i, item in enumerate(check.get(data, "process", "the file", list, [])))
    limits = tuple(limit(check, item, f"limit[{i}]", lines, {b.name for b in boards})
                   for i, item in enumerate(check.get(data, "limit", "the file", list, [])))
    system = System(str(check.get(data, "name", "the file", str, path.stem)), lines, boards,
                    links, processes, check.get(data, "seed", "the file", int, 1),
                    float(check.get(data, "duration", "the file", (int, float), 2.0,
                                    positive=True)), pythonpath, limits, placement(check, data))
    return replace(system, faults=faults(check, data, system))


def faults(check: Checker, data: dict[str, Any], system: System) -> tuple[FaultSpec, ...]:
    """``faults = ["crash:Sensor@1", ...]``: injected in every run of the system."""
    texts = check.get(data, "faults", "the file", list, [])
    out = []
    for i, text in enumerate(texts):
        where = f"{check.path}: faults[{i}]"
        if not isinstance(text, str):
            raise check.fail(f"faults[{i}]", f"must be a fault spec string, not {text!r}")
        fault = parse_fault(text, where)
        check_fault(system, fault, where)
        out.append(fault)
    return tuple(out)


def placement(check: Checker, data: dict[str, Any]) -> str | None:
    """``placement = "per-board" | "packed" | N``: which boards share a process."""
    value = check.get(data, "placement", "the file", (str, int), None)
    if value is None:
        return None
    try:
        return parse_placement(str(value))
    except ConfigError:
        raise check.fail("the file.placement", f"{value!r}: give \"per-board\", \"packed\" or a "
                                               "number of processes (1 or more)") from None


def limit(check: Checker, data: Any, where: str, lines: tuple[CanLine, ...],
          boards: set[str]) -> Limit:
    from bench.contract.dbc import load_dbc

    item = check.table(data, where, KEYS["limit"])
    line, message = check.get(item, "line", where, str, None), check.get(item, "message",
                                                                        where, str, None)
    board = check.get(item, "board", where, str, None)
    if (line is None) == (board is None):
        raise check.fail(where, "name either a 'line' (and perhaps a 'message') or a 'board'")
    if board is not None and board not in boards:
        raise check.fail(f"{where}.board", f"no board {board!r} is declared")
    if line is not None:
        declared = {x.name: x for x in lines}
        if line not in declared:
            raise check.fail(f"{where}.line", f"no line {line!r} is declared")
        dbc = declared[line].dbc
        if message is not None and (dbc is None or message not in {
                m.name for m in load_dbc(dbc).messages}):
            raise check.fail(f"{where}.message", f"no message {message!r} in the DBC of {line}")
    low = check.get(item, "low", where, (int, float), None)
    high = check.get(item, "high", where, (int, float), None)
    if low is None and high is None:
        raise check.fail(where, "give 'low', 'high' or both (a limit without either checks "
                                "nothing)")
    clock = check.get(item, "clock", where, str, "any")
    if clock not in LIMIT_CLOCKS:
        raise check.fail(f"{where}.clock", f"{clock!r}: one of {', '.join(LIMIT_CLOCKS)}")
    req = check.get(item, "req", where, str, "").strip()
    return Limit(limit_field(check, item, where, line, message), line, message, board,
                 None if low is None else float(low), None if high is None else float(high),
                 clock, req)


def limit_field(check: Checker, item: Any, where: str, line: str | None,
                message: str | None) -> str:
    """The report field a limit reads: one a board's, a line's or a message's entry has (a
    typo would otherwise be found only after the run, as a NaN that fails)."""
    import difflib

    from bench.timing.report import BOARD_FIELDS, LINE_FIELDS, MESSAGE_FIELDS

    name = check.get(item, "field", where, str)
    fields, of = ((BOARD_FIELDS, "a board") if line is None else
                  (LINE_FIELDS, "a line") if message is None else (MESSAGE_FIELDS, "a message"))
    if name not in fields:
        close = difflib.get_close_matches(name, fields, n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise check.fail(f"{where}.field", f"{name!r} is not a field of {of}'s report; "
                                           f"{hint}one of {', '.join(fields)}")
    return name


def _kernel_checks(check: Checker, where: str, spec: type, name: str, rate: int) -> None:
    """The kernel's own checks of a line or link (bench.bus.config), at load, naming the key:
    not when the kernel starts, without the file."""
    for key, args in (("name", (name,)), ("bitrate" if spec is LineSpec else "baud",
                                           (name, rate))):
        try:
            spec(*args)
        except ConfigError as exc:
            raise check.fail(f"{where}.{key}", str(exc)) from None


def can_line(check: Checker, data: Any, where: str, base: Path) -> CanLine:
    item = check.table(data, where, KEYS["line"])
    name = check.get(item, "name", where, str)
    bitrate = check.get(item, "bitrate", where, int, positive=True)
    _kernel_checks(check, where, LineSpec, name, bitrate)
    dbc = check.get(item, "dbc", where, str, None)
    dbc_path = None if dbc is None else resolve_dbc(Path(dbc), base)
    if dbc_path is not None:
        try:
            declared = dbc_bitrate(load_dbc(dbc_path))
        except ConfigError as exc:
            raise check.fail(f"{where}.dbc", str(exc)) from None
        if declared is not None and declared != bitrate:
            raise check.fail(f"{where}.bitrate", f"{bitrate}, but its DBC's Baudrate attribute "
                                                 f"says {declared}: make them agree")
    return CanLine(name, bitrate, dbc_path)


def serial_link(check: Checker, data: Any, where: str) -> SerialLink:
    item = check.table(data, where, KEYS["serial"])
    name = check.get(item, "name", where, str)
    baud = check.get(item, "baud", where, int, 115_200, positive=True)
    _kernel_checks(check, where, SerialSpec, name, baud)
    return SerialLink(name, baud)


def board(check: Checker, data: Any, where: str, lines: set[str], links: set[str],
          pythonpath: tuple[Path, ...], base: Path) -> Board:
    from firmware_emulators.boards.spec import BOARDS

    item = check.table(data, where, KEYS["board"])
    model = check.get(item, "model", where, str)
    spec = BOARDS.get(model.lower())
    if spec is None:
        raise check.fail(f"{where}.model", f"unknown board model {model!r} (allowed: "
                                           f"{', '.join(BOARDS)})")
    can = wiring(check, item, "can", where, f"the {spec.part} has no CAN module",
                 spec.can_modules, "line", lines, shared=isinstance(item.get("firmware"), dict))
    sci = wiring(check, item, "sci", where, f"the {spec.part} has no SCI", spec.sci,
                 "serial link", links)
    firmware: str | CFirmware = check.get(item, "firmware", where, (str, dict))
    if isinstance(firmware, str):
        importable(check, f"{where}.firmware", firmware, pythonpath)
    else:
        firmware = c_firmware(check, firmware, f"{where}.firmware", base, spec)
    spi = check.strings(item, "spi", where)
    for module, signal in spi.items():
        if module.upper() not in spec.spi:
            raise check.fail(f"{where}.spi.{module}",
                             f"the {spec.part} has no SPI {module} (it has {', '.join(spec.spi)})")
        if not isinstance(firmware, CFirmware):
            raise check.fail(f"{where}.spi", "wires an encoder for C firmware (Python firmware "
                             "attaches its own: board.spi(...).attach)")
        name, _, zero = signal.partition("@")
        if not name or not (zero or "0").isdigit() or int(zero or "0") > 4095:
            raise check.fail(f"{where}.spi.{module}", "give the encoder's angle signal, "
                             "optionally @ZERO_COUNTS (0..4095)")
    adc = check.strings(item, "adc", where)
    modules = "".join(spec.adc_modules)
    for pin in adc:
        if not isinstance(firmware, CFirmware):
            raise check.fail(f"{where}.adc", "wires ADC inputs for C firmware (Python firmware "
                             "connects its own: board.adc.connect)")
        if not (pin[:1].upper() in modules and pin[1:].isdigit() and int(pin[1:]) < 16):
            raise check.fail(f"{where}.adc.{pin}", f"the {spec.part}'s ADC inputs are "
                             f"{modules[0]}0..{modules[-1]}15")
    noise = check.get(item, "adc_noise_v", where, (int, float), 0.0)
    if "adc_noise_v" in item and not isinstance(firmware, CFirmware):
        raise check.fail(f"{where}.adc_noise_v", "sets a C board's ADC noise (Python firmware "
                         "sets its own: board.adc.noise_v)")
    if not 0 <= noise < 1:
        raise check.fail(f"{where}.adc_noise_v", f"volts rms, 0 <= V < 1, not {noise!r}")
    return Board(check.get(item, "name", where, str), spec.name, firmware, can, sci,
                 check.get(item, "node_id", where, int, 1), check.strings(item, "params", where),
                 {module.upper(): signal for module, signal in spi.items()},
                 {pin.upper(): signal for pin, signal in adc.items()}, float(noise))


def wiring(check: Checker, item: dict[str, Any], key: str, where: str, missing: str,
           has: tuple[str, ...], kind: str, declared: set[str],
           shared: bool = False) -> dict[str, str]:
    """A board's ``can`` or ``sci`` table: each of its peripherals on a declared line/link;
    ``shared``: two may be on one (a C board's CAN-A and CAN-B, which its runtime puts on one
    port of the kernel, as TI's can_ex3_external_transmit wires them)."""
    table = check.strings(item, key, where)
    for peripheral, target in table.items():
        if peripheral.upper() not in has:
            raise check.fail(f"{where}.{key}.{peripheral}",
                             f"{missing} {peripheral} (it has {', '.join(has)})")
        if target not in declared:
            raise check.fail(f"{where}.{key}.{peripheral}", f"no {kind} {target!r} is declared "
                                                            f"({kind}s: "
                                                            f"{', '.join(sorted(declared))})")
    twice = sorted({t for t in table.values() if list(table.values()).count(t) > 1})
    if twice and not shared:  # (a participant has one port on each line or link of the kernel)
        on = ", ".join(p for p, t in table.items() if t == twice[0])
        also = " (a C board's CAN modules may share one)" if key == "can" else ""
        raise check.fail(f"{where}.{key}", f"{on} are all on {kind} {twice[0]!r}: each of a "
                                           f"board's modules needs a {kind} of its own{also}")
    return table


def process(check: Checker, data: Any, where: str) -> Process:
    item = check.table(data, where, KEYS["process"])
    args = check.get(item, "args", where, list, [])
    simcan_args = check.get(item, "simcan_args", where, list, [])
    return Process(check.get(item, "name", where, str), check.get(item, "module", where, str),
                   tuple(str(a) for a in args), check.get(item, "can_line", where, str, None),
                   tuple(str(a) for a in simcan_args))
