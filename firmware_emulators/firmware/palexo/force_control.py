"""Force following for one chain, as the master runs it every 4 ms: the SEM force the
information board measured, the rod speed the motor driver measured, the target force, and
out comes the current command for the motor driver.

The paper's laws are written in position: ``e = x_d - x`` with ``x_d`` where the rod would
leave the SEM at its target force. The SEM measures exactly that error (its deflection from
the target's deflection), so ``e = q* - q`` with ``q = sem_compression(force)``; ``e'`` is
its backward difference, low-passed. The stance target force enters Eq. 34 as a known force
with ``G``; friction compensation replaces the nominal constant ``f``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from firmware_emulators.firmware.palexo.control import (
    Nominal,
    Pid,
    SlidingMode,
    SmcGains,
    Stribeck,
    friction_compensation,
)
from firmware_emulators.plant.palexo import params as P
from firmware_emulators.stribeck import PAPER_FRICTION

CONTROLLERS = ("pid", "smc", "smc-dob")

# Gains for the bench's cylinder at 250 Hz (the paper gives the law and, for its simulation,
# eta and k; these are tuned for this plant: docs/palexo.md).
HIL_SMC = SmcGains(c=40.0, eta=0.5, k=60.0, d_lower=-2.0, d_upper=2.0, delta=0.01)
HIL_SMC_DOB = SmcGains(c=40.0, eta=0.5, k=60.0, d_lower=-0.5, d_upper=0.5, delta=0.01,
                       k1=4900.0, k2=140.0)
HIL_PID = (3360.0, 2000.0, 140.0)  # kp N/m, ki N/(m s), kd N s/m: the SMC's linear part
DERIVATIVE_FILTER = 0.5  # first-order smoothing of e' per sample
BLEND_RPM = 120.0  # below this motor speed, standstill rules for the compensation
OBSERVER_DELAY = 1  # periods: a command computed now acts after the next measurement
FORCE_KNEE = 20.0  # N


@dataclass
class ChainForceControl:
    controller: str = "smc-dob"
    compensation: str = "identified"
    friction_model: Stribeck = PAPER_FRICTION
    nominal_gravity: float = -P.NOMINAL.gas_spring  # G0: the gas spring, as the master knows it
    law: SlidingMode | Pid = field(init=False)
    last_e: float | None = field(default=None, init=False)
    e_dot: float = field(default=0.0, init=False)

    def __post_init__(self) -> None:
        self.select(self.controller, self.compensation)

    def select(self, controller: str, compensation: str) -> None:
        self.controller, self.compensation = controller, compensation
        nominal = Nominal(P.NOMINAL.rod_mass, P.NOMINAL.rod_damping, 0.0, self.nominal_gravity)
        if controller == "pid":
            self.law = Pid(*HIL_PID)
        else:
            observer = controller == "smc-dob"
            self.law = SlidingMode(nominal, HIL_SMC_DOB if observer else HIL_SMC, observer,
                                   delay=OBSERVER_DELAY)
        self.last_e, self.e_dot = None, 0.0

    def friction(self, speed: float, force: float, target: float = 0.0) -> float:
        """The compensation (N). Eq. 36 is discontinuous at standstill: below ``BLEND_RPM`` the
        branch is chosen by the direction the SEM's force error pulls the rod (``force`` and
        ``target`` in N, positive compressed), scaled up to the breakaway level over
        ``FORCE_KNEE``."""
        motor = P.rpm(speed)
        if abs(motor) >= BLEND_RPM:
            units = friction_compensation(self.compensation, self.friction_model, motor)
        else:
            intent = max(-1.0, min(1.0, (target - force) / FORCE_KNEE))
            level = friction_compensation(self.compensation, self.friction_model,
                                          math.copysign(BLEND_RPM, intent or 1.0))
            units = abs(level) * intent
        return units * P.NEWTON_PER_FRICTION_UNIT

    def step(self, dt: float, force: float, speed: float, target: float) -> float:
        """The current command (A) for this period."""
        e = P.sem_compression(target) - P.sem_compression(force)
        if self.last_e is not None:
            raw = (e - self.last_e) / dt
            self.e_dot += DERIVATIVE_FILTER * (raw - self.e_dot)
        self.last_e = e
        friction = self.friction(speed, force, target)
        if isinstance(self.law, Pid):
            u = (self.law.step(dt, e, self.e_dot) + friction + self.nominal_gravity
                 + P.NOMINAL.rod_damping * speed + target)
        else:
            u = self.law.step(dt, e, self.e_dot, speed, 0.0, friction=friction,
                              feedforward=target)
        return u / P.FORCE_PER_AMP

    def torque_only(self, speed: float, force: float) -> float:
        """The friction test's torque loop: the compensation alone (A)."""
        return self.friction(speed, force) / P.FORCE_PER_AMP
