"""A run's faults checked against its system, and handed to the layer that injects each.

A spec that names a board or line the system does not have, or a time outside the run, is
one :class:`~bench.errors.ConfigError` before anything starts. The kernel gets the faults on
the wire and on processes; each board gets its own. A board that is to be crashed or stopped
runs in a process of its own whatever the placement (killing a packed process would take its
other boards with it).

Faults come from the system (``faults = [...]`` in a system file) and from the run
(``--fault``, a campaign's cell, the pytest plugin), in its
:class:`~bench.systems.request.RunRequest`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from bench.bus.fault_spec import KINDS, FaultSpec, parse_fault
from bench.bus.fault_targets import FaultTargets, check_fault
from bench.systems.model import System


@dataclass(frozen=True)
class FaultPlan:
    faults: tuple[FaultSpec, ...]

    @property
    def kernel(self) -> list[FaultSpec]:
        return [f for f in self.faults if f.layer == "kernel"]

    def board(self, name: str) -> list[FaultSpec]:
        return [f for f in self.faults if f.layer == "board" and f.target == name]

    @property
    def isolated(self) -> set[str]:
        """Boards that must run alone in their process."""
        return {f.target for f in self.faults if KINDS[f.kind].whole_process}

    @property
    def crashed(self) -> set[str]:
        return {f.target for f in self.faults if KINDS[f.kind].kills}


def plan_faults(system: System, faults: Iterable[FaultSpec]) -> FaultPlan:
    checked = tuple(dict.fromkeys(faults))  # the same spec twice is one fault
    for fault in checked:
        check(system, fault)
    return FaultPlan(checked)


def check(system: System, fault: FaultSpec, where: str = "--fault") -> None:
    check_fault(fault, FaultTargets(
        system.name, [b.name for b in system.boards], [x.name for x in system.lines],
        [x.name for x in system.serial], {b.name for b in system.boards if b.can},
        system.duration_s), where)


def parse_faults(texts: Sequence[str], where: str = "--fault") -> tuple[FaultSpec, ...]:
    return tuple(parse_fault(text, where) for text in texts)
