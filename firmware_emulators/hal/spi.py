"""An SPI master: chip selects with devices on them, transfers that cost CPU time (the board
model's cost of a transfer at the master's bit rate: c_board/src/model_spi.c)."""

from __future__ import annotations

from typing import Protocol

from bench.errors import ConfigError
from firmware_emulators.hal.cpu import Cpu


class SpiDevice(Protocol):
    def transfer(self, now_ns: int) -> bytes: ...


class SpiMaster:
    def __init__(self, label: str, cpu: Cpu, clock_hz: int = 1_000_000,
                 chip_selects: int = 4, module: int = 0) -> None:
        self.label, self.cpu, self.clock_hz, self.module = label, cpu, clock_hz, module
        cpu.model.spi_config(module, clock_hz, 8)
        self.devices: dict[int, SpiDevice] = {}
        self.chip_selects = chip_selects
        self.transfers = 0

    def attach(self, chip_select: int, device: SpiDevice) -> None:
        if not 0 <= chip_select < self.chip_selects:
            raise ConfigError(f"{self.label} has chip selects 0..{self.chip_selects - 1}")
        self.devices[chip_select] = device

    def transfer(self, chip_select: int) -> bytes:
        """Clock one frame in from the device; the CPU waits for it (polled transfer)."""
        device = self.devices.get(chip_select)
        if device is None:
            raise ConfigError(f"{self.label}: nothing on chip select {chip_select}")
        data = device.transfer(self.cpu.node.now)
        self.cpu.model.spi_charge(self.module, len(data) * 8)
        self.transfers += 1
        return data
