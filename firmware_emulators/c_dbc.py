"""A DBC's C code for C firmware: the structs, pack and unpack functions and frame-ID macros
that cantools generates (``cantools generate_c_source``), made when a firmware names the DBC
(``firmware = { c = [...], dbc = ["palexo_left.dbc"] }``) and cached by the DBC's bytes and
cantools' version. The firmware includes ``<stem>.h`` and links ``<stem>.c``, as a firmware
team that generates its frame code from its DBC does; the DBC stays the one contract.

Encoders round (cantools' ``use_round``) as cantools' Python encoder does, except at an exact
half, where C's ``round`` goes away from zero and Python's to even.
"""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import cantools

from bench.errors import FirmwareBuildError


def c_name(dbc: Path) -> str:
    """The generated files' name: the DBC's stem as a C identifier."""
    return re.sub(r"\W", "_", dbc.stem)


def generate(dbc: Path, folder: Path) -> tuple[Path, Path]:
    """``folder/<name>.h`` and ``folder/<name>.c`` for ``dbc``."""
    name = c_name(dbc)
    try:
        database = cantools.database.load_file(str(dbc), strict=True)
    except (OSError, cantools.database.UnsupportedDatabaseFormatError, ValueError) as exc:
        raise FirmwareBuildError(f"the firmware's DBC {dbc}: {exc}") from None
    from cantools.database.can.c_source import generate as generate_c

    if not isinstance(database, cantools.database.can.Database):
        raise FirmwareBuildError(f"the firmware's DBC {dbc} is not a CAN database")

    header, source, _, _ = generate_c(database, name, f"{name}.h", f"{name}.c", f"{name}_fuzz.c",
                                      use_round=True)
    paths = folder / f"{name}.h", folder / f"{name}.c"
    paths[0].write_text(header)
    paths[1].write_text(source)
    return paths


def dbc_digest(dbcs: tuple[Path, ...]) -> str:
    """What the generated code depends on: cantools' version and each DBC's name and bytes."""
    h = hashlib.sha256(cantools.__version__.encode() + b"\0")
    for dbc in dbcs:
        try:
            h.update(c_name(dbc).encode() + b"\0" + dbc.read_bytes())
        except OSError as exc:
            raise FirmwareBuildError(f"cannot read the firmware's DBC {dbc}: "
                                     f"{exc.strerror or exc}") from None
    return h.hexdigest()[:24]
