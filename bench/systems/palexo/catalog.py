"""PALExo's scenarios and its default fault campaign, as the registry lists them."""

from __future__ import annotations

import math
from pathlib import Path

from bench.faults.matrix import cells
from bench.scenarios.scenario import Option, Scenario, Shortest, after_settling
from bench.systems.palexo import scenarios as palexo
from bench.systems.palexo.identify import duration_s as identification_s
from bench.systems.palexo.smc_sim import SIMULATED_S, smc_simulation
from firmware_emulators.firmware.palexo.control import FRICTION_MODES
from firmware_emulators.firmware.palexo.force_control import CONTROLLERS
from firmware_emulators.plant.palexo import motions

SCENARIOS = (
    Scenario("palexo-swing", "swing following at ~0.3 m/s: SEM interaction force per law",
             palexo.swing, (Option("controller", "smc-dob", CONTROLLERS, str,
                                   "the master's force law (the paper compares the three)"),
                            Option("compensation", "identified", FRICTION_MODES, str,
                                   "the friction feed-forward (none: the law's own jitter)")),
             shortest=after_settling(1 / motions.SWING_HZ, "swing")),
    Scenario("palexo-friction", "friction compensation at 0.2 m/s: peak SEM force",
             palexo.friction,
             (Option("compensation", "identified", FRICTION_MODES, str,
                     "the friction feed-forward: none, a constant level, or Eq. 42"),),
             shortest=after_settling(2 * math.pi * motions.FRICTION_AMPLITUDE
                                     / motions.FRICTION_PEAK_SPEED, "reciprocation")),
    Scenario("palexo-identify", "Eq. 36 identified through the emulated cylinder: 50 speeds",
             palexo.identify, (Option("write_parameters", None, None, Path,
                                      "write the fitted parameters here (JSON: the master's "
                                      "friction model is bench/systems/palexo/"
                                      "identified.json)"),),
             identification_s(),
             shortest=Shortest(identification_s(), "every one of the 50 speeds")),
    Scenario("palexo-squat", "squats at 0.5 Hz with a load: what the wearer bears",
             palexo.squat, (Option("load", 0.0, (0.0, 25.0, 45.0, 66.0), float,
                                   "the load carried, kg"),),
             shortest=after_settling(1 / motions.SQUAT_HZ, "squat")),
    Scenario("palexo-walk", "walking at 2 km/h with a load: foot pressure and switching jolt",
             palexo.walk, (Option("load", 0.0, (0.0, 25.0, 45.0), float,
                                  "the load carried, kg"),), palexo.WALK_S,
             shortest=after_settling(motions.GAIT_S, "gait cycle")),
    Scenario("palexo-smc-sim", "Fig. 11/12: SMC with and without the disturbance observer",
             smc_simulation, (Option("observer", "on", ("on", "off"), str,
                                     "with or without the disturbance observer"),),
             SIMULATED_S, False,
             shortest=Shortest(2 * math.pi, "the steady second half holds half a period of "
                                            "x_d = sin t")),
)

FAULT_MATRIX = cells("palexo-squat", 3.2, [
    "crash:AngleL3@2", "crash:Master@2", "hang:MotorL1@2+0.3", "silent:InfoL@2+0.5",
    "babble:palexo.right@2+0.2", "bus-off:InfoL@2", "error-frames:palexo.left@1.5,rate=50",
    "delay:AngleL3@2,us=300", "bad-crc:AngleL1@2+0.3", "bad-counter:MotorR2@2+0.3",
    "stale:InfoR@2+0.5", "encoder:AngleL3@2+0.3,mode=parity",
    "adc:InfoL@2+0.5,channel=0,mode=short"])
