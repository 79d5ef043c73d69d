"""A system is a description, not code: its CAN lines, serial links, boards, and the other
processes it needs (a plant, a host). One runner (:mod:`bench.systems.runner`) runs any of
them; PALExo is one instance (``bench/systems/palexo/system.py``), a user's own comes from a
TOML file (:mod:`bench.systems.toml_file`).

The order of ``processes`` and ``boards`` is the order they start in (a plant first, so that
the boards find its signals); it does not change what happens when: the virtual clock decides.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bench.bus.fault_spec import FaultSpec
from firmware_emulators.c_firmware import CFirmware


@dataclass(frozen=True)
class CanLine:
    name: str
    bitrate: int
    dbc: Path | None = None  # what the timing report, decoding and recordings read it with


@dataclass(frozen=True)
class SerialLink:
    name: str
    baud: int


@dataclass(frozen=True)
class Board:
    """One emulated board: its model, its firmware (a registered name or ``module:function``,
    or C sources), which of its CAN modules sits on which line and which SCI on which link,
    and (C firmware) the absolute encoder on an SPI module's SPISTE: the I/O signal of its
    angle in degrees, with ``@ZERO_COUNTS`` after it if it is calibrated, and the I/O signals
    (volts) its ADC inputs read (Python firmware attaches its own SPI devices and ADC
    sources)."""

    name: str
    model: str  # f28335 or f28379d
    firmware: str | CFirmware
    can: dict[str, str] = field(default_factory=dict)  # module (A, B) -> line
    sci: dict[str, str] = field(default_factory=dict)  # port (A, B, C) -> link
    node_id: int = 1
    params: dict[str, str] = field(default_factory=dict)
    spi: dict[str, str] = field(default_factory=dict)  # module (A, B, C) -> encoder's signal
    adc: dict[str, str] = field(default_factory=dict)  # input (A0 .. D15) -> its signal (V)
    adc_noise_v: float = 0.0  # (C firmware) Gaussian noise on its ADC inputs, volts rms


@dataclass(frozen=True)
class Process:
    """A participant that is not a board (a plant, a host): ``python -m MODULE ARGS
    --socket PATH``. A python-can program names its line (``can_line``): the runner gives it
    ``--interface simcan --channel LINE`` and ``simcan_args`` on the simulated line, or the
    python-can bus the line moved to (``--bus``); a kernel participant names the lines it
    opens (``kernel_lines``), which cannot move."""

    name: str
    module: str
    args: tuple[str, ...] = ()
    can_line: str | None = None
    simcan_args: tuple[str, ...] = ()
    kernel_lines: tuple[str, ...] = ()  # lines it opens as a kernel participant (no --bus)


@dataclass(frozen=True)
class Limit:
    """A measurement the run's verdict checks: a field of the timing report within limits,
    of a message on a line (``line`` and ``message``), of a line (``line``), or of a board
    (``board``)."""

    field: str
    line: str | None = None
    message: str | None = None
    board: str | None = None
    low: float | None = None
    high: float | None = None
    clock: str = "any"  # judged in runs of this clock only ("virtual", "realtime", "any")
    req: str = ""  # the requirement it verifies (``req = "SRS-12"``), for traceability

    @property
    def name(self) -> str:
        where = self.board or " ".join(x for x in (self.line, self.message) if x)
        return f"{where}: {self.field}"

    @property
    def unit(self) -> str:
        """The field's unit, from its name (``period_mean_ms``, ``load_percent``); counts
        have none."""
        for suffix, unit in (("_ms", "ms"), ("_us", "us"), ("_percent", "%")):
            if self.field.endswith(suffix):
                return unit
        return "bit/s" if self.field == "bitrate" else ""

    def read(self, report: dict[str, Any]) -> float:
        """The field's value in ``report`` (NaN if the report has no such field)."""
        entry: Any = (report.get("boards", {}).get(self.board, {}) if self.board else
                      report.get("lines", {}).get(self.line, {}))
        if self.message is not None:
            entry = entry.get("messages", {}).get(self.message, {})
        value = entry.get(self.field)
        return float(value) if isinstance(value, int | float) else float("nan")


@dataclass(frozen=True)
class System:
    name: str
    lines: tuple[CanLine, ...]
    boards: tuple[Board, ...]
    serial: tuple[SerialLink, ...] = ()
    processes: tuple[Process, ...] = ()
    seed: int = 1
    duration_s: float = 2.0
    pythonpath: tuple[Path, ...] = ()  # where user firmware and plants are imported from
    limits: tuple[Limit, ...] = ()
    placement: str | None = None  # boards per process (bench.systems.placement); None: default
    faults: tuple[FaultSpec, ...] = ()  # injected in every run (bench.systems.fault_plan)

    @property
    def participants(self) -> int:
        return len(self.boards) + len(self.processes)

    def line(self, name: str) -> CanLine:
        return next(line for line in self.lines if line.name == name)
