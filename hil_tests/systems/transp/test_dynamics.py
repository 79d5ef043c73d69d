"""TRANSP's leg model: Eqs. 2-4 conserve energy without friction or torque (hanging and
inverted), a small case checked by hand, the friction of Eq. 7 made odd in speed, the leg's
coupling sign (a stiff exoskeleton resists the wearer, a free one follows)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from firmware_emulators.plant.gait import STANCE_FRACTION
from firmware_emulators.plant.transp import params as P
from firmware_emulators.plant.transp.exo_model import (
    TABLE1,
    coriolis,
    energy,
    friction,
    gravity,
    mass_matrix,
    solve2,
)
from firmware_emulators.plant.transp.leg import Leg, reference

M1, M2, L1, L2 = 1.2, 0.8, 0.43, 0.43


def accelerations(th, w, g):
    mass = mass_matrix(M1, M2, L1, L2, th[1])
    cor = coriolis(M2, L1, L2, th[1], w[0], w[1])
    grav = gravity(M1, M2, L1, L2, th[0], th[1], g)
    return solve2(mass, (-cor[0] - grav[0], -cor[1] - grav[1]))


def rk4(th, w, dt, g):
    def f(state):
        a = accelerations(state[:2], state[2:], g)
        return (state[2], state[3], a[0], a[1])
    y = (*th, *w)
    k1 = f(y)
    k2 = f(tuple(y[i] + dt / 2 * k1[i] for i in range(4)))
    k3 = f(tuple(y[i] + dt / 2 * k2[i] for i in range(4)))
    k4 = f(tuple(y[i] + dt * k3[i] for i in range(4)))
    y = tuple(y[i] + dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(4))
    return y[:2], y[2:]


@pytest.mark.parametrize("g", [P.G, -P.G], ids=["hanging", "inverted"])
def test_the_double_pendulum_conserves_energy_without_friction_or_torque(g):
    th, w = (0.6, 0.9), (0.0, -1.0)
    start = energy(M1, M2, L1, L2, th, w, g)
    for _ in range(2000):  # 2 s
        th, w = rk4(th, w, 0.001, g)
    assert energy(M1, M2, L1, L2, th, w, g) == pytest.approx(start, abs=1e-6)


def test_a_small_case_by_hand():
    """theta2 = 0 (a straight leg): M11 = (m1 + m2) l1^2 + m2 (2 l1 l2 + l2^2), and so on."""
    (m11, m12), (m21, m22) = mass_matrix(1.0, 2.0, 0.5, 0.25, 0.0)
    assert (m11, m12, m21, m22) == pytest.approx((0.75 + 2 * (0.25 + 0.0625), -2 * 0.1875,
                                                  -2 * 0.1875, 0.125))
    g1, g2 = gravity(1.0, 2.0, 0.5, 0.25, math.pi / 2, 0.0, 10.0)  # horizontal, straight
    assert (g1, g2) == pytest.approx((3 * 0.5 * 10 + 2 * 0.25 * 10, -2 * 0.25 * 10))
    assert coriolis(2.0, 0.5, 0.25, math.pi / 2, 1.0, 2.0) == pytest.approx(
        (-2 * 0.25 * 2 * 1 + 0.25 * 4, 0.25 * 1))


@settings(max_examples=200, deadline=None)
@given(joint=st.sampled_from(P.JOINTS), w=st.floats(0.0, 5.0))
def test_friction_is_odd_in_speed_and_matches_eq7_away_from_zero(joint, w):
    forward, _ = friction(TABLE1[joint], w)
    backward, _ = friction(TABLE1[joint], -w)
    assert backward == pytest.approx(-forward, abs=1e-12)
    if w > 0.05:  # the smoothing (2 mrad/s) is gone: Eq. 7 with Table 1 itself
        tau_c, tau_s, w_s, sigma = TABLE1[joint]
        assert forward == pytest.approx(tau_c + sigma * w + (tau_s - tau_c)
                                        * math.exp(-(w / w_s) ** 2), rel=1e-9)


def test_the_friction_slope_is_its_derivative():
    for joint in P.JOINTS:
        for w in (-0.5, -0.012, 0.0005, 0.01, 0.3):
            h = 1e-7
            f = TABLE1[joint]
            numeric = (friction(f, w + h)[0] - friction(f, w - h)[0]) / (2 * h)
            assert friction(f, w)[1] == pytest.approx(numeric, rel=1e-4)


def walk(leg: Leg, seconds: float, current=(0.0, 0.0, 0.0), enabled=False) -> list[list[float]]:
    stride, dt, out = 2.4, 0.0005, []
    for k in range(int(seconds / dt)):
        phase = (k * dt / stride) % 1
        leg.advance(dt, reference(phase, stride), current, enabled,
                    phase < STANCE_FRACTION)
        out.append(list(leg.hri))
    return out


def test_an_unpowered_exoskeleton_resists_and_without_one_nothing_does():
    start = reference(0.0, 2.4)[0]
    off = Leg(P.subject(0), start)
    free = Leg(P.subject(0), start)
    free.exo = False
    hri_off = walk(off, 4.8)
    assert max(abs(t[1]) for t in hri_off) > 5.0  # the knee's friction and J_e are felt
    assert all(t == [0.0, 0.0, 0.0] for t in walk(free, 1.0))
    assert all(math.isfinite(x) for t in hri_off for x in t)


def test_the_motor_drives_the_exoskeleton_and_the_sensor_reads_it():
    start = (0.0, 0.0, 0.0)
    leg = Leg(P.subject(0), start)
    for _ in range(200):  # 0.1 s of 1 A at the knee, standing still (reference held at 0)
        leg.advance(0.0005, ((0.0,) * 3, (0.0,) * 3, (0.0,) * 3), (0.0, 1.0, 0.0), True, False)
    assert leg.motor[1] == pytest.approx(P.TORQUE_CONSTANT_NM_PER_A * P.N, rel=1e-3)
    assert leg.q_e[1] > leg.q_h[1]  # it pushed the knee ahead of the wearer's
    assert leg.hri[1] > 0  # and the cuff passes that on to the wearer
