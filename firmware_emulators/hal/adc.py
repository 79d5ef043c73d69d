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
from bench.units import NS_PER_S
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
        # channel -> (mode, drift V/s, since ns) of a fault (boards/faults.py)
        self.faults: dict[int, tuple[str, float, int | None]] = {}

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
        isr.add_trigger(self.sample)

    def code(self, volts: float) -> int:
        """The conversion of ``volts``, with the configured noise."""
        if self.noise_v:
            volts += self.rng.gauss(0.0, self.noise_v)
        return max(0, min(self.full_scale, round(volts / self.vref * self.full_scale)))

    def sample(self, now_ns: int) -> list[int]:
        """Convert every connected channel at ``now_ns``; the results stay until the next."""
        faults = self.faults
        for channel, source in sorted(self.sources.items()):
            volts = source(now_ns) if callable(source) else self.inputs.get(source)
            if faults and channel in faults:
                if faults[channel][0] == "stuck":
                    continue  # the result register keeps its last conversion
                volts = self._faulty(channel, volts, now_ns)
            self.results[channel] = self.code(volts)
        self.conversions += 1
        return self.results

    def set_fault(self, channel: int, mode: str | None, rate_v_per_s: float = 0.0) -> None:
        """An input fault from now on (None: repaired): ``open`` reads the reference,
        ``short`` 0 V, ``stuck`` its last conversion, ``drift`` adds ``rate`` V/s."""
        if mode is None:
            self.faults.pop(channel, None)
        else:
            self.faults[channel] = (mode, rate_v_per_s, None)

    def _faulty(self, channel: int, volts: float, now_ns: int) -> float:
        mode, rate, since = self.faults[channel]
        if mode == "open":
            return self.vref
        if mode == "short":
            return 0.0
        if since is None:
            self.faults[channel] = (mode, rate, now_ns)
            since = now_ns
        return volts + rate * (now_ns - since) / NS_PER_S

    def volts(self, code: int) -> float:
        return code * self.vref / self.full_scale
