"""A DBC's C code for C firmware: the structs, pack and unpack functions and frame-ID macros
that cantools generates (``cantools generate_c_source``), made when a firmware names the DBC
(``firmware = { c = [...], dbc = ["palexo_left.dbc"] }``) and cached by the DBC's bytes and
cantools' version. The firmware includes ``<stem>.h`` and links ``<stem>.c``, as a firmware
team that generates its frame code from its DBC does; the DBC stays the one contract.

Its encoders round as cantools' Python encoder does, half to even (cantools' ``use_round``
code, with ``nearbyint`` for C's ``round``, which takes a half away from zero): a frame a C
node packs is the frame the bench's Python would pack from the same values. Angles in steps of
360/4096 deg land on exact halves of a 0.01 deg scale often enough to matter.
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
    source = source.replace("(round(value", "(nearbyint(value")  # (half to even)
    paths = folder / f"{name}.h", folder / f"{name}.c"
    paths[0].write_text(header)
    paths[1].write_text(source)
    return paths


def dbc_digest(dbcs: tuple[Path, ...]) -> str:
    """What the generated code depends on: cantools' version, this module, and each DBC's
    name and bytes."""
    h = hashlib.sha256(cantools.__version__.encode() + b"\0" + Path(__file__).read_bytes())
    for dbc in dbcs:
        try:
            h.update(c_name(dbc).encode() + b"\0" + dbc.read_bytes())
        except OSError as exc:
            raise FirmwareBuildError(f"cannot read the firmware's DBC {dbc}: "
                                     f"{exc.strerror or exc}") from None
    return h.hexdigest()[:24]
