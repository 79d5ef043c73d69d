"""The wearer's motions: walking from normative gait curves, and sit-to-stand.

Walking: the hip and knee flexion of normative adult gait (Winter's curves as 6-harmonic
Fourier series, :mod:`firmware_emulators.plant.gait`). The left and right legs are half a cycle
apart; stance (heel strike to toe off) is the first 62 % of each leg's cycle (the paper's
figure). Cadence sets the stride time; the step length scales the hip's swing about its mean
(against the normative 0.7 m); each stride's duration and amplitude vary by a seeded few per cent.

Plantar load: in stance the foot carries the body's weight with the double hump of the
vertical ground reaction (1.1 x at loading and push-off, 0.8 x at mid-stance), handed over
between the feet in double support; the centre of pressure rolls from the heel over the
metatarsals to the toe (heel strike -> flat foot -> toe off); in swing each cell only feels
the insole's strap preload.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from firmware_emulators.plant.gait import (
    HIP_FIT,
    KNEE_FIT,
    STANCE_FRACTION,
    Strides,
    fourier,
    rollover,
    vertical_load,
)
from firmware_emulators.plant.knee import params as P

NORMATIVE_STEP_LENGTH_M = 0.7


@dataclass(frozen=True)
class Leg:
    hip: float  # deg, flexion positive (the encoder's CCW), 0 standing
    knee: float  # deg of flexion, 0 extended
    cells_kgf: tuple[float, float, float]  # heel, metatarsal, toe
    stance: bool


def plantar_cells(s: float | None) -> tuple[float, float, float]:
    """Heel, metatarsal and toe load (kgf) at fraction ``s`` of stance; ``None`` in swing."""
    pre = P.LOAD_CELL_PRELOAD_KGF
    if s is None:
        return (pre, pre, pre)
    load = P.WEARER_MASS_KG * vertical_load(s)
    heel, meta, toe = rollover(s)
    return (pre + load * heel, pre + load * meta, pre + load * toe)


class Walk:
    def __init__(self, cadence: float = 90.0, step_length_m: float = 0.7, seed: int = 1,
                 variability: float = 0.02) -> None:
        self.strides = Strides(120.0 / cadence, seed, variability)  # a stride is two steps
        self.stride_s = self.strides.stride_s
        self.hip_scale = step_length_m / NORMATIVE_STEP_LENGTH_M

    def cycle(self, t: float) -> tuple[float, float]:
        """The left leg's phase in its stride (0 = heel strike) and the stride's scale."""
        phase, _, scale = self.strides.at(t)
        return phase, scale

    def leg(self, phase: float, scale: float) -> Leg:
        mean = HIP_FIT[0]
        hip = mean + (fourier(HIP_FIT, phase) - mean) * self.hip_scale * scale
        knee = max(0.0, fourier(KNEE_FIT, phase) * scale)
        stance = phase < STANCE_FRACTION
        return Leg(hip, knee, plantar_cells(phase / STANCE_FRACTION if stance else None),
                   stance)

    def at(self, t: float) -> tuple[Leg, Leg]:
        phase, scale = self.cycle(t)
        return self.leg(phase, scale), self.leg((phase + 0.5) % 1.0, scale)


class SitToStand:
    """Stand 1.5 s, sit down in 2 s, sit 1.5 s, stand up in 2 s, over and over; the right hip
    a little behind the left (the paper saw the two differ slightly). Both feet stay loaded."""

    CYCLE_S = 7.0
    SEAT_HIP_DEG = 85.0
    SEAT_KNEE_DEG = 85.0

    def depth(self, t: float) -> float:
        u = t % self.CYCLE_S
        if u < 1.5:
            return 0.0
        if u < 3.5:
            return 0.5 - 0.5 * math.cos(math.pi * (u - 1.5) / 2.0)
        if u < 5.0:
            return 1.0
        return 0.5 + 0.5 * math.cos(math.pi * (u - 5.0) / 2.0)

    def at(self, t: float) -> tuple[Leg, Leg]:
        legs = []
        for lag, offset in ((0.0, 0.0), (0.08, 2.0)):
            d = self.depth(max(0.0, t - lag))
            seated_share = 0.5 * (1 - d) + 0.12 * d  # of the body's weight, per foot
            load = P.WEARER_MASS_KG * seated_share
            cells = (P.LOAD_CELL_PRELOAD_KGF + 0.45 * load,
                     P.LOAD_CELL_PRELOAD_KGF + 0.4 * load,
                     P.LOAD_CELL_PRELOAD_KGF + 0.15 * load)
            legs.append(Leg(self.SEAT_HIP_DEG * d + offset * d, self.SEAT_KNEE_DEG * d, cells,
                            True))
        return legs[0], legs[1]


def motion(name: str, cadence: float = 90.0, step_length_m: float = 0.7,
           seed: int = 1) -> Walk | SitToStand:
    if name == "walk":
        return Walk(cadence, step_length_m, seed)
    if name == "sit-to-stand":
        return SitToStand()
    from bench.errors import ConfigError

    raise ConfigError(f"unknown KNEE motion {name!r}; known: walk, sit-to-stand")
