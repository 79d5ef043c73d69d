"""What each emulated part has. Asking for more than a part has fails at start-up with one
error naming the part and what it does have."""

from __future__ import annotations

from dataclasses import dataclass

from bench.errors import BenchError


class PeripheralError(BenchError, ValueError):
    """Firmware or a command line asked a board for a peripheral its part does not have."""


@dataclass(frozen=True)
class BoardSpec:
    name: str  # what users type: --board f28335
    part: str
    clock_hz: int
    can_modules: tuple[str, ...]
    can_kind: str  # "eCAN" (mailbox search from 31 down) or "DCAN" (from 1 up)
    sci: tuple[str, ...]
    spi: tuple[str, ...]
    adc_channels: int
    gpio: int
    adc_modules: tuple[str, ...] = ("A",)  # a C board's ADCs (its wiring: A0, B3, ...)
    cpu_timers: int = 3

    def _check(self, what: str, wanted: str, have: tuple[str, ...]) -> str:
        if wanted not in have:
            raise PeripheralError(
                f"{self.part} has {what} {', '.join(have)}; there is no {what}-{wanted}"
            )
        return wanted

    def can(self, module: str) -> str:
        return self._check(self.can_kind, module.upper(), self.can_modules)

    def sci_port(self, port: str) -> str:
        return self._check("SCI", port.upper(), self.sci)

    def spi_port(self, port: str) -> str:
        return self._check("SPI", port.upper(), self.spi)

    def adc_channel(self, channel: int) -> int:
        if not 0 <= channel < self.adc_channels:
            raise PeripheralError(
                f"{self.part} has {self.adc_channels} ADC channels (0..{self.adc_channels - 1}); "
                f"there is no channel {channel}"
            )
        return channel


F28335 = BoardSpec(
    name="f28335", part="TMS320F28335", clock_hz=150_000_000, can_modules=("A", "B"),
    can_kind="eCAN", sci=("A", "B", "C"), spi=("A",), adc_channels=16, gpio=88,
)
# One C28x CPU of the dual-core part is modelled; its four ADCs in 12-bit mode offer 24
# single-ended inputs (ADCINA0-5, B0-5, C2-5, D0-5, A14, A15, C14, C15), numbered 0..23.
F28379D = BoardSpec(
    name="f28379d", part="TMS320F28379D", clock_hz=200_000_000, can_modules=("A", "B"),
    can_kind="DCAN", sci=("A", "B", "C", "D"), spi=("A", "B", "C"), adc_channels=24, gpio=169,
    adc_modules=("A", "B", "C", "D"),
)

BOARDS = {spec.name: spec for spec in (F28335, F28379D)}


def board_spec(name: str) -> BoardSpec:
    try:
        return BOARDS[name.lower()]
    except KeyError:
        raise PeripheralError(
            f"unknown board {name!r}; the boards are: {', '.join(BOARDS)}"
        ) from None
