"""Paths and durations a user gives on the command line, checked before any work starts: a
file to read must be a readable, non-empty regular file; a file to write must have a directory
to go in and must not be a directory itself; a number of seconds is finite and positive. One
clear line each (a ``ConfigError``), never a traceback."""

from __future__ import annotations

import math
import os
from pathlib import Path

from bench.errors import ConfigError


def input_file(path: Path, what: str, option: str = "") -> Path:
    where = f"{option} {path}" if option else str(path)
    if not path.exists():
        raise ConfigError(f"no {what} at {path}")
    if path.is_dir():
        raise ConfigError(f"{where} is a directory, not a {what}")
    if not os.access(path, os.R_OK):
        raise ConfigError(f"{where}: no permission to read it")
    if path.stat().st_size == 0:
        raise ConfigError(f"{where} is empty, not a {what}")
    return path


def output_file(path: Path, option: str) -> Path:
    if path.is_dir():
        raise ConfigError(f"{option} {path} is a directory; give a file name")
    if not path.parent.is_dir():
        raise ConfigError(f"{option} {path}: no directory {path.parent}")
    return path


def output_log(path: Path, option: str) -> Path:
    """A bus log to write: as :func:`output_file`, in a format python-can writes."""
    from can.io.logger import MESSAGE_WRITERS

    output_file(path, option)
    suffixes = [s for s in path.suffixes[-2:] if s.lower() != ".gz"]
    if not suffixes or suffixes[-1].lower() not in MESSAGE_WRITERS:
        raise ConfigError(f"{option} {path}: give a log file name ending in one of "
                          f"{', '.join(sorted(MESSAGE_WRITERS))}")
    log_format_available(path, option)
    return path


# python-can formats whose reader and writer need a package of their own: (module, extra)
NEEDS = {".mf4": ("asammdf", "mf4")}


def log_format_available(path: Path, option: str = "") -> None:
    """A log format python-can reads and writes only with another package installed: one
    line before any work (an MF4 log was written after the whole run, and failed there)."""
    import importlib.util

    module, extra = NEEDS.get(path.suffix.lower(), (None, None))
    if module is not None and importlib.util.find_spec(module) is None:
        where = f"{option} {path}" if option else str(path)
        raise ConfigError(f"{where}: the {path.suffix.lower()[1:].upper()} format needs "
                          f"{module}: pip install 'hil-bench[{extra}]'")


def seconds(value: float, option: str, zero: bool = False) -> float:
    """A duration: finite and more than 0 (or at least 0, ``zero``); ``nan`` and ``inf`` parse
    as floats."""
    if not math.isfinite(value) or value < 0 or (value == 0 and not zero):
        least = "0 or more" if zero else "more than 0"
        raise ConfigError(f"{option} {value:g}: give a finite number of seconds, {least}")
    return value
