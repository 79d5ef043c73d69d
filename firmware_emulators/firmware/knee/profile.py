"""The knee profile the main controller sends (KNEE Eq. 6): the fired rules' centre of area
scaled by its hip section's weight; in stance, continued above the tables by the sitting leg's
one-for-one knee (through Eq. 1). The choices and their derivation: :mod:`.design`."""

from __future__ import annotations

from dataclasses import dataclass

from firmware_emulators.firmware.knee import design, fuzzy
from firmware_emulators.plant.knee import geometry


@dataclass(frozen=True)
class Profile:
    stroke_mm: float  # Eq. 6, before the moving average
    knee_deg: float  # the knee it stands for
    firings: tuple[fuzzy.Firing, ...]  # the (at most four) rules the inputs reached
    weight: float


MIDDLE_MM = geometry.stroke_mm(sum(design.knee_levels_deg()) / len(fuzzy.OUTPUTS))


def infer(left_hip_deg: float, right_hip_deg: float, phase: str) -> Profile:
    """One inference. If every reached cell is NA, the profile is the middle level."""
    firings = fuzzy.fire(left_hip_deg, right_hip_deg, phase)
    w = design.weights()[design.section(left_hip_deg)]
    centre = design.output_sets().centre_of_area(firings)
    stroke = w * (MIDDLE_MM if centre is None else centre)
    above = max(0.0, left_hip_deg - design.TABLE_TOP_DEG) if phase == "stance" else 0.0
    if above:
        stroke = geometry.stroke_mm(geometry.knee_deg(stroke) + above)
    return Profile(stroke, geometry.knee_deg(stroke), firings, w)
