"""What the TRANSP wearer does: walk (the normative gait, both legs half a stride apart,
seeded stride-to-stride variation) or the step up/down test (the left leg lifted to about
90 / 90 / 20 deg of hip flexion, knee flexion and ankle dorsiflexion in 1.5 s and lowered
again, the right leg standing). Each gives per leg the reference angles with their speeds and
accelerations (rad, rad/s, rad/s^2), whether the foot is on the ground, the insole's heel and
toe loads, and a phase (the stride's for walking; the test's for the step). A third, ``stand``,
has no wearer: the exoskeleton alone on its test stand, for the friction identification.
"""

from __future__ import annotations

import math

from firmware_emulators.plant.gait import Strides, rollover, vertical_load
from firmware_emulators.plant.transp import params as P
from firmware_emulators.plant.transp.kinematics import free_stride_m
from firmware_emulators.plant.transp.leg import Vector, reference

Reference = tuple[Vector, Vector, Vector]
STILL: Reference = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


class Walk:
    """At ``cadence`` steps per minute; the stance lasts as long as the wearer's intended speed
    (its free stride at that cadence) says (params: Kirtley et al. 1985)."""

    worn = True

    def __init__(self, cadence: float, seed: int, subject: P.Subject, stream: str = "") -> None:
        self.strides = Strides(120.0 / cadence, seed, stream=f"transp-walk{stream}")
        self.t = -1.0
        self._phases = (0.0, 0.5)
        self._stride_s = self.strides.stride_s
        speed = free_stride_m(subject) * cadence / 120.0
        self.stance = (P.STANCE_PCT_AT_REST - P.STANCE_PCT_PER_M_S * speed) / 100

    def at(self, t: float) -> None:
        """Move to bus time ``t`` (s); the other methods answer for it."""
        if t != self.t:
            phase, self._stride_s, _ = self.strides.at(t)
            self.t, self._phases = t, (phase, (phase + 0.5) % 1.0)

    def phase(self, leg: int) -> float:
        return self._phases[leg]

    def reference(self, leg: int) -> Reference:
        return reference(self._phases[leg], self._stride_s, stance=self.stance)

    def on_ground(self, leg: int) -> bool:
        return self._phases[leg] < self.stance

    def insole_kgf(self, leg: int, mass_kg: float) -> tuple[float, float]:
        """Heel and toe FSR: the foot's share of the weight in stance, under the heel and
        under the forefoot; nothing in swing."""
        phase = self._phases[leg]
        if phase >= self.stance:
            return 0.0, 0.0
        s = phase / self.stance
        load = mass_kg * vertical_load(s)
        heel, meta, toe = rollover(s)
        return load * heel, load * (meta + toe)


class StepUp:
    """Stand 0.5 s, lift the left leg in 1.5 s, lower it in 1.5 s, stand 0.5 s: a 4 s test,
    repeated; each move a cosine (smooth speed, finite acceleration)."""

    REST_S, MOVE_S = 0.5, 1.5
    CYCLE_S = 2 * (REST_S + MOVE_S)
    worn = True
    AMPLITUDE = tuple(math.radians(a) for a in (90.0, 90.0, 20.0))  # hip, knee, ankle

    def __init__(self) -> None:
        self.t = 0.0

    def at(self, t: float) -> None:
        self.t = t

    def phase(self, leg: int) -> float:
        return (self.t % self.CYCLE_S) / self.CYCLE_S

    def _lift(self) -> tuple[float, float, float]:
        """How far up (0..1), and its first and second time derivatives."""
        u = self.t % self.CYCLE_S - self.REST_S
        if u <= 0 or u >= 2 * self.MOVE_S:
            return 0.0, 0.0, 0.0
        w = math.pi / self.MOVE_S
        sign = 1.0 if u < self.MOVE_S else -1.0
        x = u if u < self.MOVE_S else u - self.MOVE_S
        if sign > 0:
            return 0.5 - 0.5 * math.cos(w * x), 0.5 * w * math.sin(w * x), 0.5 * w * w * math.cos(
                w * x)
        return 0.5 + 0.5 * math.cos(w * x), -0.5 * w * math.sin(w * x), -0.5 * w * w * math.cos(
            w * x)

    def reference(self, leg: int) -> Reference:
        if leg == 1:
            return STILL
        up, rate, accel = self._lift()
        q, w, a = (tuple(amp * v for amp in self.AMPLITUDE) for v in (up, rate, accel))
        return q, w, a  # type: ignore[return-value]

    def on_ground(self, leg: int) -> bool:
        return leg == 1 or self._lift()[0] == 0.0

    def insole_kgf(self, leg: int, mass_kg: float) -> tuple[float, float]:
        """Standing on both feet: half the weight each, 60 % under the heel; the left leg up:
        all of it on the right."""
        if not self.on_ground(leg):
            return 0.0, 0.0
        share = 0.5 if self.on_ground(0) else 1.0
        return 0.6 * share * mass_kg, 0.4 * share * mass_kg


class TestStand:
    """No wearer: the exoskeleton hangs on its test stand, its feet off the ground (the
    friction identification drives its joints; nobody moves them)."""

    worn = False

    def at(self, t: float) -> None:
        pass

    def phase(self, leg: int) -> float:
        return 0.0

    def reference(self, leg: int) -> Reference:
        return STILL

    def on_ground(self, leg: int) -> bool:
        return False

    def insole_kgf(self, leg: int, mass_kg: float) -> tuple[float, float]:
        return 0.0, 0.0


MOTIONS = ("walk", "step", "stand")


def motion(name: str, cadence: float, seed: int, subject: P.Subject,
           stream: str = "") -> Walk | StepUp | TestStand:
    if name == "walk":
        return Walk(cadence, seed, subject, stream)
    return StepUp() if name == "step" else TestStand()
