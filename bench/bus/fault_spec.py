"""The fault language: ``KIND:TARGET@TIME[+DURATION][,key=value...]``.

One spec names what goes wrong, where, and when in bus time, e.g. ``crash:MotorL1@2.0``,
``babble:palexo.left@1.5+0.5,id=0x000`` or ``delay:AngleL3@2+1,us=300``. It is parsed here,
at the bottom of the bench, because the two layers that inject faults both read it: the
kernel (what happens on the wire and to processes: :mod:`bench.bus.server.injection`) and the boards
(what happens inside a board: :mod:`firmware_emulators.boards.faults`). Which faults a system
can take, and the checks against its boards and lines, are :mod:`bench.systems.fault_plan`.

Every mistake is one :class:`~bench.errors.ConfigError` that names the spec and what to write.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from bench.errors import ConfigError
from bench.units import NS_PER_S

ENCODER_MODES = ("stuck", "parity", "magnet", "cordic")
ADC_MODES = ("open", "short", "stuck", "drift")


@dataclass(frozen=True)
class Kind:
    """A fault kind: what it targets, which layer injects it, the keys it takes, and what it
    asks of the run. Its start and end are the layer's: ``HANDLERS`` of
    :mod:`bench.bus.server.injection` for the kernel's kinds, ``ACTIONS`` of
    :mod:`firmware_emulators.boards.faults` for the boards' (a test checks that each kind has
    its handler there and nowhere else)."""

    name: str
    target: str  # "board", "line" or "link" (a serial link)
    layer: str  # "kernel" (the wire, the processes) or "board" (inside the board process)
    # key -> (int, float or the words it takes; its default, None: required)
    keys: dict[str, tuple[type | tuple[str, ...], float | str | None]]
    duration: bool  # whether +DURATION means something (an end of the fault)
    what: str
    whole_process: bool = False  # acts on the board's process: the board runs alone in one
    kills: bool = False  # the board's process ends (its report is not expected)
    needs_can: bool = False  # acts on the board's CAN frames: the board must be on a line
    # what is wrong with the kind's values together, or "" (each key's type is checked first)
    check: Callable[[dict[str, Any]], str] = lambda params: ""


def _counter_step(p: dict[str, Any]) -> str:
    return ("" if p["step"] <= 15 and p["step"] != 1 else
            "step= 0 (frozen) or 2..15 (1 is the normal count)")


def _garbage_count(p: dict[str, Any]) -> str:
    return "" if 1 <= p["count"] <= 65536 else "count= 1..65536 bytes"


def _drop_every(p: dict[str, Any]) -> str:
    return "" if p["every"] >= 1 else "every= 1 (every byte) or more"


def _babble_frame(p: dict[str, Any]) -> str:
    return ("" if p["id"] <= 0x7FF and p["dlc"] <= 8 else
            "a babbling frame has a standard ID (0..0x7FF) and a DLC of 0..8")


def _error_rate(p: dict[str, Any]) -> str:
    if not 0 < p["rate"] <= 10_000:
        return "rate= errors per second, above 0 and at most 10000"
    return "" if p["id"] <= 0x7FF else "id= is a standard ID (0..0x7FF)"


KINDS = {k.name: k for k in (
    Kind("crash", "board", "kernel", {}, False,
         "the board's process is killed (SIGKILL) and leaves the bus", whole_process=True,
         kills=True),
    Kind("hang", "board", "kernel", {}, True,
         "the board's process is stopped (SIGSTOP) and, after DURATION, resumed (SIGCONT)",
         whole_process=True),
    Kind("silent", "board", "board", {}, True,
         "the firmware's transmit requests go nowhere (its mailboxes stay quiet)",
         needs_can=True),
    Kind("delay", "board", "board", {"us": (float, None)}, True,
         "every frame the board transmits is handed to the line us microseconds late",
         needs_can=True),
    Kind("babble", "line", "kernel", {"id": (int, 0), "dlc": (int, 8)}, True,
         "a babbling idiot sends frames of ID id back to back", check=_babble_frame),
    Kind("bus-off", "board", "kernel", {}, False,
         "bit errors on the board's frames raise its TEC until it is bus-off; it recovers "
         "after 128 x 11 recessive bits (ISO 11898-1)", needs_can=True),
    Kind("error-frames", "line", "kernel", {"rate": (float, 100.0), "id": (int, -1)}, True,
         "bit errors on the line's next frame (of ID id), rate times a second",
         check=_error_rate),
    Kind("serial-garbage", "link", "kernel", {"count": (int, 64), "seed": (int, 1)}, False,
         "count seeded random bytes on the link, as from a second device on it",
         check=_garbage_count),
    Kind("serial-drop", "link", "kernel", {"every": (int, 1)}, True,
         "every every-th byte on the link is lost (1: all), its sender unaware",
         check=_drop_every),
    Kind("bad-crc", "board", "board", {}, True,
         "the board's protected frames carry a wrong checksum"),
    Kind("bad-counter", "board", "board", {"step": (int, 0)}, True,
         "the board's alive counters advance by step instead of 1 (0: frozen)",
         check=_counter_step),
    Kind("stale", "board", "board", {}, True,
         "the board's frames repeat the values of the fault's start (counter and checksum "
         "valid)"),
    Kind("encoder", "board", "board", {"mode": (ENCODER_MODES, "stuck"), "cs": (int, -1)}, True,
         "the board's SPI encoders (or the one on chip select cs) stick or report a fault"),
    Kind("adc", "board", "board", {"channel": (int, None), "mode": (ADC_MODES, "stuck"),
                                   "rate": (float, 0.1)}, True,
         "an ADC input is open (reads the reference), shorted (0 V), stuck, or drifts by "
         "rate V/s"),
)}

_SPEC = re.compile(r"(?P<kind>[a-z-]+):(?P<target>[A-Za-z0-9._-]+)@(?P<time>[0-9.]+)"
                   r"(?:\+(?P<duration>[0-9.]+))?")
_NUMBER = re.compile(r"\d+(\.\d*)?|\.\d+")
FORM = "KIND:TARGET@TIME[+DURATION][,key=value...]"


@dataclass(frozen=True)
class FaultSpec:
    kind: str
    target: str
    start_s: float
    duration_s: float | None = None  # None: until the end of the run
    params: dict[str, float | str] = field(default_factory=dict)  # every key, filled

    @property
    def text(self) -> str:
        """The spec as a user writes it (defaults filled in): parsed back, it is equal."""
        text = f"{self.kind}:{self.target}@{self.start_s:g}"
        if self.duration_s is not None:
            text += f"+{self.duration_s:g}"
        for key, (_, default) in KINDS[self.kind].keys.items():
            value = self.params[key]
            if value != default:
                shown = (value if isinstance(value, str) else hex(int(value)) if key == "id"
                         else format(value, "g"))
                text += f",{key}={shown}"
        return text

    @property
    def start_ns(self) -> int:
        return round(self.start_s * NS_PER_S)

    @property
    def end_ns(self) -> int | None:
        return None if self.duration_s is None else round((self.start_s + self.duration_s)
                                                            * NS_PER_S)

    @property
    def layer(self) -> str:
        return KINDS[self.kind].layer

    def __hash__(self) -> int:
        return hash(self.text)


def parse_fault(text: str, where: str = "--fault") -> FaultSpec:
    """One spec, checked in itself (a kind, a time, its keys); against a system: plan."""
    head, *pairs = text.strip().split(",")
    match = _SPEC.fullmatch(head)
    if match is None:
        raise ConfigError(f"{where} {text!r}: write {FORM}, e.g. crash:MotorL1@2.0 or "
                          "babble:palexo.left@1.5+0.5,id=0x000")
    kind = KINDS.get(match["kind"])
    if kind is None:
        raise ConfigError(f"{where} {text!r}: unknown fault kind {match['kind']!r}; choose "
                          f"one of {', '.join(KINDS)}")
    start, duration = (_seconds(match[g], where, text) for g in ("time", "duration"))
    assert start is not None
    if duration is not None and not kind.duration:
        raise ConfigError(f"{where} {text!r}: a {kind.name} fault has no duration (drop "
                          f"+{match['duration']})")
    if duration is not None and duration <= 0:
        raise ConfigError(f"{where} {text!r}: give a duration above 0")
    params = _params(kind, pairs, where, text)
    return FaultSpec(kind.name, match["target"], start, duration, params)


def _seconds(number: str | None, where: str, text: str) -> float | None:
    if number is None:
        return None
    if not _NUMBER.fullmatch(number):
        raise ConfigError(f"{where} {text!r}: {number!r} is not a time in seconds")
    return float(number)


def _params(kind: Kind, pairs: list[str], where: str, text: str) -> dict[str, float | str]:
    given: dict[str, float | str] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or key not in kind.keys:
            keys = ", ".join(kind.keys) or "none"
            raise ConfigError(f"{where} {text!r}: {pair!r} is not a key=value of the {kind.name} "
                              f"fault (its keys: {keys})")
        if key in given:
            raise ConfigError(f"{where} {text!r}: {key} is given twice")
        number_type = kind.keys[key][0]
        if isinstance(number_type, tuple):
            if value not in number_type:
                raise ConfigError(f"{where} {text!r}: {key}={value!r}: choose one of "
                                  f"{', '.join(number_type)}")
            given[key] = value
            continue
        try:
            number = int(value, 0) if number_type is int else float(value)
        except ValueError:
            raise ConfigError(f"{where} {text!r}: {key}={value!r} is not "
                              f"{'a whole number' if number_type is int else 'a number'}"
                              ) from None
        if number < 0 or not math.isfinite(number):
            raise ConfigError(f"{where} {text!r}: {key}={value} must be a finite number >= 0")
        given[key] = number
    params: dict[str, float | str] = {}
    for key, (_, default) in kind.keys.items():
        if key not in given and default is None:
            raise ConfigError(f"{where} {text!r}: the {kind.name} fault needs {key}=...")
        params[key] = given.get(key, default)  # type: ignore[assignment]
    wrong = kind.check(params)
    if wrong:
        raise ConfigError(f"{where} {text!r}: {wrong}")
    return params
