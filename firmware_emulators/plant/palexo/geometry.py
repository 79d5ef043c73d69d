"""Sagittal kinematics of a PALExo leg, shared by the plant (which moves the wearer) and the
master firmware (which infers each chain's inclination from the angle sensors).

The hip joint is the origin; the thigh and shank hang at the hip flexion angle and bend by
the knee angle; the shoe is flat when the ankle angle equals ``knee - hip``. Each chain runs from
its anchor on the back frame to its anchor on the shoe; its length minus the fixed part is the
cylinder extension at which the SEM is relaxed.
"""

from __future__ import annotations

import math

from firmware_emulators.plant.palexo import params as P


def ankle(hip_deg: float, knee_deg: float) -> tuple[float, float]:
    hip, knee = math.radians(hip_deg), math.radians(knee_deg)
    return (P.THIGH * math.sin(hip) + P.SHANK * math.sin(hip - knee),
            -(P.THIGH * math.cos(hip) + P.SHANK * math.cos(hip - knee)))


def chains(hip_deg: float, knee_deg: float, ankle_deg: float) -> list[tuple[float, float]]:
    """(relaxed extension m, inclination from vertical rad) of the front and rear chain."""
    ax, ay = ankle(hip_deg, knee_deg)
    foot = math.radians(hip_deg - knee_deg + ankle_deg)  # shoe sole angle (0 = flat)
    out = []
    for (tx, ty), (sx, sy) in zip(P.TOP_ANCHORS, P.SHOE_ANCHORS, strict=True):
        bx = ax + sx * math.cos(foot) - sy * math.sin(foot)
        by = ay + sx * math.sin(foot) + sy * math.cos(foot)
        dx, dy = bx - tx, by - ty
        out.append((math.hypot(dx, dy) - P.CHAIN_FIXED_LENGTH, math.atan2(dx, -dy)))
    return out
