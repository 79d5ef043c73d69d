"""The KNEE paper's fuzzy inference (KNEE §2.2), as pure arithmetic: two hip angles and a
phase in, the rules they fire and the centre of area of the clipped output sets out.

- Six terms per hip over -10..40 deg (N, ZR, P, PS, PM, PL), centres 10 deg apart, each
  triangle 20 deg wide (the paper's "intervals of 20 deg"), N and PL trapezoids open to the
  outside: a crisp angle activates one or two adjacent terms, memberships summing to 1.
- The 68 rules of Tables 1 and 2 are data (:data:`SWING`, :data:`STANCE`): 6 x 6 cells, the two
  NA corners absent. AND is min over the at most 2 x 2 fired rules.
- Five output sets VL..VH over the stroke (:class:`OutputSets`), clipped at their rule's
  strength and aggregated by max (Mamdani), defuzzified by the centre of area on a 1 mm grid
  as a firmware table would be.

Where the output sets and Eq. 6's weights come from is :mod:`.design`; the profile,
:mod:`.profile`. Pure arithmetic: no board, no clock. This is the design's model of the
inference; the main controller's firmware runs it in C (``knee/c/fuzzy.c``, with Eq. 7's
moving average), built from the tables here and checked against this model
(hil_tests/systems/knee/test_firmware_profile.py).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

TERMS = ("N", "ZR", "P", "PS", "PM", "PL")
CENTRES_DEG = (-10.0, 0.0, 10.0, 20.0, 30.0, 40.0)
HALF_WIDTH_DEG = 10.0
OUTPUTS = ("VL", "L", "M", "H", "VH")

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


@dataclass(frozen=True)
class Firing:
    left: str
    right: str
    output: str | None  # None: an NA cell (the rule does not exist)
    strength: float


def fire(left_hip_deg: float, right_hip_deg: float, phase: str) -> tuple[Firing, ...]:
    """The (at most four) rules of ``phase`` ("swing" or "stance") the two hips reach."""
    rules = RULES[phase]
    return tuple(Firing(lt, rt, rules.get((lt, rt)), min(mu_l, mu_r))
                 for lt, mu_l in memberships(left_hip_deg).items()
                 for rt, mu_r in memberships(right_hip_deg).items())


class OutputSets:
    """Five triangles VL..VH over the stroke, each with its feet at its neighbours' peaks (a
    partition like the inputs': memberships sum to 1 between VL's and VH's peaks), the two
    outer ones mirrored about their peak. The grid covers every set whole, so that a set
    fired alone defuzzifies to its own centroid, never pulled in by the stroke's end."""

    def __init__(self, peaks_mm: tuple[float, ...]) -> None:
        if len(peaks_mm) != len(OUTPUTS) or any(
                b <= a for a, b in itertools.pairwise(peaks_mm)):
            raise ValueError(f"output set peaks {peaks_mm}: give five, rising")
        self.peaks_mm = peaks_mm
        feet = (2 * peaks_mm[0] - peaks_mm[1], *peaks_mm, 2 * peaks_mm[-1] - peaks_mm[-2])
        self.grid = np.arange(np.floor(feet[0]), np.ceil(feet[-1]) + 1.0)
        self.table = {name: np.interp(self.grid, feet[k:k + 3], (0.0, 1.0, 0.0))
                      for k, name in enumerate(OUTPUTS)}

    def centre_of_area(self, firings: tuple[Firing, ...]) -> float | None:
        """Mamdani: each fired set clipped at its strength, the union by max, its centroid;
        ``None`` when no existing rule fired."""
        f = np.zeros_like(self.grid)
        for firing in firings:
            if firing.output is not None and firing.strength > 0.0:
                np.maximum(f, np.minimum(firing.strength, self.table[firing.output]), out=f)
        area = float(f.sum())
        return float(f @ self.grid) / area if area > 0 else None
