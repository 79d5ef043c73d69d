"""How well the profile estimates the wearer's knee, the row every KNEE scenario judges: the
knee each stroke reference stands for (Eq. 1) against the plant's truth, per true phase, with
a limit relative to the knee's range (docs/knee.md: the limit and its reason were written
before the output sets were derived, and are not to be moved)."""

from __future__ import annotations

from typing import Any

import numpy as np

from bench.systems.knee.measures import MEASURE_FROM_S, truth_at
from bench.verdict import Verdict
from firmware_emulators.plant.knee import geometry

ESTIMATE_RMS_SHARE, ESTIMATE_MAX_SHARE = 0.2, 0.5  # of the knee's range over the window


def knee_estimate(command: Any, truth: dict[str, np.ndarray]) -> dict[str, float]:
    """The knee each stroke reference stands for (Eq. 1) against the wearer's knee when the ISR
    sampled the hips, in true swing and stance: rms and max error (deg), and the knee's range
    over the window (the limit's scale). A phase the motion never enters has no entries."""
    keep = command.timestamps >= MEASURE_FROM_S
    sampled = np.floor(command.timestamps[keep] * 1000 + 1e-6) / 1000  # the ISR's start
    estimate = np.array([geometry.knee_deg(s) for s in command.signals["StrokeReference"][keep]])
    knee = truth_at(truth, "wearer_knee", sampled)
    stance = truth_at(truth, "left_stance", sampled).astype(bool)
    out = {"knee_range": float(knee.max() - knee.min())}
    for phase, where in (("swing", ~stance), ("stance", stance)):
        if where.any():
            error = estimate[where] - knee[where]
            out[f"{phase}_rms"] = float(np.sqrt(np.mean(error**2)))
            out[f"{phase}_max"] = float(np.abs(error).max())
            out[f"{phase}_mean"] = float(error.mean())
    return out


def add_estimate(verdict: Verdict, command: Any, truth: dict[str, Any],
                 prefix: str = "") -> dict[str, float]:
    """The profile's knee estimate against the wearer's knee, judged per phase (the limit's
    reason: docs/knee.md)."""
    estimate = knee_estimate(command, truth)
    scale = estimate["knee_range"]
    for phase in ("swing", "stance"):
        if f"{phase}_rms" not in estimate:
            continue
        verdict.add(f"{prefix}knee estimate error in {phase} (rms)", estimate[f"{phase}_rms"],
                    "deg", 0.0, ESTIMATE_RMS_SHARE * scale,
                    note=f"mean {estimate[f'{phase}_mean']:+.1f} deg; limit "
                         f"{ESTIMATE_RMS_SHARE:.0%} of the knee's {scale:.0f} deg range; "
                         "paper: \"close\"")
        verdict.add(f"{prefix}knee estimate error in {phase} (max)", estimate[f"{phase}_max"],
                    "deg", 0.0, ESTIMATE_MAX_SHARE * scale,
                    note=f"limit {ESTIMATE_MAX_SHARE:.0%} of the knee's range")
    return estimate
