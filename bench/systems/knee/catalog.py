"""KNEE's scenarios and its default fault campaign, as the registry lists them."""

from __future__ import annotations

from pathlib import Path

from bench.faults.matrix import cells
from bench.scenarios.scenario import Option, Scenario, Shortest, after_settling
from bench.systems.knee import scenarios as knee
from firmware_emulators.plant.knee.motions import SitToStand

WALK = Shortest(lambda name, o: knee.shortest_s(name, o.get("cadence", 90.0)),
                f"at the cadence: {knee.SHORTEST_WHY}")
GUI_LOG = Option("gui_log", None, None, Path,
                 "write the GUI link's telemetry as the host received it here (CSV)")

SCENARIOS = (
    Scenario("knee-walk", "KNEE walking: gait phase, fuzzy profile, EHA tracking, GUI link",
             knee.walk, (Option("cadence", 90.0, None, float, "steps per minute"),
                         Option("threshold", 0.3, None, float,
                                "the summed plantar voltage's threshold, V (paper: 0.1, 0.3)"),
                         Option("polarity", "above", ("above", "below"), str,
                                "which side of the threshold is stance"),
                         GUI_LOG), knee.WALK_S, control_cycle_ms=1.0, shortest=WALK),
    Scenario("knee-sit-to-stand", "KNEE sit-to-stand: steadier than walking",
             knee.sit_to_stand, (GUI_LOG,), knee.SIT_TO_STAND_S, control_cycle_ms=1.0,
             shortest=after_settling(SitToStand.CYCLE_S, "sit-down and stand-up")),
    Scenario("knee-threshold", "KNEE: the paper's two thresholds, and a wrong polarity caught",
             knee.threshold, (), knee.THRESHOLD_S, False, control_cycle_ms=1.0,
             shortest=WALK),
    Scenario("knee-gui-fault", "KNEE: garbage on the GUI link; resync counted, control unaffected",
             knee.gui_fault, (Option("at", 3.0, None, float, "bus time of the burst, s"),
                              GUI_LOG), knee.GUI_FAULT_S, control_cycle_ms=1.0,
             shortest=WALK),
)

FAULT_MATRIX = cells("knee-walk", 3.7, [
    "crash:Eha@2", "crash:Main@2", "hang:Eha@2+0.3", "silent:Main@2+0.3",
    "babble:knee@2+0.1", "bus-off:Eha@2", "error-frames:knee@1.5,rate=50",
    "delay:Eha@2,us=200", "bad-crc:Eha@2+0.3", "bad-counter:Main@2+0.3", "stale:Eha@2+0.3",
    "encoder:Main@2+0.3,mode=stuck,cs=2", "adc:Eha@2+0.3,channel=0,mode=drift,rate=2"])
