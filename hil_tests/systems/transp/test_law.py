"""The transparent controller against values computed by hand, one switching condition of the
feed-forward at a time (TRANSP §II.D, Table 2)."""

from __future__ import annotations

import math

import pytest

from bench.systems.transp.control import (
    J_E,
    TABLE2,
    TORQUE_CONSTANT_NM_PER_A,
    LegController,
    N,
    actuator_feedforward,
    current_for,
    joint_torque,
)
from firmware_emulators.plant.transp.exo_model import TABLE1

KNEE = TABLE2["knee"]  # Kp 5, Kd 0.05, 0.3 rad/s^2, 0.1 rad/s, 0.3 N m, kJ 0.1, kact 0.9, kdyn 0.6


def test_below_every_threshold_only_the_feedback_and_the_dynamics_act():
    # |theta''| 0.2 <= 0.3, |tau_HRI| 0.2 <= 0.3: no actuator branch
    assert actuator_feedforward("knee", KNEE, 0.05, 0.2, 0.2) == 0.0
    assert joint_torque("knee", KNEE, 0.2, 1.0, 0.05, 0.2, 2.0) == pytest.approx(
        -(5.0 * 0.2 + 0.05 * 1.0) + 0.6 * 2.0)


def test_the_inertia_term_above_its_acceleration_threshold():
    assert actuator_feedforward("knee", KNEE, 0.0, 2.0, 0.0) == pytest.approx(0.1 * J_E * 2.0)
    assert actuator_feedforward("knee", KNEE, 0.0, -2.0, 0.0) == pytest.approx(-0.149)


def test_friction_of_eq7_when_the_wearer_pushes_and_the_joint_moves():
    tau_c, tau_s, w_s, sigma = TABLE1["knee"]
    eq7 = tau_c + sigma * 0.5 + (tau_s - tau_c) * math.exp(-(0.5 / w_s) ** 2)  # 4.485 N m
    assert actuator_feedforward("knee", KNEE, 0.5, 0.0, -1.0) == pytest.approx(0.9 * eq7)
    assert actuator_feedforward("knee", KNEE, -0.5, 0.0, 1.0) == pytest.approx(-0.9 * eq7)


def test_stiction_when_the_wearer_pushes_a_joint_that_has_not_moved_yet():
    # |theta'| 0.05 <= 0.1 and |tau_HRI| 1 > 0.3: tau_S = 2.94, towards where the wearer pushes
    assert actuator_feedforward("knee", KNEE, 0.05, 0.0, -1.0) == pytest.approx(0.9 * 2.94)
    assert actuator_feedforward("knee", KNEE, 0.05, 0.0, 1.0) == pytest.approx(-0.9 * 2.94)


def test_the_current_is_the_torque_through_the_gear_and_within_the_limit():
    assert current_for(5.904) == pytest.approx(5.904 / (TORQUE_CONSTANT_NM_PER_A * N))
    assert current_for(5.904) == pytest.approx(1.0)
    assert current_for(1000.0) == 8.0 and current_for(-1000.0) == -8.0


def test_standing_still_the_sensor_reads_the_dynamics_and_nothing_is_commanded_beyond_them():
    """A leg at rest, swing pendulum: the sensor reads exactly gravity's torque (tau_dyn), so
    tau_HRI is 0 and the command is k_dyn tau_dyn."""
    from firmware_emulators.plant.transp.exo_model import dynamics_torque

    leg = LegController(1.2, 0.43, 0.43)
    angles = (0.3, 0.4, 0.0)
    tau_dyn = dynamics_torque(1.2, 0.43, 0.43, False, angles, (0, 0, 0), (0, 0, 0))
    for _ in range(5):
        out = leg.step(0.002, angles, tau_dyn, stance=False)
    assert out.hri == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)
    # gravity alone, Eq. 4 by hand: (m1 + m2) l1 g sin th1 + m2 l2 g sin(th1 - th2), and
    # -m2 l2 g sin(th1 - th2); the ankle is outside the swing pendulum
    hip = 2.4 * 0.43 * 9.81 * math.sin(0.3) + 1.2 * 0.43 * 9.81 * math.sin(-0.1)
    knee = -1.2 * 0.43 * 9.81 * math.sin(-0.1)
    assert tau_dyn == pytest.approx([hip, knee, 0.0])
    assert out.torque == pytest.approx([0.6 * hip, 0.6 * knee, 0.0])
