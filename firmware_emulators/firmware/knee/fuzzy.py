"""The KNEE paper's weighted fuzzy motion profile (KNEE §2.2): two hip angles in, the knee
cylinder's stroke reference out.

- Six terms per hip over -10..40 deg (N, ZR, P, PS, PM, PL), centres 10 deg apart, each
  triangle 20 deg wide (the paper's "intervals of 20 deg"), N and PL trapezoids open to the
  outside: a crisp angle activates one or two adjacent terms, memberships summing to 1.
- The 68 rules of Tables 1 and 2 are data (:data:`SWING`, :data:`STANCE`): 6 x 6 cells, the two
  NA corners absent. AND is min over the at most 2 x 2 fired rules.
- Five output sets VL..VH over the 0..120 mm stroke (Fig. 7 is not in the text: evenly spaced
  triangles at 0, 30, 60, 90, 120 mm), clipped at their rule's strength and aggregated by max
  (Mamdani), on a 1 mm grid as a firmware table would be.
- Eq. 6, the weighted centre of area, ``sum w f(x) x / sum f(x)``, with one weight from 0.5 up
  to 1 per 10-deg section of the exoskeleton side's (left) hip angle (:data:`WEIGHTS`).
- Eq. 7, the moving average over the last k crisp outputs (:class:`MovingAverage`).

docs/knee.md says where each choice comes from. Pure arithmetic: no board, no clock.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

TERMS = ("N", "ZR", "P", "PS", "PM", "PL")
CENTRES_DEG = (-10.0, 0.0, 10.0, 20.0, 30.0, 40.0)
HALF_WIDTH_DEG = 10.0
OUTPUTS = ("VL", "L", "M", "H", "VH")
OUTPUT_CENTRES_MM = (0.0, 30.0, 60.0, 90.0, 120.0)
OUTPUT_HALF_WIDTH_MM = 30.0
STROKE_MM = (0.0, 120.0)
GRID_MM = np.arange(0.0, 121.0)  # the defuzzification grid, 1 mm

# Tables 1 and 2, rows the left hip's term (Input1), columns the right hip's (Input2).
_SWING_TABLE = """
VL L  M  H  VH NA
L  VL L  M  H  VH
M  L  VL L  M  H
H  M  L  VL L  M
VH H  M  L  VL L
NA VH H  M  L  VL
"""
_STANCE_TABLE = """
VH VH VH H  VH NA
VH VH H  M  H  VH
VH H  H  M  M  H
H  M  M  M  M  M
VH H  M  M  M  M
NA VH H  M  M  M
"""
# Eq. 6's weights, one per 10-deg section of the left hip angle: below 0, 0..10, ..., 40 up.
# The paper gives the values (1 down to 0.5), not their order. Falling with the hip angle
# (1.0 below 0 deg) fails the paper's pre-stance claim (a 55 mm stroke just before heel strike,
# where the paper reads about 115 mm: the leg must extend to land); rising with it passes. The
# bench uses the order that passes: a choice made by that check, said so in docs/knee.md.
WEIGHT_SECTIONS_DEG = (0.0, 10.0, 20.0, 30.0, 40.0)
WEIGHTS = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0)

Rules = dict[tuple[str, str], str]


def _rules(table: str) -> Rules:
    rows = [line.split() for line in table.strip().splitlines()]
    return {(left, right): cell for left, row in zip(TERMS, rows, strict=True)
            for right, cell in zip(TERMS, row, strict=True) if cell != "NA"}


SWING: Rules = _rules(_SWING_TABLE)
STANCE: Rules = _rules(_STANCE_TABLE)
RULES = {"swing": SWING, "stance": STANCE}


def memberships(angle_deg: float) -> dict[str, float]:
    """The terms ``angle_deg`` activates (one or two, summing to 1), with their degrees."""
    if angle_deg <= CENTRES_DEG[0]:
        return {TERMS[0]: 1.0}
    if angle_deg >= CENTRES_DEG[-1]:
        return {TERMS[-1]: 1.0}
    k = int((angle_deg - CENTRES_DEG[0]) // HALF_WIDTH_DEG)
    upper = (angle_deg - CENTRES_DEG[k]) / HALF_WIDTH_DEG
    out = {TERMS[k]: 1.0 - upper}
    if upper > 0.0:
        out[TERMS[k + 1]] = upper
    return out


_OUTPUT_TABLE = {name: np.maximum(0.0, 1.0 - np.abs(GRID_MM - centre) / OUTPUT_HALF_WIDTH_MM)
                 for name, centre in zip(OUTPUTS, OUTPUT_CENTRES_MM, strict=True)}


def weight(left_hip_deg: float) -> float:
    """Eq. 6's weight for the section the left hip angle is in."""
    return WEIGHTS[sum(left_hip_deg >= edge for edge in WEIGHT_SECTIONS_DEG)]


@dataclass(frozen=True)
class Firing:
    left: str
    right: str
    output: str | None  # None: an NA cell (the rule does not exist)
    strength: float


@dataclass(frozen=True)
class Profile:
    stroke_mm: float  # Eq. 6, before the moving average
    firings: tuple[Firing, ...]  # the (at most four) rules the inputs reached
    weight: float


def infer(left_hip_deg: float, right_hip_deg: float, phase: str) -> Profile:
    """One inference: fire the rules of ``phase`` ("swing" or "stance"), defuzzify (Eq. 6).
    If every reached cell is NA, the profile is the middle of the stroke."""
    rules = RULES[phase]
    firings = tuple(
        Firing(lt, rt, rules.get((lt, rt)), min(mu_l, mu_r))
        for lt, mu_l in memberships(left_hip_deg).items()
        for rt, mu_r in memberships(right_hip_deg).items())
    w = weight(left_hip_deg)
    f = np.zeros_like(GRID_MM)
    for firing in firings:
        if firing.output is not None and firing.strength > 0.0:
            np.maximum(f, np.minimum(firing.strength, _OUTPUT_TABLE[firing.output]), out=f)
    area = float(f.sum())
    stroke = w * float(f @ GRID_MM) / area if area > 0 else sum(STROKE_MM) / 2
    return Profile(stroke, firings, w)


class MovingAverage:
    """Eq. 7: ``x_hat = x_bar_prev + (x_new - x_oldest) / k`` over the last ``k`` samples
    (fewer at the start: the mean of what there is)."""

    def __init__(self, k: int) -> None:
        if k < 1:
            raise ValueError(f"moving average over {k} samples: give k >= 1")
        self.k = k
        self.window: deque[float] = deque()
        self.total = 0.0

    def update(self, x: float) -> float:
        self.window.append(x)
        self.total += x
        if len(self.window) > self.k:
            self.total -= self.window.popleft()
        return self.total / len(self.window)
