"""What the TRANSP scenarios measure: the interaction torque tau_HRI the wearer feels (the
plant's truth: the cuffs' torque, which no sensor reports directly), the actuators' torque,
how far the wearer's joints are from their free gait, and how well the host's estimate
(tau_sensor - tau_dyn, from what the nodes sent) follows the truth.

Every function takes arrays and returns numbers; :mod:`bench.systems.transp.scenarios` puts them in
a verdict with limits. Statistics run over whole strides of the left leg, from its first heel strike
after the settling time to its last one, both legs pooled.
"""

from __future__ import annotations

import math

import numpy as np

from firmware_emulators.plant.gait import STANCE_FRACTION, normative_table
from firmware_emulators.plant.transp.leg import warp

JOINTS = ("hip", "knee", "ankle")
LEGS = ("left", "right")


def whole_strides(truth: dict[str, np.ndarray], settle_s: float) -> np.ndarray:
    """The truth's rows from the left leg's first heel strike after ``settle_s`` to its last
    one (a boolean mask); all rows after ``settle_s`` if fewer than two strikes were seen."""
    t, phase = truth["t"], truth["phase_left"]
    strikes = np.flatnonzero(np.diff(phase) < -0.5) + 1
    strikes = strikes[t[strikes] >= settle_s]
    mask = np.zeros(len(t), dtype=bool)
    if len(strikes) >= 2:
        mask[strikes[0]:strikes[-1]] = True
    else:
        mask[t >= settle_s] = True
    return mask


def pooled(truth: dict[str, np.ndarray], joint: str, what: str, mask: np.ndarray) -> np.ndarray:
    return np.concatenate([truth[f"{leg}_{joint}_{what}"][mask] for leg in LEGS])


def interaction(truth: dict[str, np.ndarray], mask: np.ndarray) -> dict[str, dict[str, float]]:
    """Per joint: RMS and peak |tau_HRI| (N m), the actuator's peak and p95 |torque| (N m)."""
    out = {}
    for joint in JOINTS:
        hri = pooled(truth, joint, "hri", mask)
        motor = np.abs(pooled(truth, joint, "motor", mask))
        out[joint] = {"rms": float(np.sqrt(np.mean(hri**2))), "peak": float(np.abs(hri).max()),
                      "actuator_peak": float(motor.max()),
                      "actuator_p95": float(np.percentile(motor, 95))}
    return out


def gait_deviation(truth: dict[str, np.ndarray], mask: np.ndarray,
                   stance: float = STANCE_FRACTION) -> dict[str, float]:
    """Per joint: RMS of the wearer's angle minus its free gait's at the same phase (deg; the
    normative curves warped to the walk's ``stance``): how much the device bends the walk."""
    out = {}
    for j, joint in enumerate(JOINTS):
        errors = []
        for leg in LEGS:
            phases = truth[f"phase_{leg}"][mask]
            table = normative_table()
            reference = np.array([table.at(warp(p, stance)[0])[3 * j] for p in phases])
            errors.append(np.degrees(truth[f"{leg}_{joint}_q_h"][mask]) - reference)
        out[joint] = float(np.sqrt(np.mean(np.concatenate(errors) ** 2)))
    return out


def estimate_error(truth: dict[str, np.ndarray], control: dict[str, np.ndarray],
                   settle_s: float) -> dict[str, float]:
    """Per joint: RMS of the host's tau_HRI estimate minus the truth at the sample it was
    computed from (the nodes sample at the cycle's tick, before the frames arrive)."""
    out = {}
    times = control["t"]
    keep = times >= settle_s
    if not keep.any():
        return {joint: math.nan for joint in JOINTS}
    index = np.searchsorted(truth["t"], times[keep] + 1e-9, side="right") - 1
    index = np.clip(index, 0, len(truth["t"]) - 1)
    for joint in JOINTS:
        diffs = [control[f"{leg}_{joint}_hri"][keep] - truth[f"{leg}_{joint}_hri"][index]
                 for leg in LEGS]
        out[joint] = float(np.sqrt(np.mean(np.concatenate(diffs) ** 2)))
    return out
