"""The scenarios users type: name, one line of description, options, and the function that
runs it into a :class:`~bench.verdict.Verdict`."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bench.errors import ConfigError
from bench.scenarios import knee, palexo, transp, transp_friction, transp_step
from bench.scenarios.palexo_identify import duration_s as palexo_identification_s
from bench.scenarios.smc_sim import smc_simulation
from bench.scenarios.transp_identify import duration_s as identification_s
from bench.verdict import Verdict
from firmware_emulators.firmware.palexo.control import FRICTION_MODES
from firmware_emulators.firmware.palexo.force_control import CONTROLLERS
from firmware_emulators.plant.knee.motions import SitToStand
from firmware_emulators.plant.palexo import motions as palexo_motions
from firmware_emulators.plant.transp.motions import StepUp


@dataclass(frozen=True)
class Option:
    name: str
    default: Any
    choices: tuple[Any, ...] | None = None
    kind: type = str
    help: str = ""


@dataclass(frozen=True)
class Shortest:
    """The shortest run a scenario can judge, from what it measures: a run shorter than that
    would judge empty windows (NaN rows), so it is one error before anything starts."""

    seconds: float | Callable[[str, dict[str, Any]], float]  # of the scenario's name, options
    why: str

    def of(self, scenario: str, options: dict[str, Any]) -> float:
        seconds = self.seconds
        return float(seconds(scenario, options) if callable(seconds) else seconds)


@dataclass(frozen=True)
class Scenario:
    name: str
    summary: str
    run: Callable[..., Verdict]
    options: tuple[Option, ...] = ()
    duration_s: float = 6.0
    network: bool = True  # runs the 16-board network (has --clock, --log)
    extra: dict[str, Any] = field(default_factory=dict)
    control_cycle_ms: float | Callable[[dict[str, Any]], float] = 4.0  # what real time is held to
    shortest: Shortest = Shortest(0.0, "")

    def cycle_ms(self, options: dict[str, Any]) -> float:
        cycle = self.control_cycle_ms
        return float(cycle(options) if callable(cycle) else cycle)


SETTLE_S = 1.0  # every network scenario's first second settles (the loops take up the wearer)


def after_settling(cycle_s: float, what: str) -> Shortest:
    return Shortest(SETTLE_S + cycle_s, f"the first second settles, then one whole {what} "
                                        f"({cycle_s:.2f} s) is measured")


KNEE_WALK = Shortest(lambda name, o: knee.shortest_s(name, o.get("cadence", 90.0)),
                     f"at the cadence: {knee.SHORTEST_WHY}")
TRANSP_WALK = Shortest(lambda name, o: transp.shortest_s(name, o.get("speed", 0.5)),
                       f"{transp.STRIDES_NEEDED:g} strides at the speed: {transp.SHORTEST_WHY}")


GUI_LOG = Option("gui_log", None, None, Path,
                 "write the GUI link's telemetry as the host received it here (CSV)")
SCENARIOS = {s.name: s for s in (
    Scenario("palexo-swing", "swing following at ~0.3 m/s: SEM interaction force per law",
             palexo.swing, (Option("controller", "smc-dob", CONTROLLERS, str,
                                   "the master's force law (the paper compares the three)"),),
             shortest=after_settling(1 / palexo_motions.SWING_HZ, "swing")),
    Scenario("palexo-friction", "friction compensation at 0.2 m/s: peak SEM force",
             palexo.friction,
             (Option("compensation", "identified", FRICTION_MODES, str,
                     "the friction feed-forward: none, a constant level, or Eq. 42"),),
             shortest=after_settling(2 * math.pi * palexo_motions.FRICTION_AMPLITUDE
                                     / palexo_motions.FRICTION_PEAK_SPEED, "reciprocation")),
    Scenario("palexo-identify", "Eq. 36 identified through the emulated cylinder: 50 speeds",
             palexo.identify, (Option("write_parameters", None, None, Path,
                                      "write the fitted parameters here (JSON: the master's "
                                      "friction model is bench/scenarios/"
                                      "palexo_identified.json)"),),
             palexo_identification_s(),
             shortest=Shortest(palexo_identification_s(), "every one of the 50 speeds")),
    Scenario("palexo-squat", "squats at 0.5 Hz with a load: what the wearer bears",
             palexo.squat, (Option("load", 0.0, (0.0, 25.0, 45.0, 66.0), float,
                                   "the load carried, kg"),),
             shortest=after_settling(1 / palexo_motions.SQUAT_HZ, "squat")),
    Scenario("palexo-walk", "walking at 2 km/h with a load: foot pressure and switching jolt",
             palexo.walk, (Option("load", 0.0, (0.0, 25.0, 45.0), float,
                                  "the load carried, kg"),), 7.4,
             shortest=after_settling(palexo_motions.GAIT_S, "gait cycle")),
    Scenario("knee-walk", "KNEE walking: gait phase, fuzzy profile, EHA tracking, GUI link",
             knee.walk, (Option("cadence", 90.0, None, float, "steps per minute"),
                         Option("threshold", 0.3, None, float,
                                "the summed plantar voltage's threshold, V (paper: 0.1, 0.3)"),
                         Option("polarity", "above", ("above", "below"), str,
                                "which side of the threshold is stance"),
                         GUI_LOG), 10.0, control_cycle_ms=1.0, shortest=KNEE_WALK),
    Scenario("knee-sit-to-stand", "KNEE sit-to-stand: steadier than walking",
             knee.sit_to_stand, (GUI_LOG,), 14.0, control_cycle_ms=1.0,
             shortest=after_settling(SitToStand.CYCLE_S, "sit-down and stand-up")),
    Scenario("knee-threshold", "KNEE: the paper's two thresholds, and a wrong polarity caught",
             knee.threshold, (), 8.0, False, control_cycle_ms=1.0, shortest=KNEE_WALK),
    Scenario("knee-gui-fault", "KNEE: garbage on the GUI link; resync counted, control unaffected",
             knee.gui_fault, (Option("at", 3.0, None, float, "bus time of the burst, s"),
                              GUI_LOG), 6.0, control_cycle_ms=1.0, shortest=KNEE_WALK),
    Scenario("transp-walk", "TRANSP walking, exo-off or transparent: the interaction torque",
             transp.walk, (Option("mode", "transparent", ("exo-off", "transparent", "no-exo"),
                                  str, "the motors unpowered, the transparent controller, or "
                                       "the wearer without the device"),
                           Option("speed", 0.5, None, float,
                                  "walking speed, m/s (0.5: the paper's 50 steps/min)"),
                           Option("subject", 0, None, int,
                                  "0: the paper's mean subject; 1..: drawn from its spread"),
                           Option("rate", 500, None, int,
                                  "the nodes' sampling and the host's loop, Hz")), 8.0,
             control_cycle_ms=lambda options: 1000.0 / options["rate"], shortest=TRANSP_WALK),
    Scenario("transp-compare", "TRANSP: both modes over five subjects, with the paper's tests",
             transp.compare, (Option("speed", 0.5, None, float, "walking speed, m/s"),), 8.0,
             control_cycle_ms=2.0, shortest=TRANSP_WALK),
    Scenario("transp-step", "TRANSP step up/down: 90 / 90 / 20 deg in 1.5 s, transparent",
             transp_step.step, (), 4.0, control_cycle_ms=2.0,
             shortest=Shortest(StepUp.CYCLE_S, "one lift and lowering, with the rests")),
    Scenario("transp-friction", "TRANSP: Table 1 identified through the emulated joints",
             transp_friction.friction, (), identification_s(), control_cycle_ms=2.0,
             shortest=Shortest(identification_s(), "its schedule of speeds")),
    Scenario("palexo-smc-sim", "Fig. 11/12: SMC with and without the disturbance observer",
             smc_simulation, (Option("observer", "on", ("on", "off"), str,
                                     "with or without the disturbance observer"),), 10.0, False,
             shortest=Shortest(2 * math.pi, "the steady second half holds half a period of "
                                            "x_d = sin t")),
)}


def scenario(name: str) -> Scenario:
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ConfigError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}") from None
