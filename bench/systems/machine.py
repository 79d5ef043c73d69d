"""How a run uses the machine it runs on: real-time scheduling, and which lines run on
python-can buses instead of the simulated one.

These are about the machine, not the scenario: a PALExo squat is the same experiment with or
without SCHED_FIFO, on the simulated line or on ``vcan0``. Every scenario runs through the one
runner (:func:`bench.systems.runner.run_system`), which reads them here; the CLI sets them
around a run (``with machine_options(...)``), so that no scenario has to pass along options it
never reads.
"""

from __future__ import annotations

import contextvars
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field

from bench.errors import ConfigError


@dataclass(frozen=True)
class MachineOptions:
    buses: Mapping[str, str] = field(default_factory=dict)  # line -> INTERFACE:CHANNEL
    rt_priority: int | None = None  # SCHED_FIFO priority for every process of the run
    mlock: bool = False  # every process locks its memory (mlockall)
    placement: str | None = None  # boards per process (bench.systems.placement); None: default


_current: contextvars.ContextVar[MachineOptions | None] = contextvars.ContextVar(
    "machine_options", default=None)


def current() -> MachineOptions:
    return _current.get() or MachineOptions()


@contextmanager
def machine_options(options: MachineOptions) -> Iterator[None]:
    token = _current.set(options)
    try:
        yield
    finally:
        _current.reset(token)


def parse_buses(items: list[str]) -> dict[str, str]:
    """``--bus LINE=INTERFACE:CHANNEL[,LINE=INTERFACE:CHANNEL...]`` (repeatable)."""
    buses: dict[str, str] = {}
    for item in items:
        for part in item.split(","):
            line, sep, where = part.partition("=")
            interface, colon, channel = where.partition(":")
            if not (sep and line and colon and interface and channel):
                raise ConfigError(f"--bus {part!r}: write LINE=INTERFACE:CHANNEL, "
                                  "e.g. palexo.left=socketcan:vcan0")
            if line in buses:
                raise ConfigError(f"--bus: line {line!r} is given twice")
            buses[line] = where
    return buses
