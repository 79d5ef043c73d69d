"""``hil-bench build SYSTEM.toml [--board NAME]``: compile the C firmware of a system's boards
(docs/c-firmware.md) as ``hil-bench up`` would, and say where each board's shared object and
their host's executable are: cached by content, so a second build of the same sources does
not compile. A compile error is the
compiler's output, exit 2."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from bench.cli.c_variants import VARIANT_HELP, add_variant_options, with_variant


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("build", help="compile the C firmware of a system's boards")
    parser.add_argument("system", type=Path, help="the system's TOML file")
    parser.add_argument("--board", metavar="NAME", help="only this board")
    add_variant_options(parser, coverage=False)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bench.errors import ConfigError
    from bench.systems.toml_file import load_system
    from firmware_emulators.boards.spec import board_spec
    from firmware_emulators.c_firmware import CFirmware, build_all
    from firmware_emulators.c_host import host_executable

    system = with_variant(load_system(args.system), args)
    boards = [b for b in system.boards if args.board in (None, b.name)]
    if args.board is not None and not boards:
        raise ConfigError(f"--board {args.board}: {args.system} has no such board (boards: "
                          f"{', '.join(b.name for b in system.boards)})")
    built = [(b, b.firmware) for b in boards if isinstance(b.firmware, CFirmware)]
    if not built:
        raise ConfigError(f"{args.system}: no board{' ' + args.board if args.board else ''} "
                          "runs C firmware (firmware = { c = [...] })")
    objects = build_all([(firmware, board_spec(board.model)) for board, firmware in built
                         if isinstance(firmware, CFirmware)])
    for (board, firmware), shared_object in zip(built, objects, strict=True):
        assert isinstance(firmware, CFirmware)
        print(f"{board.name} ({board.model}{VARIANT_HELP.get(firmware.variant, '')}): "
              f"{shared_object}")
    for variant in sorted({firmware.variant for _, firmware in built}):
        print(f"host{VARIANT_HELP.get(variant, '')}: {host_executable(variant)}")
    return 0
