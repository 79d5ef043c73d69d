"""The wearer's spatiotemporal gait parameters, stride by stride, from the plant's truth (the
wearer's joint angles and which foot is on the ground): what TRANSP §III measures on its
subjects (stride length, step height, cadence, gait speed, stance, toe-off, single and double
support, the hip and knee ranges of motion) and the heel's trajectory.

The heel comes from the plant's kinematics (the pelvis level,
:mod:`firmware_emulators.plant.transp.kinematics`). A stride runs from a heel strike to the
same foot's next one. Step length at a heel strike: how far the landing heel is ahead of the
other; stride length: the two steps that end in a stride. Step height: the swinging heel's
highest point above where it lands. The paper's Fig. 8 labels step length and its text stride
length: both are reported.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from firmware_emulators.plant.transp import params as P
from firmware_emulators.plant.transp.kinematics import heel

LEGS = ("left", "right")
PARAMETERS = ("stride_length_m", "step_length_m", "step_height_m", "cadence_steps_min",
              "speed_m_s", "stance_pct", "toe_off_pct", "single_support_pct",
              "double_support_pct", "hip_rom_deg", "knee_rom_deg")


def events(on_ground: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Row indices of heel strikes (the foot lands) and toe offs (it leaves)."""
    change = np.diff(on_ground.astype(int))
    return np.flatnonzero(change > 0) + 1, np.flatnonzero(change < 0) + 1


def strides(truth: dict[str, np.ndarray], subject: P.Subject,
            settle_s: float) -> list[dict[str, float]]:
    """Every whole stride of either leg that starts after ``settle_s``, with its parameters."""
    t = truth["t"]
    ground = {leg: truth[f"on_ground_{leg}"] > 0.5 for leg in LEGS}
    heels = {leg: heel(subject, *(truth[f"{leg}_{j}_q_h"] for j in ("hip", "knee", "ankle")))
             for leg in LEGS}
    out = []
    for leg, other in (LEGS, LEGS[::-1]):
        strikes, offs = events(ground[leg])
        other_strikes, _ = events(ground[other])
        x, y = heels[leg]
        ox, _ = heels[other]
        for a, b in itertools.pairwise(strikes):
            between = other_strikes[(other_strikes > a) & (other_strikes < b)]
            off = offs[(offs > a) & (offs < b)]
            if t[a] < settle_s or len(between) != 1 or len(off) != 1:
                continue
            duration = t[b] - t[a]
            step_other = ox[between[0]] - x[between[0]]  # the other foot lands ahead
            step_this = x[b] - ox[b]
            both = ground[leg][a:b] & ground[other][a:b]
            alone = ground[leg][a:b] & ~ground[other][a:b]
            hip, knee = (np.degrees(truth[f"{leg}_{j}_q_h"][a:b]) for j in ("hip", "knee"))
            stance = 100 * (t[off[0]] - t[a]) / duration
            out.append({
                "leg": float(LEGS.index(leg)), "start_s": float(t[a]),
                "stride_length_m": float(step_other + step_this),
                "step_length_m": float(step_this),
                "step_height_m": float(y[off[0]:b].max() - y[b]),
                "cadence_steps_min": 120.0 / duration,
                "speed_m_s": float(step_other + step_this) / duration,
                "stance_pct": stance, "toe_off_pct": stance,
                "single_support_pct": 100 * float(np.mean(alone)),
                "double_support_pct": 100 * float(np.mean(both)),
                "hip_rom_deg": float(np.ptp(hip)), "knee_rom_deg": float(np.ptp(knee))})
    return out


def summary(rows: list[dict[str, float]]) -> dict[str, float]:
    """The mean of every parameter over the strides (NaN with none)."""
    return {name: float(np.mean([r[name] for r in rows])) if rows else math.nan
            for name in PARAMETERS}
