"""TRANSP's transparent controller (§II.D, Table 2), one joint at a time, without the bus.

Each cycle, per joint: the interaction torque ``tau_HRI = tau_sensor - tau_dyn`` (Eq. 1 for the
phase's pendulum, ``firmware_emulators.plant.transp.exo_model``), a PD zero-torque feedback on it,
and two feed-forward branches: the actuator's (Eq. 5) and the links' dynamics, each scaled:

    tau = -(Kp tau_HRI + Kd dtau_HRI/dt) + k_J J_e theta''  [if |theta''| > theta''_min]
          + k_act tau_f                                     [by the switching rule below]
          + k_dyn tau_dyn

Friction branch: ``tau_f`` of Eq. 7 at the joint's speed if |tau_HRI| > tau_HRImin and
|theta'| > theta'_min; the stiction level ``tau_S`` if |tau_HRI| > tau_HRImin and |theta'| <=
theta'_min, in the direction the wearer pushes (that of -tau_HRI); none otherwise. The paper
writes the thresholds one-sided (theta'' > theta''_min, ...); the bench compares magnitudes,
since a leg moves both ways. tau_HRI is the torque the exoskeleton applies to the wearer: the
feedback's minus sign lowers it, as "zero-torque" asks.

Speeds and accelerations come from the potentiometer by differences over the cycle, first-order
filtered (the paper derives them from it and does not say how; ``SPEED_FILTER_S`` and
``ACCEL_FILTER_S`` are the bench's choice); dtau_HRI/dt likewise.

The torque sensor is low-passed too (``SENSOR_FILTER_S``, first order; the paper low-passes the
interaction torque with an elliptic filter and gives no cutoff). Without it the loop does not
hold: the strain gauges sit at the actuator's output, so within one cycle they see the motor's
own torque, scaled by the link's share of the inertia (M_link / (J_e + M_link), 0.2-0.35 here),
and Table 2's Kp = 5 makes that one-cycle loop's gain above 1 at any control rate: the commands
chatter at the rate's half and saturate (docs/transparent.md has the figures).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from firmware_emulators.plant.transp.exo_model import JOINTS, TABLE1, dynamics_torque, friction

J_E = 0.745  # kg m^2, the paper's Eq. 6 value
N = 160
TORQUE_CONSTANT_NM_PER_A = 0.0369  # EC 45 flat 70 W, 24 V (the data sheet)
CURRENT_LIMIT_A = 8.0
SPEED_FILTER_S = 0.010
ACCEL_FILTER_S = 0.020
HRI_RATE_FILTER_S = 0.010
SENSOR_FILTER_S = 0.010


@dataclass(frozen=True)
class Gains:
    """One joint's row of Table 2."""

    kp: float
    kd: float
    accel_min: float  # rad/s^2
    speed_min: float  # rad/s
    hri_min: float  # N m
    k_j: float
    k_act: float
    k_dyn: float


TABLE2 = {"hip": Gains(2.0, 0.05, 0.3, 0.1, 0.3, 0.1, 0.7, 0.6),
          "knee": Gains(5.0, 0.05, 0.3, 0.1, 0.3, 0.1, 0.9, 0.6),
          "ankle": Gains(1.0, 0.1, 0.3, 0.1, 0.3, 0.1, 0.6, 0.6)}


def actuator_feedforward(joint: str, gains: Gains, speed: float, accel: float,
                         hri: float) -> float:
    """The actuator branch with its switching conditions (module docstring)."""
    out = gains.k_j * J_E * accel if abs(accel) > gains.accel_min else 0.0
    if abs(hri) > gains.hri_min:
        if abs(speed) > gains.speed_min:
            out += gains.k_act * friction(TABLE1[joint], speed)[0]
        else:
            out += gains.k_act * math.copysign(TABLE1[joint][1], -hri)
    return out


def joint_torque(joint: str, gains: Gains, hri: float, hri_rate: float, speed: float,
                 accel: float, tau_dyn: float) -> float:
    return (-(gains.kp * hri + gains.kd * hri_rate)
            + actuator_feedforward(joint, gains, speed, accel, hri) + gains.k_dyn * tau_dyn)


def current_for(torque_nm: float) -> float:
    """The motor current for a joint torque, within the driver's limit."""
    current = torque_nm / (TORQUE_CONSTANT_NM_PER_A * N)
    return max(-CURRENT_LIMIT_A, min(CURRENT_LIMIT_A, current))


class Lowpass:
    """First order; it starts at its first sample."""

    def __init__(self, tau_s: float) -> None:
        self.tau = tau_s
        self.value: float | None = None

    def __call__(self, x: float, dt: float) -> float:
        self.value = x if self.value is None else (
            self.value + dt / (self.tau + dt) * (x - self.value))
        return self.value


class Differentiator:
    """A filtered derivative of a sampled signal."""

    def __init__(self, tau_s: float) -> None:
        self.filter = Lowpass(tau_s)
        self.previous: float | None = None

    def __call__(self, x: float, dt: float) -> float:
        rate = 0.0 if self.previous is None else (x - self.previous) / dt
        self.previous = x
        return self.filter(rate, dt)


def _filtered(filters: list[Lowpass], values: Sequence[float], dt: float) -> list[float]:
    return [f(v, dt) for f, v in zip(filters, values, strict=True)]


@dataclass
class LegOutput:
    hri: list[float]
    tau_dyn: list[float]
    torque: list[float]
    current: list[float]


class LegController:
    """One leg's three joints; ``step`` once per cycle with what the sensors said."""

    def __init__(self, actuator_mass_kg: float, thigh_m: float, shank_m: float,
                 gains: dict[str, Gains] | None = None) -> None:
        self.m, self.thigh, self.shank = actuator_mass_kg, thigh_m, shank_m
        self.gains = gains or TABLE2
        self.speed = [Differentiator(SPEED_FILTER_S) for _ in JOINTS]
        self.accel = [Differentiator(ACCEL_FILTER_S) for _ in JOINTS]
        self.hri_rate = [Differentiator(HRI_RATE_FILTER_S) for _ in JOINTS]
        self.sensor = [Lowpass(SENSOR_FILTER_S) for _ in JOINTS]

    def step(self, dt: float, angles_rad: Sequence[float], sensor_nm: Sequence[float],
             stance: bool) -> LegOutput:
        speed = [d(a, dt) for d, a in zip(self.speed, angles_rad, strict=True)]
        accel = [d(w, dt) for d, w in zip(self.accel, speed, strict=True)]
        tau_dyn = dynamics_torque(self.m, self.thigh, self.shank, stance, angles_rad, speed,
                                  accel)
        sensed = _filtered(self.sensor, sensor_nm, dt)
        hri = [s - d for s, d in zip(sensed, tau_dyn, strict=True)]
        torque = [joint_torque(joint, self.gains[joint], hri[j], self.hri_rate[j](hri[j], dt),
                               speed[j], accel[j], tau_dyn[j])
                  for j, joint in enumerate(JOINTS)]
        return LegOutput(hri, tau_dyn, torque, [current_for(t) for t in torque])
