"""The wearer's walk in time: the cadence is the condition's input, the stance lasts what
Kirtley et al.'s regression gives for the intended speed, and the normative curves are warped
so that their toe off lands there, with speeds and accelerations that are their derivatives."""

from __future__ import annotations

import numpy as np
import pytest

from firmware_emulators.plant.transp import params as P
from firmware_emulators.plant.transp.kinematics import free_stride_m
from firmware_emulators.plant.transp.leg import reference, warp
from firmware_emulators.plant.transp.motions import Walk


@pytest.mark.parametrize("stance", [0.60, 0.615, 0.62, 0.635])
def test_the_warp_puts_the_curves_toe_off_on_the_stance_and_stays_monotonic(stance):
    assert warp(stance, stance)[0] == pytest.approx(0.62, abs=1e-12)
    assert warp(0.0, stance)[0] == 0.0 and warp(1.0, stance)[0] == pytest.approx(1.0)
    assert min(warp(p, stance)[1] for p in np.linspace(0, 1, 201)) > 0.5


def test_the_references_speed_and_acceleration_are_its_derivatives():
    stride_s, stance, h = 1.3, 0.605, 1e-3  # s: a few of the table's cells
    for phase in (0.1, 0.4, 0.6, 0.85):
        before, now, after = (reference(phase + d / stride_s, stride_s, stance=stance)
                              for d in (-h, 0.0, h))
        for j in range(3):
            speed = (after[0][j] - before[0][j]) / (2 * h)
            assert now[1][j] == pytest.approx(speed, rel=3e-3, abs=1e-3)
            accel = (after[1][j] - before[1][j]) / (2 * h)
            assert now[2][j] == pytest.approx(accel, rel=3e-3, abs=2e-2)


def test_stance_lasts_longer_at_the_devices_slow_cadence():
    subject = P.subject(0)
    free = Walk(P.cadence("no-exo", 0), 1, subject)
    worn = Walk(P.cadence("transparent", 0), 1, subject)
    speed = free_stride_m(subject) * 93.7 / 120
    assert free.stance == pytest.approx((64.2 - 3.5 * speed) / 100)
    assert worn.stance > free.stance
    assert free.strides.stride_s == pytest.approx(120 / 93.7)
    # each condition a trial of its own: the subjects' cadences are drawn per condition
    assert P.cadence("exo-off", 3) != P.cadence("transparent", 3)
    assert P.cadence("exo-off", 0) == P.cadence("transparent", 0) == 50.9


def test_every_drawn_subject_walks_a_whole_stride_in_transp_compares_default_window():
    # three strides (the settling one, then a whole one whatever the phase) in 8 s: 45 steps/min
    slowest = min(P.cadence(mode, number, seed) for seed in range(1, 21)
                  for number in range(1, 6) for mode in P.CADENCE_STEPS_MIN)
    assert slowest >= 3 * 120 / 8.0
