"""The master's friction identification run (PALEXO §III.D): the rig's cylinder (the left
front one, its SEM end free) in speed mode at 50 constant motor speeds between -3000 and
3000 r/min, each held for a segment while the driver's velocity loop keeps it there. The paper
averaged the motor torque over each constant-speed stroke; the host does that from the
bus log (``bench/systems/palexo/identify.py``): this module only commands the speeds.

The speeds are the paper's range in 50 equal steps, +-120 .. +-3000 r/min; each magnitude is
run forward and then back for the same time, so the rod ends where it began and never reaches
an end stop (3000 r/min for 0.3 s is 150 mm of the 200 mm stroke).
"""

from __future__ import annotations

from dataclasses import dataclass

from firmware_emulators.firmware.palexo.force_control import Command
from firmware_emulators.plant.palexo import params as P

STEP_RPM = 120.0
SPEEDS_RPM = tuple(sign * STEP_RPM * k for k in range(1, 26) for sign in (1.0, -1.0))
START_CYCLES = 125  # 0.5 s: the host's first command, the rod at rest
SEGMENT_CYCLES = 75  # 0.3 s per speed


@dataclass(frozen=True)
class SpeedSchedule:
    speeds_rpm: tuple[float, ...] = SPEEDS_RPM
    start_cycles: int = START_CYCLES
    segment_cycles: int = SEGMENT_CYCLES

    def speed_rpm(self, cycle: int) -> float | None:
        """The motor speed commanded in control cycle ``cycle`` (None: at rest)."""
        index = (cycle - self.start_cycles) // self.segment_cycles
        if cycle < self.start_cycles or index >= len(self.speeds_rpm):
            return None
        return self.speeds_rpm[index]

    def command(self, cycle: int) -> Command:
        rpm = self.speed_rpm(cycle)
        if rpm is None:
            return Command("current", 0.0)
        return Command("speed", rpm / 60.0 * P.LEAD_M)

    @property
    def cycles(self) -> int:
        return self.start_cycles + self.segment_cycles * len(self.speeds_rpm)
