"""What a kernel is started with: its lines, its clock, and its limits."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

from bench.bus.fault_spec import FaultSpec, parse_fault
from bench.bus.fault_targets import FaultTargets, check_fault
from bench.bus.paths import resolve_socket_path
from bench.errors import ConfigError
from bench.units import NS_PER_S

MAX_CLASSIC_BITRATE = 1_000_000
MIN_BITRATE = 5_000
_LINE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,63}")
CLOCKS = ("virtual", "realtime")
# log formats whose channel is a number: a kernel's log numbers its lines in their order
NUMBERED_CHANNEL_FORMATS = (".blf", ".asc", ".trc", ".mf4")


@dataclass(frozen=True)
class LineSpec:
    """A CAN line: a name users type (``palexo.left``) and a bitrate in bit/s."""

    name: str
    bitrate: int = 1_000_000

    def __post_init__(self) -> None:
        if not _LINE_NAME.fullmatch(self.name):
            raise ConfigError(
                f"line name {self.name!r}: use letters, digits, '.', '_' or '-' (at most 64)"
            )
        if not MIN_BITRATE <= self.bitrate <= MAX_CLASSIC_BITRATE:
            raise ConfigError(
                f"line {self.name}: bitrate {self.bitrate} bit/s is outside classic CAN's "
                f"{MIN_BITRATE}..{MAX_CLASSIC_BITRATE}"
            )

    @classmethod
    def parse(cls, text: str) -> LineSpec:
        """``NAME`` or ``NAME:BITRATE`` (``palexo.left:1000000``)."""
        name, rate = split_spec(text, "line", "bitrate")
        return cls(name) if rate is None else cls(name, rate)


def split_spec(text: str, what: str, unit: str) -> tuple[str, int | None]:
    """``NAME[:NUMBER]`` into its parts, with one clear error for a number that is not one."""
    name, sep, number = text.partition(":")
    if not sep:
        return name, None
    try:
        return name, int(number)
    except ValueError:
        raise ConfigError(f"{what} {text!r}: {unit} {number!r} is not a whole number") from None


@dataclass(frozen=True)
class SerialSpec:
    """A serial link (UART, 8N1): ``gui:115200``."""

    name: str
    baud: int = 115_200

    def __post_init__(self) -> None:
        if not _LINE_NAME.fullmatch(self.name):
            raise ConfigError(f"serial link name {self.name!r}: letters, digits, '.', '_', '-'")
        if not 300 <= self.baud <= 12_000_000:
            raise ConfigError(f"serial link {self.name}: baud {self.baud} is outside 300..12M")

    @classmethod
    def parse(cls, text: str) -> SerialSpec:
        name, baud = split_spec(text, "serial link", "baud")
        return cls(name) if baud is None else cls(name, baud)


@dataclass
class KernelConfig:
    """Everything a kernel run is configured with (the ``hil-bench bus`` options)."""

    lines: list[LineSpec]
    clock: str = "virtual"
    socket_path: Path = field(default_factory=resolve_socket_path)
    participants: int = 0  # hold bus time at 0 until this many timed participants have joined
    until_ns: int | None = None  # end the run at this bus time
    watchdog_s: float = 10.0  # wall seconds a woken participant may take to yield
    log_path: Path | None = None  # bus log of every line, in the format its suffix names
    stats_path: Path | None = None  # JSON report written at the end
    tx_queue: int = 64  # frames a port may have accepted and not yet transmitted
    serial: list[SerialSpec] = field(default_factory=list)  # serial links (UART, 8N1)
    faults: list[FaultSpec] = field(default_factory=list)  # the kernel's (server/injection.py)

    def __post_init__(self) -> None:
        names = [line.name for line in self.lines] + [link.name for link in self.serial]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ConfigError(f"line or serial link given twice: {', '.join(duplicates)}")
        if self.clock not in CLOCKS:
            raise ConfigError(f"clock {self.clock!r}: choose one of {', '.join(CLOCKS)}")
        if self.participants < 0 or self.tx_queue < 1 or self.watchdog_s <= 0:
            raise ConfigError("participants >= 0, tx_queue >= 1 and watchdog > 0 are required")
        if self.until_ns is not None and self.until_ns < 0:
            raise ConfigError("the end time must not be negative")
        for fault in self.faults:
            self._check_fault(fault)

    def to_json(self) -> str:
        """The whole configuration as one JSON text (what a runner hands the kernel process
        it starts: :meth:`from_json` reads it back, equal)."""
        return json.dumps({
            "lines": [[line.name, line.bitrate] for line in self.lines], "clock": self.clock,
            "socket_path": str(self.socket_path), "participants": self.participants,
            "until_ns": self.until_ns, "watchdog_s": self.watchdog_s,
            "log_path": None if self.log_path is None else str(self.log_path),
            "stats_path": None if self.stats_path is None else str(self.stats_path),
            "tx_queue": self.tx_queue, "serial": [[s.name, s.baud] for s in self.serial],
            "faults": [fault.text for fault in self.faults]})

    @classmethod
    def from_json(cls, text: str) -> KernelConfig:
        try:
            data = json.loads(text)
            return cls(
                [LineSpec(name, bitrate) for name, bitrate in data["lines"]], data["clock"],
                Path(data["socket_path"]), data["participants"], data["until_ns"],
                data["watchdog_s"], None if data["log_path"] is None else Path(data["log_path"]),
                None if data["stats_path"] is None else Path(data["stats_path"]),
                data["tx_queue"], [SerialSpec(name, baud) for name, baud in data["serial"]],
                [parse_fault(spec) for spec in data["faults"]])
        except (ValueError, KeyError, TypeError) as exc:
            if isinstance(exc, ConfigError):
                raise
            raise ConfigError(f"--config: not a kernel configuration ({exc})") from None

    def _check_fault(self, fault: FaultSpec) -> None:
        check_fault(fault, FaultTargets(
            "the kernel", boards=None, lines=[line.name for line in self.lines],
            links=[link.name for link in self.serial],
            end_s=None if self.until_ns is None else self.until_ns / NS_PER_S, layer="kernel"))
