"""A board's ``firmware = { c = [...], ... }`` in a system file: C sources compiled for the
host against the bench's driverlib (:mod:`firmware_emulators.c_firmware`), built when the file
is loaded (all of a file's boards at once), so that a compile error stops the run before
anything starts."""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from firmware_emulators.boards.spec import BoardSpec
from firmware_emulators.c_firmware import (
    DEFAULT_BACKGROUND_BLOCKS,
    CFirmware,
    FirmwareBuildError,
    at_once,
    build,
)

if TYPE_CHECKING:
    from bench.systems.toml_file import Checker

KEYS = {"c", "include", "defines", "isr_cycles", "background_blocks", "hang_s", "dbc",
        "lock_step"}
_MACRO = re.compile(r"[A-Za-z_]\w*\Z")


def c_firmware(check: Checker, table: Any, where: str, base: Path, spec: BoardSpec) -> CFirmware:
    item = check.table(table, where, KEYS)
    sources = _paths(check, item, "c", where, base, required=True)
    for source in sources:
        if not source.is_file():
            raise check.fail(f"{where}.c", f"{source} does not exist")
    include = _paths(check, item, "include", where, base)
    for directory in include:
        if not directory.is_dir():
            raise check.fail(f"{where}.include", f"{directory} is not a directory")
    dbc = _paths(check, item, "dbc", where, base)
    for path in dbc:
        if not path.is_file():
            raise check.fail(f"{where}.dbc", f"{path} does not exist")
    defines = check.strings(item, "defines", where)
    cycles = check.get(item, "isr_cycles", where, dict, {})
    for name in (*defines, *cycles):
        if not _MACRO.match(name):
            raise check.fail(where, f"{name!r} is not a C identifier")
    for name, value in cycles.items():
        if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
            raise check.fail(f"{where}.isr_cycles.{name}", f"must be a positive whole number of "
                                                           f"CPU cycles, not {value!r}")
    background = check.get(item, "background_blocks", where, int, DEFAULT_BACKGROUND_BLOCKS)
    if isinstance(background, bool) or background < 0:
        raise check.fail(f"{where}.background_blocks",
                         f"must be a whole number of basic blocks, 0 or more, not {background!r}")
    hang = check.get(item, "hang_s", where, (int, float), 10.0, positive=True)
    lock_step = check.get(item, "lock_step", where, bool, False)
    return CFirmware(sources, include, tuple(sorted(defines.items())),
                     tuple(sorted(cycles.items())), background, float(hang), dbc=dbc,
                     lock_step=lock_step)


def build_boards(check: Checker, firmwares: Sequence[tuple[str, CFirmware, BoardSpec]]) -> None:
    """Every C board of a file built (at once: firmware_emulators.c_firmware.at_once), before
    anything runs; the first that fails, in the file's order, is the error, named by its key."""

    def attempt(firmware: CFirmware, spec: BoardSpec) -> FirmwareBuildError | None:
        try:
            build(firmware, spec)
        except FirmwareBuildError as exc:
            return exc
        return None

    failures = at_once([lambda f=f, s=s: attempt(f, s) for _, f, s in firmwares])
    for (where, _, _), failure in zip(firmwares, failures, strict=True):
        if failure is not None:
            raise check.fail(where, str(failure)) from None


def _paths(check: Checker, item: dict[str, Any], key: str, where: str, base: Path,
           required: bool = False) -> tuple[Path, ...]:
    value = check.get(item, key, where, list, ... if required else [])
    whole = all(isinstance(entry, str) and entry for entry in value)
    if (value or required) and not (value and whole):
        raise check.fail(f"{where}.{key}", "must be a non-empty list of paths")
    return tuple((base / entry).resolve() for entry in value)
