"""The networks' DBC files: where they are, and loading them strictly, with one clear error for
a missing, unreadable, malformed, empty or truncated file (cantools' own message kept).

Where: ``dbc/`` at the top of the repository is the one source; a built wheel carries a copy
as package data in ``bench/dbc/`` (``setup.py`` copies it at build time), found with
``importlib.resources``; an editable install finds the checkout's ``dbc/``.

cantools parses a DBC cut short without complaint: the statements before the cut load, an
unfinished signal line is dropped, and the attributes at the end (``GenMsgCycleTime``) are
lost, so a truncated file would analyse as a network with no cyclic traffic. The text is
therefore checked against what was parsed: as many messages and signals as the file declares,
and a last statement that is complete.
"""

from __future__ import annotations

import logging
import re
from importlib import resources
from pathlib import Path
from typing import Any

import cantools

from bench.errors import ConfigError

_MESSAGE = re.compile(r"^BO_ \d+ ", re.MULTILINE)
_SIGNAL = re.compile(r"^[ \t]+SG_ ", re.MULTILINE)
# a complete BO_ or SG_ line (the only statements that do not end with ';')
_COMPLETE_DEFINITION = re.compile(
    r"^(BO_ \d+ \w+ ?: ?\d+ \w+"
    r"|[ \t]+SG_ \w+ (?:M |m\d+M? )?: ?\d+\|\d+@[01][+-] \([^)]*\) \[[^]]*\] \"[^\"]*\" .+)$")


CHECKOUT_DBC_DIR = Path(__file__).resolve().parents[2] / "dbc"


def shipped_dbc(name: str) -> Path:
    """The path of the bench's own DBC file ``name`` (e.g. ``palexo_left.dbc``)."""
    packaged = resources.files("bench") / "dbc" / name
    if packaged.is_file():
        return Path(str(packaged))
    checkout = CHECKOUT_DBC_DIR / name
    if checkout.is_file():
        return checkout
    raise ConfigError(f"the bench's DBC file {name} is missing: neither the installed package "
                      f"({packaged}) nor a checkout ({checkout}) has it; reinstall hil-bench")


def shipped_names() -> list[str]:
    """The file names of the bench's own DBC files."""
    packaged = resources.files("bench") / "dbc"
    where = packaged if packaged.is_dir() else CHECKOUT_DBC_DIR
    return sorted(item.name for item in where.iterdir() if item.name.endswith(".dbc"))


def resolve_dbc(path: Path, base: Path | None = None) -> Path:
    """``path`` (relative to ``base``, a system file's folder, if given), or where a bare name
    of one of the bench's own DBC files is (a wheel has no ``dbc/`` folder: ``hil-bench
    busload palexo_left.dbc`` works from anywhere, ``dbc = "demo.dbc"`` from any system file).
    A file at the path always wins."""
    full = path if base is None else base / path
    if full.exists() or path.parent != Path(".") or path.name not in shipped_names():
        return full
    return shipped_dbc(path.name)


def read_text(path: Path, what: str) -> str:
    """The text of a file the user named, or one clear error saying what is wrong with it."""
    if not path.exists():
        raise ConfigError(f"no {what} at {path}")
    if path.is_dir():
        raise ConfigError(f"{path} is a directory, not a {what}")
    try:
        return path.read_text(encoding="cp1252")  # DBC's customary encoding; ASCII is a subset
    except OSError as exc:
        raise ConfigError(f"cannot read {path}: {exc.strerror or exc}") from None


def load_dbc(path: Path) -> Any:
    """The database of the DBC file at ``path``, checked (see the module docstring); parsed
    once per version of the file, so that what it warns of is said once, however many parts
    of a command read it. Callers share the object: they read it, never change it."""
    path = resolve_dbc(path)
    try:
        info = path.stat()
    except OSError:
        info = None
    key = (str(path.resolve()), info.st_mtime_ns, info.st_size) if info is not None else None
    if key is not None and key in _LOADED:
        return _LOADED[key]
    db = _parse(path)
    if key is not None:
        _LOADED[key] = db
    return db


_LOADED: dict[tuple[str, int, int], Any] = {}


class _Collect(logging.Filter):
    """cantools' own warnings while it parses (kept back: the check says them as one error)."""

    def __init__(self) -> None:
        super().__init__()
        self.records: list[logging.LogRecord] = []

    def filter(self, record: logging.LogRecord) -> bool:
        self.records.append(record)
        return False


def _parse(path: Path) -> Any:
    if not path.exists():
        raise ConfigError(f"no DBC file at {path} (the bench's own go by name alone: "
                          f"{', '.join(shipped_names())})")
    text = read_text(path, "DBC file")
    if not text.strip():
        raise ConfigError(f"{path} is empty, not a DBC file")
    quiet = _Collect()
    cantools_log = logging.getLogger("cantools.database.can.database")
    cantools_log.addFilter(quiet)
    try:
        db = cantools.database.load_string(text, database_format="dbc", strict=True)
    except (cantools.database.errors.Error, UnicodeDecodeError, ValueError) as exc:
        raise ConfigError(f"{path} is not a valid DBC file: {exc}") from exc
    finally:
        cantools_log.removeFilter(quiet)
    if not isinstance(db, cantools.database.can.Database):
        raise ConfigError(f"{path} is not a CAN database")
    check_complete(path, text, db)
    check_distinct_ids(path, db)
    for record in quiet.records:  # what the checks did not make an error of
        cantools_log.handle(record)
    return db


def check_distinct_ids(path: Path, db: Any) -> None:
    """Two messages with one ID: cantools keeps the second for decoding and warns; a receiver
    could not tell them apart, so it is one error naming both."""
    seen: dict[tuple[int, bool], str] = {}
    for message in db.messages:
        key = (message.frame_id, bool(message.is_extended_frame))
        if key in seen:
            raise ConfigError(f"{path}: messages {seen[key]!r} and {message.name!r} both have "
                              f"ID {message.frame_id:#x}: give each message its own ID")
        seen[key] = message.name


def check_complete(path: Path, text: str, db: Any) -> None:
    """Raise if ``db`` holds less than ``text`` declares (see the module docstring)."""
    if not db.messages:
        raise ConfigError(f"{path} defines no messages (BO_): not a usable DBC file")
    declared = len(_MESSAGE.findall(text)), len(_SIGNAL.findall(text))
    parsed = len(db.messages), sum(len(m.signals) for m in db.messages)
    if parsed != declared:
        raise ConfigError(f"{path} parses only partly: {parsed[0]} of {declared[0]} messages "
                          f"and {parsed[1]} of {declared[1]} signals (is it truncated?)")
    last = next(line for line in reversed(text.splitlines()) if line.strip())
    if not (last.rstrip().endswith(";") or _COMPLETE_DEFINITION.match(last.rstrip())):
        raise ConfigError(f"{path} ends in the middle of a statement ({last.strip()[:40]!r}): "
                          "is it truncated?")
    if not text.endswith(("\n", "\r")):  # cut at a statement's end; or an editor's habit
        logging.getLogger("bench.dbc").warning(
            "%s does not end with a line break: if it was cut short, whatever followed its "
            "last statement is missing (%d messages, %d with a GenMsgCycleTime)", path,
            len(db.messages), sum(1 for m in db.messages if m.cycle_time))


class ShippedDbc:
    """One DBC file of the package (``dbc/NAME``), parsed once: what a network module gives
    its firmware and scenarios (``path``, ``database``, ``message``)."""

    def __init__(self, name: str) -> None:
        self.name = name
        self._db: Any = None

    def path(self) -> Path:
        return shipped_dbc(self.name)

    def database(self) -> Any:
        if self._db is None:
            self._db = load_dbc(self.path())
        return self._db

    def message(self, name: str) -> Any:
        return self.database().get_message_by_name(name)


def dbc_bitrate(db: Any) -> int | None:
    """The bitrate a DBC declares (Vector's database attribute ``Baudrate``, bit/s), if any."""
    attribute = (db.dbc.attributes if db.dbc is not None else {}).get("Baudrate")
    value = getattr(attribute, "value", None)
    return int(value) if isinstance(value, int | float) and value > 0 else None
