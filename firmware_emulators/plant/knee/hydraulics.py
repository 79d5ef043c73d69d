"""The knee's electro-hydraulic actuator and the wearer's leg on it, one rod.

The pump motor follows its speed command with a first-order lag and the EHA's limit; the
bidirectional pump's flow (displacement x speed) less the internal leakage (proportional to
the load pressure) moves the piston, its speed lagging the flow by the oil's compliance. The
load is the wearer's leg, strapped to the frame: a spring and damper between the rod and the
stroke the wearer's own knee angle asks for, plus the rod seals' Coulomb and viscous
friction. The pressure is what holds that load on the piston. The rod stops at both ends.

SI units inside (m, m/s, Pa); the motor in rpm.
"""

from __future__ import annotations

import math

from firmware_emulators.plant.knee import params as P

SUBSTEPS = 4  # per 1 ms plant step: the oil's 4 ms lag is stiff at 1 ms


class Eha:
    def __init__(self, stroke_m: float) -> None:
        self.x = stroke_m  # rod stroke
        self.v = 0.0
        self.rpm = 0.0
        self.pressure_pa = 0.0

    def advance(self, dt: float, speed_cmd_rpm: float, wearer_m: float,
                wearer_v: float) -> None:
        h = dt / SUBSTEPS
        limit = P.MOTOR_SPEED_LIMIT_RPM
        command = max(-limit, min(limit, speed_cmd_rpm))
        top = P.STROKE_MM / 1000
        for _ in range(SUBSTEPS):
            self.rpm += (command - self.rpm) * (h / P.MOTOR_TIME_CONSTANT_S)
            strap = (P.STRAP_STIFFNESS_N_PER_M * (wearer_m - self.x)
                     + P.STRAP_DAMPING_N_S_PER_M * (wearer_v - self.v))
            friction = -(P.ROD_COULOMB_N * math.tanh(self.v / 0.002)
                         + P.ROD_VISCOUS_N_S_PER_M * self.v)
            self.pressure_pa = -(strap + friction) / P.PISTON_AREA_M2
            flow = P.PUMP_DISPLACEMENT_M3 * self.rpm / 60 - P.LEAKAGE_M3_PER_S_PA * self.pressure_pa
            self.v += (flow / P.PISTON_AREA_M2 - self.v) * (h / P.HYDRAULIC_TIME_CONSTANT_S)
            self.x += self.v * h
            if self.x <= 0.0 or self.x >= top:
                self.x = min(top, max(0.0, self.x))
                self.v = 0.0

    @property
    def pressure_bar(self) -> float:
        return self.pressure_pa / 1e5
