"""The PALExo force-following laws: one implementation for the master firmware and for the
Fig. 11/12 simulation, so that what the simulation shows is what the firmware runs.

- the asymmetric friction model of Eq. 36 with the paper's identified values (Eq. 42) is
  :mod:`firmware_emulators.stribeck`'s (the plant's true friction uses it too);
- :class:`SlidingMode` is the law of Eq. 25 (``observer=False``) and of Eq. 34 with the
  disturbance observer of Eqs. 26-27 (``observer=True``); ``sgn(s)`` is replaced by
  ``s / (|s| + delta)`` when ``delta > 0`` (the boundary layer of Eq. 34). The disturbance
  term is ``d_c = d2 + d1 sgn(s)``, not the paper's ``d2 - d1 sgn(s)`` (Eq. 24): the plant of
  Eq. 13 gives ``s' = -eta sgn(s) - k s + (d - d_c) / M``, and Eq. 20 slips the sign of the
  last term; with it corrected, ``s (d - d_c) <= 0`` for every ``d_L <= d <= d_U`` only with
  ``+ d1 sgn(s)`` (docs/palexo.md has the derivation).
- :class:`Pid` is the comparison law of Fig. 17, a speed command from the position error; the
  motor drivers' velocity loop that follows it is theirs (C firmware: palexo/c/motor_driver.c).

All of them are discrete: ``step`` is called once per control period ``dt`` with what the
firmware measured, and holds its state between calls (forward Euler for the observer, as a
fixed-rate DSP loop integrates it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from firmware_emulators.stribeck import Stribeck

FRICTION_MODES = ("none", "constant", "identified")


def friction_compensation(mode: str, model: Stribeck, speed: float) -> float:
    """The feed-forward friction torque for ``mode`` at ``speed`` (same units as ``model``)."""
    if mode == "none" or speed == 0:
        return 0.0
    if mode == "constant":
        return math.copysign(model.static_level, speed)
    return model(speed)


@dataclass(frozen=True)
class Nominal:
    """The controller's model of Eq. 13: ``u = M x'' + B x' + f + G + d``."""

    mass: float
    damping: float
    friction: float
    gravity: float


@dataclass(frozen=True)
class SmcGains:
    c: float
    eta: float
    k: float
    d_lower: float
    d_upper: float
    delta: float = 0.0  # boundary layer; 0 = the sign function of Eq. 25
    k1: float = 0.0  # observer gains (Eqs. 26-27)
    k2: float = 0.0


@dataclass
class SlidingMode:
    """Eq. 25 / Eq. 34. ``e = x_d - x``; ``step`` returns ``u`` for this period."""

    nominal: Nominal
    gains: SmcGains
    observer: bool
    d_estimate: float = 0.0  # d_e
    phi: float = 0.0  # the observer's estimate of e'
    last_s: float = field(default=0.0, init=False)
    # The observer integrates with the command that acted over the period just measured:
    # ``delay`` control periods old (0 in the paper's continuous simulation; a networked loop
    # whose command lands after the measurement has at least 1).
    delay: int = 0
    _sent: list[float] = field(default_factory=list, init=False)

    def switching(self, s: float) -> float:
        delta = self.gains.delta
        if delta > 0:
            return s / (abs(s) + delta)
        return math.copysign(1.0, s) if s else 0.0

    def step(self, dt: float, e: float, e_dot: float, x_dot: float, xd_ddot: float,
             friction: float | None = None, feedforward: float = 0.0) -> float:
        """``friction`` replaces the nominal constant ``f`` (a compensation term);
        ``feedforward`` is a known force added to ``G`` (a stance target force)."""
        g, m = self.gains, self.nominal
        s = e_dot + g.c * e
        self.last_s = s
        sat = self.switching(s)
        d1 = (g.d_upper - g.d_lower) / 2
        d2 = (g.d_upper + g.d_lower) / 2
        f = m.friction if friction is None else friction
        known = m.damping * x_dot + f + m.gravity + feedforward
        u = (m.mass * (g.c * e_dot + xd_ddot + g.eta * sat + g.k * s) + known
             + d2 + d1 * sat)
        if self.observer:
            u += self.d_estimate
            self._sent.append(u)
            acted = self._sent.pop(0) if len(self._sent) > self.delay else 0.0
            phi_error = e_dot - self.phi
            self.d_estimate += dt * g.k1 / m.mass * phi_error
            self.phi += dt / m.mass * (self.d_estimate + g.k2 * phi_error - acted + known
                                       + m.mass * xd_ddot)
        return u


@dataclass
class Pid:
    """Position loop on the SEM deflection (Fig. 17): a speed command (m/s) from the error, its
    integral and its derivative."""

    kp: float
    ki: float
    kd: float
    integral: float = 0.0

    def step(self, dt: float, e: float, e_dot: float) -> float:
        self.integral += e * dt
        return self.kp * e + self.ki * self.integral + self.kd * e_dot
