"""The 12-bit ADC: 0..3.0 V, code = round(V / 3.0 * 4095) clipped to 0..4095.

Each channel is wired to a source: a named input of the board (sample-and-hold of what the plant
last published) or a function of bus time. Sampling happens on a trigger (a timer's start of
conversion, or software), and the result registers hold the codes until the next conversion.
Noise is Gaussian in volts, drawn from the board's seeded generator, so runs repeat exactly.
"""

from __future__ import annotations

import random
from collections.abc import Callable

from bench.errors import ConfigError
from firmware_emulators.hal.cpu import Isr
from firmware_emulators.hal.pins import Inputs

Source = str | Callable[[int], float]


class Adc:
    def __init__(self, part: str, channels: int, inputs: Inputs, rng: random.Random,
                 bits: int = 12, vref: float = 3.0, noise_v: float = 0.0) -> None:
        self.part, self.channels, self.inputs, self.rng = part, channels, inputs, rng
        self.full_scale = (1 << bits) - 1
        self.vref = vref
        self.noise_v = noise_v
        self.sources: dict[int, Source] = {}
        self.results = [0] * channels
        self.conversions = 0

    def connect(self, channel: int, source: Source) -> None:
        """Wire ``channel`` to a named input or to ``f(bus_time_ns) -> volts``."""
        if not 0 <= channel < self.channels:
            raise ConfigError(
                f"{self.part} has ADC channels 0..{self.channels - 1}; there is no channel "
                f"{channel}"
            )
        self.sources[channel] = source

    def trigger_on(self, isr: Isr) -> None:
        """Convert at every trigger of ``isr``'s timer (a timer start-of-conversion): at the
        timer event itself, even when the CPU runs the ISR later."""
        isr.triggers.append(self.sample)

    def code(self, volts: float) -> int:
        """The conversion of ``volts``, with the configured noise."""
        if self.noise_v:
            volts += self.rng.gauss(0.0, self.noise_v)
        return max(0, min(self.full_scale, round(volts / self.vref * self.full_scale)))

    def sample(self, now_ns: int) -> list[int]:
        """Convert every connected channel at ``now_ns``; the results stay until the next."""
        for channel, source in sorted(self.sources.items()):
            volts = source(now_ns) if callable(source) else self.inputs.get(source)
            self.results[channel] = self.code(volts)
        self.conversions += 1
        return self.results

    def volts(self, code: int) -> float:
        return code * self.vref / self.full_scale
