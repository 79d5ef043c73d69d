"""A fault against the place that takes it: one check for a system (``run``, ``up``, a system
file's ``faults``), the kernel alone (``hil-bench bus``) and one board (``hil-bench emulate``).

Each place says what it has — boards (and which of them are on a CAN line), lines, serial
links, the end of its run, and the layer it injects — and :func:`check_fault` says, in one
:class:`~bench.errors.ConfigError` naming the spec, what does not fit: a target it does not
have, a board's fault given to the kernel, a fault after the run's end.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass

from bench.bus.fault_spec import KINDS, FaultSpec
from bench.errors import ConfigError

# which command takes a layer's faults, for the error that sends a fault there
_TAKEN_BY = {"kernel": "hil-bench bus, run or up", "board": "hil-bench run, up or emulate"}


@dataclass(frozen=True)
class FaultTargets:
    """What one place that injects faults has."""

    name: str  # how the errors call it: a system's name, "this kernel", "this board"
    boards: Sequence[str] | None = ()  # None: not known here (the kernel's participants)
    lines: Sequence[str] = ()
    links: Sequence[str] = ()
    on_can: Collection[str] | None = None  # boards on a CAN line (None: every board)
    end_s: float | None = None  # the run's end in bus time (None: open)
    layer: str | None = None  # the one layer this place injects (None: both)


def check_fault(fault: FaultSpec, targets: FaultTargets, where: str = "--fault") -> None:
    kind, where = KINDS[fault.kind], f"{where} {fault.text}"
    if targets.layer is not None and kind.layer != targets.layer:
        raise ConfigError(f"{where}: a {kind.name} fault is injected by the {kind.layer}, "
                          f"not {targets.name}: give it to {_TAKEN_BY[kind.layer]}")
    names = {"board": targets.boards, "line": targets.lines, "link": targets.links}[kind.target]
    what = "serial link" if kind.target == "link" else kind.target
    if names is not None and fault.target not in names:
        raise ConfigError(f"{where}: {targets.name} has no {what} {fault.target!r} "
                          f"(its {what}s: {', '.join(names) or 'none'})")
    if (kind.target == "board" and kind.needs_can and targets.on_can is not None
            and fault.target not in targets.on_can):
        raise ConfigError(f"{where}: {fault.target} is on no CAN line")
    if targets.end_s is None:
        return
    if fault.start_s >= targets.end_s:
        raise ConfigError(f"{where}: it starts at {fault.start_s:g} s, and the run ends at "
                          f"{targets.end_s:g} s")
    end = fault.start_s + (fault.duration_s or 0.0)
    if end > targets.end_s + 1e-9:
        raise ConfigError(f"{where}: it ends at {end:g} s, after the run's end at "
                          f"{targets.end_s:g} s (shorten it, or leave +DURATION out: "
                          "until the end)")
