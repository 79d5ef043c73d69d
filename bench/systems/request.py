"""What a run is asked for, written once: the command line (``hil-bench run``, ``up``), a
campaign's cell (``hil-bench campaign``, the pytest plugin's campaigns) and the tests each
build one :class:`RunRequest`, and the scenario and the runner read what they need of it.
Nothing about a run travels any other way (no context variables, no parameters repeated by
every scenario)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from bench.bus.fault_spec import FaultSpec
from bench.systems.machine import MachineOptions

if TYPE_CHECKING:
    from bench.record.spec import RecordSpec


@dataclass(frozen=True)
class RunRequest:
    """``workdir`` receives the run's files; ``duration_s`` None: the scenario's own;
    ``machine``: how the run uses this machine (--bus, --rt-priority, --placement); ``faults``:
    injected into the scenario's runs (its reference runs too: they are the same experiment);
    ``progress``: a bar of bus time; ``record``: where its recording goes; ``socket``: where
    its kernel listens (None: a private directory)."""

    workdir: Path
    duration_s: float | None = None
    seed: int = 1
    clock: str = "virtual"
    machine: MachineOptions = field(default_factory=MachineOptions)
    faults: tuple[FaultSpec, ...] = ()
    progress: bool = False
    record: RecordSpec | None = None
    socket: Path | None = None

    def seconds(self, default: float) -> float:
        """The run's bus time: as asked, or the scenario's ``default``."""
        return default if self.duration_s is None else self.duration_s

    def beside(self, name: str) -> RunRequest:
        """The same request for a reference run beside the scenario's own, in ``workdir /
        name`` (made here): no progress bar, no recording, a private socket (only the main run
        is watched); its machine and faults stay (it is the same experiment)."""
        where = self.workdir / name
        where.mkdir(exist_ok=True)
        return RunRequest(where, self.duration_s, self.seed, self.clock, self.machine,
                          self.faults)
