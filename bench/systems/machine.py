"""How a run uses the machine it runs on: real-time scheduling, and which lines run on
python-can buses instead of the simulated one.

These are about the machine, not the scenario: a PALExo squat is the same experiment with or
without SCHED_FIFO, on the simulated line or on ``vcan0``. They travel in the run's
:class:`~bench.systems.request.RunRequest` to the one runner
(:func:`bench.systems.runner.run_system`), which applies them; a scenario only hands them on.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from bench.errors import ConfigError


@dataclass(frozen=True)
class MachineOptions:
    buses: Mapping[str, str] = field(default_factory=dict)  # line -> INTERFACE:CHANNEL
    rt_priority: int | None = None  # SCHED_FIFO priority for every process of the run
    mlock: bool = False  # every process locks its memory (mlockall)
    placement: str | None = None  # boards per process (bench.systems.placement); None: default
    # a person holds a board in a debugger: no wall-time limit on a wake or on the run
    debugging: bool = False
    # "one": every process of the run on one CPU once bus time starts; "all": where the
    # scheduler puts them; None: one in virtual time (a lock-stepped network hands control
    # from process to process, and on one CPU that is a context switch, not a cross-CPU
    # wake: docs/performance.md), all in real time (where its receivers' lag is judged)
    cpus: str | None = None

    def pinned(self, clock: str) -> bool:
        """Whether a run of this clock goes on one CPU."""
        return (self.cpus or ("one" if clock == "virtual" else "all")) == "one"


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
