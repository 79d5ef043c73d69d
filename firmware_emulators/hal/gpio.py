"""General-purpose pins: inputs read named values of the board's inputs (contact switches),
outputs are recorded with the bus time they were written at (enable lines)."""

from __future__ import annotations

from bench.errors import ConfigError
from firmware_emulators.hal.cpu import Cpu
from firmware_emulators.hal.pins import Inputs, Outputs


class Gpio:
    def __init__(self, part: str, pins: int, cpu: Cpu, inputs: Inputs, outputs: Outputs) -> None:
        self.part, self.pins, self.cpu, self.inputs, self.outputs = part, pins, cpu, inputs, outputs
        self.names: dict[int, str] = {}

    def _check(self, pin: int) -> None:
        if not 0 <= pin < self.pins:
            raise ConfigError(f"{self.part} has GPIO0..GPIO{self.pins - 1}; no GPIO{pin}")

    def connect(self, pin: int, name: str) -> None:
        self._check(pin)
        self.names[pin] = name

    def read(self, pin: int) -> bool:
        self._check(pin)
        return self.inputs.get(self.names.get(pin, f"gpio{pin}")) >= 0.5

    def write(self, pin: int, level: bool) -> None:
        self._check(pin)
        name = self.names.get(pin, f"gpio{pin}")
        self.cpu.emit(lambda t: self.outputs.write(t, name, 1.0 if level else 0.0))
