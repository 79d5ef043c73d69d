"""The 12-bit ADC: 0..3.0 V, code = round(V / 3.0 * 4095) clipped to 0..4095.

Each channel is wired to a source: a named input of the board (sample-and-hold of what the plant
last published) or a function of bus time. Sampling happens on a trigger (a timer's start of
conversion, or software), and the result registers hold the codes until the next conversion.
Noise is Gaussian in volts, drawn from the board's seeded generator, so runs repeat exactly; the
conversion with its noise is the board model's, as a C board's (hal/noise.py).
The conversion and the input faults are the board model's (c_board/src/model_adc.c), which C
boards' ADCs run too; this class binds them to the Python HAL's sampling of every channel.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from bench.errors import ConfigError
from firmware_emulators.hal import _model
from firmware_emulators.hal.cpu import Isr
from firmware_emulators.hal.noise import BoardRandom
from firmware_emulators.hal.pins import Inputs

Source = str | Callable[[int], float]
FAULT_MODES = ("none", "open", "short", "stuck", "drift")  # (the model's ADC_FAULT_* order)


class Adc:
    def __init__(self, part: str, channels: int, inputs: Inputs, rng: BoardRandom,
                 noise_v: float = 0.0) -> None:
        self.part, self.channels, self.inputs, self.rng = part, channels, inputs, rng
        self.full_scale, self.vref = _model.ADC_FULL_SCALE, _model.ADC_VREF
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
        """The conversion of ``volts``, with the configured noise (the board model's)."""
        return self.rng.adc_code(volts, self.noise_v)

    def sample(self, now_ns: int) -> list[int]:
        """Convert every connected channel at ``now_ns``; the results stay until the next."""
        faults = self.faults
        for channel, source in sorted(self.sources.items()):
            volts = source(now_ns) if callable(source) else self.inputs.get(source)
            if faults and channel in faults:
                volts = self._faulty(channel, volts, now_ns)
                if math.isnan(volts):
                    continue  # stuck: the result register keeps its last conversion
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
        if since is None:  # (a drift counts from the fault's first conversion)
            self.faults[channel] = (mode, rate, now_ns)
            since = now_ns
        return _model.adc_fault_volts(FAULT_MODES.index(mode), rate, since, now_ns, volts)

    def volts(self, code: int) -> float:
        return code * self.vref / self.full_scale
