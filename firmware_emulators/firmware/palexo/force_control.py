"""Force following for one chain, as the master runs it every 4 ms: the SEM force the
information board measured, the rod speed the motor driver measured, the target force, and
out comes the command for the motor driver (a current for the sliding-mode laws, a speed for
the PID, as in the paper's Fig. 17).

The paper's laws are written in position: ``e = x_d - x`` with ``x_d`` where the rod would
leave the SEM at its target force. The SEM measures exactly that error (its deflection from
the target's deflection), so ``e = q* - q`` with ``q = sem_compression(force)``; ``e'`` is
``-q'``, the measured deflection's backward difference, low-passed (the target held: no
derivative kick when it steps at a stance/swing switch). The stance target force enters
Eq. 34 as a known force with ``G``.

Friction compensation is Eq. 36 evaluated at the *reference* speed ``x_d' = x' + e'`` (the
speed the rod must have to keep the SEM at its target), not at the rod's own speed: at a
reversal the rod stands still in static friction and its own speed says nothing about where it
must go, while ``x_d'`` changes sign when the wearer's motion does. Below ``REFERENCE_SPEED_
RESOLUTION`` (one rheostat ADC code per cycle, the smallest ``e'`` the master can see) the
direction is unknown and the compensation fades linearly to zero.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from firmware_emulators.firmware.palexo.control import (
    Nominal,
    Pid,
    SlidingMode,
    SmcGains,
    Stribeck,
    friction_compensation,
)
from firmware_emulators.plant.palexo import params as P
from firmware_emulators.plant.palexo import physics
from firmware_emulators.stribeck import PAPER_FRICTION

CONTROLLERS = ("pid", "smc", "smc-dob")
CYCLE_S = 0.004

# The disturbance bound the SMC without observer must dominate (Eq. 23), in N at the rod: what
# the master's model of Eq. 13 can be wrong by and knows it, slowly varying: its gas spring
# (+-10 % of the 110 N it believes) and the friction model (+-10 % of the ~100 N at the
# following's speeds). With the observer the bound is only the observer's error.
DISTURBANCE_BOUND_N = 0.1 * P.NOMINAL.gas_spring + 0.1 * 100.0
OBSERVER_ERROR_BOUND_N = 2.0
# Eq. 25 (no observer) switches with sgn(s); Eq. 34 (with it) with the boundary layer delta.
HIL_SMC = SmcGains(c=40.0, eta=0.5, k=60.0, d_lower=-DISTURBANCE_BOUND_N,
                   d_upper=DISTURBANCE_BOUND_N, delta=0.0)
HIL_SMC_DOB = SmcGains(c=40.0, eta=0.5, k=60.0, d_lower=-OBSERVER_ERROR_BOUND_N,
                       d_upper=OBSERVER_ERROR_BOUND_N, delta=0.01, k1=4900.0, k2=140.0)
# Fig. 17: a speed command from the SEM's deflection error to the drivers' velocity loop. The
# same error bandwidth as the sliding surface (with a fast velocity loop, e' = -kp e: kp = c),
# the integral critically damped (ki = kp^2 / 4), no derivative.
HIL_PID = (HIL_SMC.c, HIL_SMC.c ** 2 / 4, 0.0)  # kp 1/s, ki 1/s^2, kd (m/s per m/s)
DERIVATIVE_FILTER = 0.5  # first-order smoothing of e' per sample
OBSERVER_DELAY = 1  # periods: a command computed now acts after the next measurement
ADC_CODES = 1 << 12
REFERENCE_SPEED_RESOLUTION = 2 * P.RHEOSTAT_RANGE / ADC_CODES / CYCLE_S  # m/s: 1 code a cycle


@dataclass(frozen=True)
class Command:
    """What the master sends one driver: ``mode`` "current" (A) or "speed" (m/s)."""

    mode: str
    value: float


@dataclass
class ChainForceControl:
    controller: str = "smc-dob"
    compensation: str = "identified"
    friction_model: Stribeck = PAPER_FRICTION  # what the master believes (the identified one)
    nominal_gravity: float = -P.NOMINAL.gas_spring  # G0: the gas spring, as the master knows it
    switching_bound: float | None = None  # a variant: the SMC's d_U = -d_L (N) instead of Eq. 23's
    law: SlidingMode | Pid = field(init=False)
    last_q: float | None = field(default=None, init=False)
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
            gains = HIL_SMC_DOB if observer else HIL_SMC
            if self.switching_bound is not None:
                gains = replace(gains, d_lower=-self.switching_bound,
                                d_upper=self.switching_bound)
            self.law = SlidingMode(nominal, gains, observer, delay=OBSERVER_DELAY)
        self.last_q, self.e_dot = None, 0.0

    def friction(self, reference_speed: float) -> float:
        """The compensation (N) at the rod's reference speed (m/s)."""
        motor = P.rpm(reference_speed)
        floor = P.rpm(REFERENCE_SPEED_RESOLUTION)
        if abs(motor) >= floor:
            units = friction_compensation(self.compensation, self.friction_model, motor)
        else:  # the direction is below what the rheostat resolves: fade out
            edge = floor if motor >= 0 else -floor
            units = friction_compensation(self.compensation, self.friction_model,
                                          edge) * abs(motor) / floor
        return units * P.NEWTON_PER_FRICTION_UNIT

    def error(self, force: float, target: float) -> float:
        """``e`` (m) for this period; updates ``e'`` from the measured deflection alone (the
        target is held between cycles: a step of it, as at each stance/swing switch, is not a
        speed for the rod to follow, nor a kick for the law's derivative)."""
        q = physics.sem_compression(force)
        if self.last_q is not None:
            raw = -(q - self.last_q) / CYCLE_S
            self.e_dot += DERIVATIVE_FILTER * (raw - self.e_dot)
        self.last_q = q
        return physics.sem_compression(target) - q

    def step(self, force: float, speed: float, target: float) -> Command:
        """This period's command from the SEM ``force`` and ``target`` (N) and the rod's
        ``speed`` (m/s)."""
        e = self.error(force, target)
        if isinstance(self.law, Pid):  # Fig. 17: the drivers' velocity loop does the rest
            return Command("speed", self.law.step(CYCLE_S, e, self.e_dot))
        friction = self.friction(speed + self.e_dot)
        u = self.law.step(CYCLE_S, e, self.e_dot, speed, 0.0, friction=friction,
                          feedforward=target)
        return Command("current", u / P.FORCE_PER_AMP)

    def torque_only(self, speed: float, force: float) -> Command:
        """The friction test's torque loop: the compensation alone, at the reference speed the
        hand imposes through the SEM (A)."""
        self.error(force, 0.0)
        return Command("current", self.friction(speed + self.e_dot) / P.FORCE_PER_AMP)
