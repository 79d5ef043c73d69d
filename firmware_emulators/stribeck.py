"""The asymmetric Stribeck friction model of PALEXO Eq. 36 (separate Coulomb, static, viscous
and Stribeck-speed parameters for each direction), with the paper's identified values (Eq. 42).

Below both the firmware (the master's friction compensation) and the plant (the cylinders' true
friction) and the host's identification: each imports it downwards, none from the other.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from firmware_emulators._friction import stribeck

if TYPE_CHECKING:
    import numpy as np


@dataclass(frozen=True)
class Stribeck:
    """Eq. 36: ``[Fc + (Fs - Fc) exp(-(w/Vs)^2)] sgn(w) + alpha w`` per direction."""

    fc_pos: float
    fs_pos: float
    alpha_pos: float
    vs_pos: float
    fc_neg: float
    fs_neg: float
    alpha_neg: float
    vs_neg: float
    # the eight as floats, as the C takes them (computed once, not compared or shown)
    _params: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_params", tuple(float(v) for v in self.as_list()))

    def __call__(self, speed: float) -> float:
        """Eq. 36 at ``speed``; 0 at rest. In C (``stribeck.h``), the one implementation the
        PALExo plant's cylinders use too."""
        return stribeck(self._params, speed)

    def as_list(self) -> list[float]:
        return [self.fc_pos, self.fs_pos, self.alpha_pos, self.vs_pos,
                self.fc_neg, self.fs_neg, self.alpha_neg, self.vs_neg]

    @property
    def static_level(self) -> float:
        """The mean breakaway level ``(Fs+ + Fs-) / 2``: the "constant" compensation."""
        return (self.fs_pos + self.fs_neg) / 2


#: Eq. 42: the GA's result, motor torque units against motor speed in r/min.
PAPER_FRICTION = Stribeck(146.551, 87.302, 0.0253, 451.965, 153.038, 88.462, 0.0210, 455.247)


def perturbed(model: Stribeck, spread: float, seed: int) -> Stribeck:
    """``model`` with each parameter scaled by a factor drawn uniformly from ``1 +- spread``
    (seeded: the same unit every run)."""
    draw = random.Random(seed)
    return Stribeck(*(value * (1 + draw.uniform(-spread, spread)) for value in model.as_list()))


def one_side(params: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """Eq. 35 for one direction over arrays, for the host's fits (PALExo's Eq. 36, TRANSP's
    Eq. 7): ``params`` rows are (Fc, Fs, alpha, Vs). numpy is imported here, not by the
    firmware that imports this module."""
    import numpy as np

    fc, fs, alpha, vs = (params[..., k, None] for k in range(4))
    mag = np.abs(speed)
    return np.sign(speed) * (fc + (fs - fc) * np.exp(-((mag / vs) ** 2))) + alpha * speed
