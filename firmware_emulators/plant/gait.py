"""Normative adult gait in the sagittal plane, for every plant whose wearer walks.

Hip flexion, knee flexion and ankle dorsiflexion of normative adult gait at natural cadence
(Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed., 2009; read at 5 % steps
of the cycle from heel strike), each fitted with a 6-harmonic Fourier series so the curves are
smooth and periodic and have exact derivatives: a wearer that tracks them needs the reference's
speed and acceleration too. Stance is the first 62 % of the cycle.
"""

from __future__ import annotations

import bisect
import functools
import math
import random

import numpy as np

from firmware_emulators.plant._gait import fourier_derivatives

STANCE_FRACTION = 0.62
HARMONICS = 6
PERCENT = np.arange(0, 100, 5)
NORMATIVE_HIP_DEG = np.array([30, 29, 27, 24, 20, 16, 12, 8, 4, 0, -4, -8, -9, -6, 1, 10,
                              19, 26, 30, 31], dtype=float)
NORMATIVE_KNEE_DEG = np.array([5, 12, 17, 19, 17, 13, 9, 6, 5, 7, 12, 21, 33, 46, 57, 58,
                               51, 38, 22, 8], dtype=float)
NORMATIVE_ANKLE_DEG = np.array([0, -4, -2, 1, 3, 5, 7, 8, 9, 10, 8, 2, -8, -17, -12, -5,
                                0, 1, 1, 0], dtype=float)


def fourier_fit(values: np.ndarray, harmonics: int = HARMONICS) -> np.ndarray:
    """Least-squares coefficients [a0, a1, b1, a2, b2, ...] of a periodic series."""
    phase = 2 * np.pi * PERCENT / 100
    columns = [np.ones_like(phase)]
    for n in range(1, harmonics + 1):
        columns += [np.cos(n * phase), np.sin(n * phase)]
    coefficients, *_ = np.linalg.lstsq(np.stack(columns, axis=1), values, rcond=None)
    return np.asarray(coefficients)


HIP_FIT = fourier_fit(NORMATIVE_HIP_DEG)
KNEE_FIT = fourier_fit(NORMATIVE_KNEE_DEG)
ANKLE_FIT = fourier_fit(NORMATIVE_ANKLE_DEG)


def fourier(coefficients: np.ndarray, cycle_phase: float) -> float:
    """The series [a0, a1, b1, ...] at ``cycle_phase`` (0..1); with its derivatives with
    respect to the phase: :func:`fourier_derivatives` (C: plant/_gait.c)."""
    return fourier_derivatives(coefficients, cycle_phase, 0)[0]


def vertical_load(s: float) -> float:
    """Share of the body's weight on a foot at fraction ``s`` of its stance: the double hump
    of the vertical ground reaction (1.1 x at loading and push-off, 0.8 x at mid-stance),
    ramped in and out over the double supports."""
    double = (1 - STANCE_FRACTION) / STANCE_FRACTION / 2  # each double support, of stance
    hump = 1.0 - 0.3 * math.sin(math.pi * min(1.0, max(0.0, (s - double) / (1 - 2 * double))))
    ramp = min(1.0, s / double, (1 - s) / double)
    return 1.1 * ramp * (hump if ramp >= 1.0 else 1.0)


def rollover(s: float) -> tuple[float, float, float]:
    """How the load under a foot splits over heel, metatarsals and toe at fraction ``s`` of
    stance: the centre of pressure rolls from the heel (heel strike) over the metatarsals (flat
    foot) to the toe (toe off). The shares sum to 1."""
    heel = max(0.0, 1 - s / 0.45)
    toe = max(0.0, (s - 0.55) / 0.45)
    meta = max(0.0, 1 - heel - toe)
    total = heel + meta + toe
    return heel / total, meta / total, toe / total


class Strides:
    """Stride after stride of a walk, each lasting ``stride_s`` and with an amplitude of 1,
    both varied by a seeded ``variability`` (a few per cent, as people walk)."""

    def __init__(self, stride_s: float, seed: int, variability: float = 0.02,
                 stream: str = "walk") -> None:
        self.stride_s, self.variability = stride_s, variability
        self._rng = random.Random(f"{stream}:{seed}")
        self.starts: list[float] = [0.0]
        self.scales: list[float] = []
        self._extend(60.0)

    def _extend(self, until_s: float) -> None:
        while self.starts[-1] <= until_s:
            duration = self.stride_s * (1 + self.variability * self._rng.gauss(0, 1))
            self.starts.append(self.starts[-1] + duration)
            self.scales.append(1 + 1.5 * self.variability * self._rng.gauss(0, 1))

    def at(self, t: float) -> tuple[float, float, float]:
        """The phase in the stride at ``t`` (0 = heel strike), the stride's duration and its
        amplitude's scale."""
        if t >= self.starts[-1]:
            self._extend(t + 60.0)
        k = bisect.bisect_right(self.starts, t) - 1
        duration = self.starts[k + 1] - self.starts[k]
        return (t - self.starts[k]) / duration, duration, self.scales[k]


class GaitTable:
    """The three curves (hip, knee, ankle) and their first two phase derivatives, tabulated at
    ``points`` phases and interpolated linearly: a plant asks for them thousands of times per
    simulated second, and six harmonics per curve per call would cost most of its time
    (with 4096 points the error is under 1e-4 deg and
    4e-6 of each derivative's range)."""

    def __init__(self, fits: tuple[np.ndarray, ...] = (HIP_FIT, KNEE_FIT, ANKLE_FIT),
                 points: int = 4096) -> None:
        self.points = points
        rows = [[fourier_derivatives(fit, k / points) for fit in fits]
                for k in range(points + 1)]
        self.rows = [tuple(v for curve in row for v in curve) for row in rows]

    def at(self, phase: float) -> tuple[float, ...]:
        """(hip, hip', hip'', knee, knee', knee'', ankle, ankle', ankle'') at ``phase``."""
        x = (phase % 1.0) * self.points
        k = min(int(x), self.points - 1)
        f = x - k
        a, b = self.rows[k], self.rows[k + 1]
        return tuple(u + f * (v - u) for u, v in zip(a, b, strict=True))


@functools.cache
def normative_table() -> GaitTable:
    """The normative curves' table, built on first use (it takes a quarter of a second)."""
    return GaitTable()
