"""TRANSP's scenarios and its default fault campaign, as the registry lists them."""

from __future__ import annotations

from bench.faults.matrix import cells
from bench.scenarios.scenario import Option, Scenario, Shortest
from bench.systems.transp import compare, friction, step
from bench.systems.transp import scenarios as transp
from bench.systems.transp.identify import duration_s as identification_s
from firmware_emulators.plant.transp.motions import StepUp

WALK = Shortest(lambda name, o: transp.shortest_s(name, o.get("cadence"),
                                                  o.get("mode", "transparent")),
                f"{transp.STRIDES_NEEDED:g} strides at the cadence: {transp.SHORTEST_WHY}")

SCENARIOS = (
    Scenario("transp-walk", "TRANSP walking, exo-off or transparent: the interaction torque",
             transp.walk, (Option("mode", "transparent", ("exo-off", "transparent", "no-exo"),
                                  str, "the motors unpowered, the transparent controller, or "
                                       "the wearer without the device"),
                           Option("cadence", None, None, float,
                                  "steps/min (default: the condition's, from the paper: "
                                  "93.7 without the device, 50.9 in it)"),
                           Option("subject", 0, None, int,
                                  "0: the paper's mean subject; 1..: drawn from its spread"),
                           Option("rate", 500, None, int,
                                  "the nodes' sampling and the host's loop, Hz")), transp.WALK_S,
             control_cycle_ms=lambda options: 1000.0 / options["rate"], shortest=WALK),
    Scenario("transp-compare", "TRANSP: three conditions over five subjects, the paper's tests",
             compare.compare, (), transp.WALK_S, control_cycle_ms=2.0,
             shortest=Shortest(lambda name, o: max(transp.shortest_s(name, None, m)
                                                   for m in ("exo-off", "no-exo")),
                               f"{transp.STRIDES_NEEDED:g} strides at the slowest condition's "
                               f"cadence: {transp.SHORTEST_WHY}")),
    Scenario("transp-step", "TRANSP step up/down: 90 / 90 / 20 deg in 1.5 s, transparent",
             step.step, (), step.STEP_S, control_cycle_ms=2.0,
             shortest=Shortest(StepUp.CYCLE_S, "one lift and lowering, with the rests")),
    Scenario("transp-friction", "TRANSP: Table 1 identified through the emulated joints",
             friction.friction, (), identification_s(), control_cycle_ms=2.0,
             shortest=Shortest(identification_s(), "its schedule of speeds")),
)

FAULT_MATRIX = cells("transp-step", 4.0, [
    "crash:KneeLeft@2", "hang:AnkleLeft@2+0.3", "silent:HipRight@2+0.5",
    "babble:transp@2+0.1", "bus-off:HipLeft@2", "error-frames:transp@1.5,rate=50",
    "delay:KneeRight@2,us=200", "bad-crc:HipLeft@2+0.3", "bad-counter:AnkleRight@2+0.3",
    "stale:KneeLeft@2+0.3", "adc:HipRight@2+0.3,channel=0,mode=open"])
