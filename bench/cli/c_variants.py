"""The options of commands that run or build C firmware: ``--sanitize`` (AddressSanitizer and
UBSan), ``--coverage DIR`` (gcov's line counts, written after the run), ``--debug BOARD``
(that board waits for a debugger to attach); and what they do to a system's C boards."""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from bench.systems.model import System

VARIANT_HELP = {"sanitize": ", sanitized", "coverage": ", with coverage"}


def add_variant_options(parser: argparse.ArgumentParser, coverage: bool = True) -> None:
    group = parser.add_argument_group("C firmware")
    group.add_argument("--sanitize", action="store_true",
                       help="build C boards with AddressSanitizer and UBSan: a finding stops "
                            "the board, its report on stderr")
    if coverage:
        group.add_argument("--coverage", type=Path, metavar="DIR",
                           help="build C boards for gcov and write each board's line coverage "
                                "under DIR after the run")
        group.add_argument("--debug", metavar="BOARD",
                           help="that C board stops once set up, for gdb -p PID; bus time "
                                "waits for it while it is stopped")


def with_debugger(system: System, board: str | None) -> System:
    """``system`` with ``board`` (a C board) stopping for a debugger once set up."""
    from bench.errors import ConfigError
    from firmware_emulators.c_firmware import CFirmware

    if board is None:
        return system
    named = next((b for b in system.boards if b.name == board), None)
    if named is None or not isinstance(named.firmware, CFirmware):
        c_boards = [b.name for b in system.boards if isinstance(b.firmware, CFirmware)]
        raise ConfigError(f"--debug {board}: {system.name} has no C board of that name (its "
                          f"C boards: {', '.join(c_boards) or 'none'})")
    firmware = replace(named.firmware, debug=True)
    return replace(system, boards=tuple(replace(b, firmware=firmware) if b is named else b
                                        for b in system.boards))


def with_variant(system: System, args: argparse.Namespace) -> System:
    """``system`` with its C boards built for ``--sanitize`` or ``--coverage``."""
    from bench.errors import ConfigError
    from firmware_emulators.c_firmware import CFirmware

    system = with_debugger(system, getattr(args, "debug", None))
    coverage = getattr(args, "coverage", None)
    if args.sanitize and coverage is not None:
        raise ConfigError("--sanitize and --coverage: give one (a sanitized build's counts "
                          "would be of the sanitizer's code too)")
    variant = "sanitize" if args.sanitize else "coverage" if coverage is not None else ""
    if not variant:
        return system
    boards = tuple(replace(b, firmware=replace(b.firmware, variant=variant,
                                               coverage_dir=coverage))
                   if isinstance(b.firmware, CFirmware) else b for b in system.boards)
    if boards == system.boards or not any(isinstance(b.firmware, CFirmware) for b in boards):
        raise ConfigError(f"--{'sanitize' if args.sanitize else 'coverage'}: no board of "
                          f"{system.name} runs C firmware")
    return replace(system, boards=boards)
