"""The gait parameters on made-up walks whose answers are known: a straight-legged walk
(hand-computed step length and height), and the normative gait's timing (stance 62 %)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bench.systems.transp import gait_params as G
from firmware_emulators.plant import gait
from firmware_emulators.plant.transp import params as P
from firmware_emulators.plant.transp.kinematics import ANKLE_HEIGHT_PER_H

BODY = P.Subject(72.2, 1.76)
REACH = BODY.thigh_m + BODY.shank_m + ANKLE_HEIGHT_PER_H * 1.76  # hip to heel, straight


def made_up(stride_s: float, hips, knees=None, ankles=None, seconds: float = 6.0,
            stance: float = 0.62) -> dict[str, np.ndarray]:
    """A walk at 1 kHz: ``hips(phase)`` etc. in rad per leg, the right half a stride behind."""
    t = np.arange(0, round(seconds * 1000)) / 1000
    truth: dict[str, np.ndarray] = {"t": t}
    for leg, shift in (("left", 0.0), ("right", 0.5)):
        phase = (t / stride_s + shift) % 1.0
        truth[f"on_ground_{leg}"] = (phase < stance).astype(float)
        for name, curve in (("hip", hips), ("knee", knees), ("ankle", ankles)):
            truth[f"{leg}_{name}_q_h"] = curve(phase) if curve else np.zeros_like(t)
    return truth


def test_a_foot_flat_under_a_forward_leaning_shank_has_its_heel_under_the_ankle():
    # hip 0.2, knee 0.4: the shank leans 0.2 rad forward (the knee ahead of the ankle);
    # 0.2 rad of dorsiflexion puts the foot flat, the heel straight under the ankle
    from firmware_emulators.plant.transp.kinematics import heel

    ankle_x = BODY.thigh_m * math.sin(0.2) + BODY.shank_m * math.sin(-0.2)
    ankle_y = -BODY.thigh_m * math.cos(0.2) - BODY.shank_m * math.cos(-0.2)
    x, y = heel(BODY, 0.2, 0.4, 0.2)
    assert x == pytest.approx(ankle_x, abs=1e-12)
    assert y == pytest.approx(ankle_y - ANKLE_HEIGHT_PER_H * BODY.height_m, abs=1e-12)


def test_a_straight_legged_walk_has_its_hand_computed_step_and_height():
    amplitude = math.radians(20)
    truth = made_up(1.2, lambda p: amplitude * np.cos(2 * np.pi * p))
    rows = G.strides(truth, BODY, settle_s=0.5)
    assert len(rows) >= 6 and {r["leg"] for r in rows} == {0.0, 1.0}
    for row in rows:  # at heel strike the hips are at +-20 deg
        assert row["step_length_m"] == pytest.approx(2 * REACH * math.sin(amplitude), abs=1e-6)
        assert row["stride_length_m"] == pytest.approx(4 * REACH * math.sin(amplitude), abs=1e-6)
        # with the pelvis level a straight leg hangs lowest upright: its heel is never above
        # where it lands (REACH cos 20 deg below the hip), so its step height is nil
        assert row["step_height_m"] == pytest.approx(0.0, abs=1e-5)
        assert row["cadence_steps_min"] == pytest.approx(100.0, rel=1e-3)
        assert row["speed_m_s"] == pytest.approx(row["stride_length_m"] / 1.2, rel=1e-3)
        assert row["hip_rom_deg"] == pytest.approx(40.0, abs=1e-3)


def test_the_normative_gait_stands_62_percent_with_two_double_supports():
    def curve(fit):
        return lambda p: np.radians([gait.fourier(fit, float(x)) for x in p])

    truth = made_up(1.1, curve(gait.HIP_FIT), curve(gait.KNEE_FIT), curve(gait.ANKLE_FIT))
    summary = G.summary(G.strides(truth, BODY, settle_s=1.0))
    assert summary["stance_pct"] == pytest.approx(62.0, abs=0.1)
    assert summary["toe_off_pct"] == summary["stance_pct"]
    assert summary["double_support_pct"] == pytest.approx(24.0, abs=0.2)  # 2 x (62 - 50)
    assert summary["single_support_pct"] == pytest.approx(38.0, abs=0.2)  # the other's swing
    assert summary["knee_rom_deg"] == pytest.approx(
        max(gait.NORMATIVE_KNEE_DEG) - min(gait.NORMATIVE_KNEE_DEG), abs=3)
    # a knee that flexes in swing lifts the heel: more than the straight leg's few mm
    assert 0.03 < summary["step_height_m"] < 0.3
    assert 1.0 < summary["stride_length_m"] < 1.6  # Winter's 0.7 m step, both legs


def test_a_stride_cut_by_the_window_or_begun_before_settling_is_left_out():
    truth = made_up(1.2, lambda p: 0.3 * np.cos(2 * np.pi * p), seconds=3.0)
    starts = [r["start_s"] for r in G.strides(truth, BODY, settle_s=0.7)]
    assert starts and min(starts) >= 0.7 and max(starts) <= 3.0 - 1.2
    assert G.summary([])["stride_length_m"] != G.summary([])["stride_length_m"]  # NaN
