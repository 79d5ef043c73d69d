"""Normative adult gait in the sagittal plane, for every plant whose wearer walks.

Hip flexion, knee flexion and ankle dorsiflexion of normative adult gait at natural cadence
(Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed., 2009; read at 5 % steps
of the cycle from heel strike), each fitted with a 6-harmonic Fourier series so the curves are
smooth and periodic and have exact derivatives: a wearer that tracks them needs the reference's
speed and acceleration too. Stance is the first 62 % of the cycle.
"""

from __future__ import annotations

import math

import numpy as np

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
    return fourier_derivatives(coefficients, cycle_phase, 0)[0]


def fourier_derivatives(coefficients: np.ndarray, cycle_phase: float,
                        order: int = 2) -> tuple[float, ...]:
    """The series and its first ``order`` derivatives with respect to the cycle phase (0..1)."""
    angle = 2 * math.pi * cycle_phase
    out = [float(coefficients[0])] + [0.0] * order
    for n in range(1, (len(coefficients) - 1) // 2 + 1):
        a, b = coefficients[2 * n - 1], coefficients[2 * n]
        c, s = math.cos(n * angle), math.sin(n * angle)
        w = 2 * math.pi * n
        out[0] += a * c + b * s
        if order >= 1:
            out[1] += w * (-a * s + b * c)
        if order >= 2:
            out[2] += -w * w * (a * c + b * s)
    return tuple(out)
