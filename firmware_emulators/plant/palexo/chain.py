"""One chain of a PALExo leg: the electric cylinder (Eq. 13 with the Eq. 36 friction), the
parallel gas spring and the three-stage series elastic module (SEM) in series with it.

Coordinates along the chain: ``x`` is the cylinder's extension, ``space`` the extension at
which the SEM would be relaxed (set by the wearer's leg or the ground and the upper body, a
kinematic input). The SEM's compression is ``q = x - space``; a compressed SEM pushes the rod
back and the far end away. Integration is semi-implicit Euler at ``SUBSTEP`` with Karnopp's
stiction (the rod stays stuck while the net force is below the breakaway friction), so the
discontinuity of Eq. 36 at zero speed does not chatter.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from firmware_emulators.plant.palexo import params as P

SUBSTEP = 0.000_25  # s
STICK_SPEED = 1e-4  # m/s


@dataclass
class Chain:
    name: str
    x: float = 0.1
    v: float = 0.0
    current: float = 0.0  # A, after the driver's current loop
    gas_spring: bool = True
    gravity: float = 0.0  # N along the chain on the rod (its own weight, inclined)
    # The far end is held through a compliance (a hand, a strapped foot, a harness): stiffness
    # N/m and damping N s/m between the SEM's end and the driving motion; 0 damping = rigid.
    far_stiffness: float = 0.0
    far_damping: float = 0.0
    z: float | None = None  # the SEM's far end (extension coordinates)

    def friction(self, speed: float) -> float:
        return (P.TRUE_FRICTION(P.rpm(speed)) * P.NEWTON_PER_FRICTION_UNIT
                * P.friction_ripple(self.x))

    def breakaway(self, direction: float) -> float:
        f = P.TRUE_FRICTION
        level = f.fs_pos if direction > 0 else f.fs_neg
        return level * P.NEWTON_PER_FRICTION_UNIT * P.friction_ripple(self.x)

    def gas_force(self) -> float:
        if not self.gas_spring:
            return 0.0
        return P.GAS_SPRING_FORCE - P.GAS_SPRING_SLOPE * (self.x - 0.1)

    def far_end(self, space: float) -> float:
        return space if self.z is None or not self.far_damping else self.z

    def sem_force(self, space: float) -> float:
        return P.sem_force(self.x - self.far_end(space))

    def _move_far_end(self, h: float, space: float, space_rate: float) -> float:
        """The massless far end: SEM force = k (z - space) + b (z' - space')."""
        if not self.far_damping:
            return space
        z = space if self.z is None else self.z
        rate = space_rate + (P.sem_force(self.x - z) - self.far_stiffness * (z - space)) / (
            self.far_damping)
        self.z = z + rate * h
        return self.z

    def advance(self, h: float, current_cmd: float, spaces: Sequence[float]) -> None:
        """Integrate ``len(spaces) - 1`` substeps of ``h`` seconds with the commanded current;
        ``spaces`` is the far end's relaxed extension at the start and at each substep's end."""
        cmd = max(-P.CURRENT_LIMIT, min(P.CURRENT_LIMIT, current_cmd))
        lag = math.exp(-h / P.CURRENT_TIME_CONSTANT)
        for i in range(1, len(spaces)):
            self.current = cmd + (self.current - cmd) * lag
            space = spaces[i]
            far = self._move_far_end(h, space, (space - spaces[i - 1]) / h)
            drive = (P.FORCE_PER_AMP * self.current + self.gas_force() - self.gravity
                     - P.sem_force(self.x - far) - P.ROD_DAMPING * self.v)
            if abs(self.v) < STICK_SPEED and abs(drive) <= self.breakaway(drive):
                self.v = 0.0
            else:
                if abs(self.v) >= STICK_SPEED:
                    direction, friction = self.v, abs(self.friction(self.v))
                else:  # breaking away
                    direction, friction = drive, self.breakaway(drive)
                accel = (drive - math.copysign(friction, direction)) / P.ROD_MASS
                new_v = self.v + accel * h
                if self.v and new_v * self.v < 0:  # friction cannot reverse the motion
                    new_v = 0.0
                self.v = new_v
            self.x += self.v * h
            low, high = P.STROKE
            if not low <= self.x <= high:  # the end stops
                self.x = min(max(self.x, low), high)
                self.v = 0.0
