"""Where the profile's output sets and Eq. 6's weights come from: the wearer's normative gait
(:mod:`firmware_emulators.plant.gait`, the curves the bench's wearer walks) and Eq. 1, as the
paper's authors designed theirs from "a dataset of walking experiments" (KNEE §2.2). Nothing
here reads a paper's result; docs/knee.md gives the derivation in words.

- **Output sets.** Each term names a level of the knee the profile estimates. The five levels
  are spread evenly in knee flexion over the range the wearer's knee walks (VH the most
  extended, VL the deepest swing), and placed on the stroke axis by Eq. 1.
- **Eq. 6's weights** multiply the centre of area, as the equation is printed
  (``integral(w f(x) x dx) / integral(f(x) dx)``), one weight per 10-deg section of the left
  hip (below 0, 0..10, ..., 40 up). A section's weight is the least-squares ratio of the true
  stroke to the unweighted one over the normative cycle's samples in it, rounded to the nearest
  of the paper's values (1 down to 0.5 in steps of 0.1); a section the gait never enters
  keeps 1.
- **Above the tables** (the left hip beyond the last term's 40 deg, both feet loaded: rising
  from or sitting down on a chair) the rules say nothing new: PL is an open shoulder. A leg with
  its foot flat under the knee and the trunk upright flexes its knee one for one with its hip
  (the shank stays vertical while the thigh turns), so each degree of hip beyond 40 adds one of
  knee to the table's estimate at 40.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from firmware_emulators.firmware.knee import fuzzy
from firmware_emulators.plant import gait
from firmware_emulators.plant.knee import geometry

WEIGHT_SECTIONS_DEG = (0.0, 10.0, 20.0, 30.0, 40.0)  # section edges of the left hip
PAPER_WEIGHTS = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0)  # "assigned from 1 to 0.5"
TABLE_TOP_DEG = fuzzy.CENTRES_DEG[-1]
CYCLE_POINTS = 1000


@dataclass(frozen=True)
class Cycle:
    """The normative cycle, left leg from heel strike: both hips, the left knee, its stance."""

    hip_left: np.ndarray
    hip_right: np.ndarray
    knee: np.ndarray
    stance: np.ndarray


@functools.cache
def normative_cycle(points: int = CYCLE_POINTS) -> Cycle:
    phase = np.arange(points) / points
    hip = [gait.fourier(gait.HIP_FIT, p) for p in phase]
    return Cycle(np.array(hip), np.roll(hip, -points // 2),
                 np.maximum(0.0, [gait.fourier(gait.KNEE_FIT, p) for p in phase]),
                 phase < gait.STANCE_FRACTION)


def knee_levels_deg() -> tuple[float, ...]:
    """VL..VH as knee flexion: evenly over the walking knee's range, deepest first."""
    knee = normative_cycle().knee
    return tuple(float(v) for v in np.linspace(knee.max(), knee.min(), len(fuzzy.OUTPUTS)))


@functools.cache
def output_sets() -> fuzzy.OutputSets:
    return fuzzy.OutputSets(tuple(geometry.stroke_mm(k) for k in knee_levels_deg()))


def section(left_hip_deg: float) -> int:
    """The index of Eq. 6's weight section the left hip is in."""
    return sum(left_hip_deg >= edge for edge in WEIGHT_SECTIONS_DEG)


def nearest_paper_weight(ratio: float) -> float:
    return min(PAPER_WEIGHTS, key=lambda w: (abs(w - ratio), -w))


@functools.cache
def weights() -> tuple[float, ...]:
    """One weight per section, from the normative cycle (the module's docstring)."""
    cycle, sets = normative_cycle(), output_sets()
    sums = np.zeros((len(PAPER_WEIGHTS), 2))  # per section: sum(true * est), sum(est^2)
    for left, right, knee, stance in zip(cycle.hip_left, cycle.hip_right, cycle.knee,
                                         cycle.stance, strict=True):
        stroke = sets.centre_of_area(fuzzy.fire(left, right, "stance" if stance else "swing"))
        if stroke is not None:
            sums[section(left)] += (geometry.stroke_mm(knee) * stroke, stroke * stroke)
    return tuple(nearest_paper_weight(a / b) if b > 0 else 1.0 for a, b in sums)
