"""Loading the networks' DBC files: strict, with one clear error for a missing or malformed
file (cantools' own message kept)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cantools

from bench.errors import ConfigError


def load_dbc(path: Path) -> Any:
    try:
        db = cantools.database.load_file(str(path), strict=True)
    except FileNotFoundError:
        raise ConfigError(f"no DBC file at {path}") from None
    except (cantools.database.errors.Error, UnicodeDecodeError, ValueError) as exc:
        raise ConfigError(f"{path} is not a valid DBC file: {exc}") from exc
    if not isinstance(db, cantools.database.can.Database):
        raise ConfigError(f"{path} is not a CAN database")
    return db
