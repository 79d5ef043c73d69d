"""The SMC simulation of PALEXO Fig. 11/12, through the firmware's own control law
(:class:`~firmware_emulators.firmware.palexo.control.SlidingMode`): ``x_d = sin t``, the
paper's true and nominal cylinder parameters and disturbance ``d(t) = 0.1 cos(5t + pi/2) +
0.02``. The law runs at 1 kHz (zero-order hold), the plant is integrated at 0.1 ms.

The paper gives eta, k and the disturbance bounds but not c or the boundary layer; the bench
uses ``c = 12`` and ``delta = 0.007`` for both runs (docs/palexo.md). The run starts on the
reference (``x = 0``, ``x' = 1``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from firmware_emulators.firmware.palexo.control import Nominal, SlidingMode, SmcGains

TRUE = (1.5, 0.1, 5.0, 15.0)  # M, B, f, G
NOMINAL = Nominal(1.4, 0.15, 3.0, 14.0)
C, DELTA = 12.0, 0.007
WITHOUT = SmcGains(c=C, eta=2.2, k=10.0, d_lower=-0.12, d_upper=0.12, delta=DELTA)
WITH = SmcGains(c=C, eta=2.2, k=10.0, d_lower=-0.05, d_upper=0.05, delta=DELTA, k1=1000.0,
                k2=200.0)


@dataclass
class SmcResult:
    t: np.ndarray
    error_mm: np.ndarray
    d_estimate: np.ndarray
    disturbance: np.ndarray


def disturbance(t: float) -> float:
    return 0.1 * math.cos(5 * t + math.pi / 2) + 0.02


def simulate(observer: bool, duration_s: float = 10.0, control_dt: float = 1e-3,
             plant_dt: float = 1e-4) -> SmcResult:
    law = SlidingMode(NOMINAL, WITH if observer else WITHOUT, observer)
    mass, damping, friction, gravity = TRUE
    x, v = 0.0, 1.0
    sub = round(control_dt / plant_dt)
    n = round(duration_s / control_dt)
    out = np.zeros((4, n))
    for i in range(n):
        t = i * control_dt
        e, e_dot = math.sin(t) - x, math.cos(t) - v
        u = law.step(control_dt, e, e_dot, v, -math.sin(t))
        out[:, i] = (t, e * 1000, law.d_estimate, disturbance(t))
        for j in range(sub):
            tj = t + j * plant_dt
            a = (u - damping * v - friction - gravity - disturbance(tj)) / mass
            v += a * plant_dt
            x += v * plant_dt
    return SmcResult(*out)
