"""A board: one part's peripherals around a CPU, attached to the kernel as one participant.

Firmware receives the :class:`Board` and touches the hardware only through it: ``timer``
(CPU timer interrupts with a cycle cost), ``can[letter]`` (mailboxes), ``adc``, ``spi(letter)``,
``gpio``, ``inputs`` / ``outputs`` (named physical values). Every random draw comes from
``rng``, seeded from the run's seed (the board model's generator, which a C board's noise
comes from too: hal/noise.py), and nothing reads the wall clock.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TypeVar, cast

from bench.bus.reports import BoardReport
from bench.errors import ConfigError
from firmware_emulators.boards.spec import BoardSpec, PeripheralError
from firmware_emulators.hal import Adc, CanController, Cpu, Gpio, Inputs, Outputs, SpiMaster
from firmware_emulators.hal.cpu import Cost, Isr
from firmware_emulators.hal.node import Node
from firmware_emulators.hal.noise import BoardRandom
from firmware_emulators.hal.sci import Sci

P = TypeVar("P", str, int, float, bool)
_WORDS = {str: "a text", int: "a whole number", float: "a number", bool: "true or false"}
_BOOLS = {"true": True, "yes": True, "1": True, "false": False, "no": False, "0": False}


def _parsed(kind: type, text: str) -> object:
    if kind is bool:
        if text.lower() not in _BOOLS:
            raise ValueError(text)
        return _BOOLS[text.lower()]
    if kind is int:
        try:
            return int(text)
        except ValueError:
            return int(text, 0)  # 0x600, 0b101
    if kind is float:
        value = float(text)
        if not math.isfinite(value):
            raise ValueError(text)
        return value
    return text


class Board:
    def __init__(self, spec: BoardSpec, node: Node, can_lines: dict[str, str],
                 seed: int = 0, params: dict[str, str] | None = None,
                 sci_links: dict[str, str] | None = None) -> None:
        self.spec = spec
        self.node = node
        self.name = node.name
        self.params = dict(params or {})
        self.rng = BoardRandom(f"{seed}:{node.name}")  # same run seed, own stream per board
        # faults on its protected frames now (boards/faults.py): kind -> its parameters
        self.cpu = Cpu(node, spec.clock_hz, spec.cpu_timers, spec.part, spec.can_kind == "eCAN")
        self.inputs = Inputs(node)
        self.outputs = Outputs(node)
        self.adc = Adc(spec.part, spec.adc_channels, self.inputs, self.rng)
        self.gpio = Gpio(spec.part, spec.gpio, self.cpu, self.inputs, self.outputs)
        self.can: dict[str, CanController] = {}
        for module, line in sorted(can_lines.items()):
            letter = spec.can(module)
            port = node.port(line)
            label = f"{spec.part} {spec.can_kind}-{letter} on {line}"
            self.can[letter] = CanController(label, port, self.cpu, spec.can_modules.index(letter))
        self._spi: dict[str, SpiMaster] = {}
        self.sci_ports: dict[str, Sci] = {}
        for port_letter, link in sorted((sci_links or {}).items()):
            letter = spec.sci_port(port_letter)
            label = f"{spec.part} SCI-{letter} on {link}"
            self.sci_ports[letter] = Sci(label, spec.sci.index(letter), node.serial(link),
                                         self.cpu)

    def can_module(self, letter: str) -> CanController:
        letter = self.spec.can(letter)
        if letter not in self.can:
            attached = ", ".join(sorted(self.can)) or "none"
            raise PeripheralError(
                f"its firmware uses {self.spec.part} {self.spec.can_kind}-{letter}, which is "
                f"not attached to a line (attached: {attached}); attach it: can = {{ {letter} "
                f'= "LINE" }} in a system file, --can {letter}=LINE with hil-bench emulate'
            )
        return self.can[letter]

    def sci(self, letter: str) -> Sci:
        letter = self.spec.sci_port(letter)
        if letter not in self.sci_ports:
            attached = ", ".join(sorted(self.sci_ports)) or "none"
            raise PeripheralError(
                f"its firmware uses {self.spec.part} SCI-{letter}, which is not attached to a "
                f"link (attached: {attached}); attach it: sci = {{ {letter} = \"LINK\" }} in "
                f"a system file, --sci {letter}=LINK with hil-bench emulate"
            )
        return self.sci_ports[letter]

    def spi(self, letter: str) -> SpiMaster:
        letter = self.spec.spi_port(letter)
        if letter not in self._spi:
            self._spi[letter] = SpiMaster(f"{self.spec.part} SPI-{letter}", self.cpu,
                                          module="ABC".index(letter))
        return self._spi[letter]

    def spi_masters(self) -> list[SpiMaster]:
        """The SPI masters firmware has used so far."""
        return [self._spi[letter] for letter in sorted(self._spi)]

    def timer(self, name: str, period_ns: int, body: Callable[[], None], cost: Cost,
              first_ns: int = 0) -> Isr:
        return self.cpu.timer(name, period_ns, body, cost, first_ns)

    def param(self, key: str, default: P) -> P:
        """A parameter from the system (``params = { period_ms = "10" }``: strings there), as
        the type of ``default``: ``board.param("period_ms", 10.0)`` is a float, ``("frames",
        12)`` an int (``0x600`` too), ``("enabled", True)`` a bool (true/false, yes/no, 1/0).
        A value that is not of that type is one error naming the board and the key."""
        text = self.params.get(key)
        if text is None:
            return default
        kind = type(default)
        try:
            return cast(P, _parsed(kind, text.strip()))
        except ValueError:
            raise ConfigError(f"board {self.name}: param {key} = {text!r}: give "
                              f"{_WORDS[kind]}") from None

    def report(self) -> BoardReport:
        return {
            "board": self.spec.part, "cpu": self.cpu.report(),
            "can": {letter: ctrl.report() for letter, ctrl in self.can.items()},
            "sci": {letter: sci.report() for letter, sci in self.sci_ports.items()},
            "adc_conversions": self.adc.conversions,
        }
