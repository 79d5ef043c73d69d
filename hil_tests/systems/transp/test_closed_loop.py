"""The transparent law on the leg model without the bus (500 Hz, the command applied one cycle
later, as the network does): the paper's claim in kind (transparent well below exo-off on every
joint, the ankle reduced least), and why the host filters its torque sensor."""

from __future__ import annotations

import numpy as np
import pytest

import bench.systems.transp.control as T
from firmware_emulators.plant.gait import STANCE_FRACTION
from firmware_emulators.plant.transp import params as P
from firmware_emulators.plant.transp.leg import Leg, reference

STRIDE_S, DT, CYCLE = 2.4, 0.0005, 4  # 50 steps/min; 0.5 ms steps, a 2 ms control cycle


def walk(powered: bool, strides: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """tau_HRI per step and the commanded torque per cycle, after the first stride."""
    sub = P.subject(0)
    leg = Leg(sub, reference(0.0, STRIDE_S)[0])
    law = T.LegController(P.ACTUATOR_MASS_KG, sub.thigh_m, sub.shank_m)
    pending, applied = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    hri, torque = [], []
    for k in range(int(strides * STRIDE_S / DT)):
        t = k * DT
        phase = (t / STRIDE_S) % 1
        stance = phase < STANCE_FRACTION
        if k % CYCLE == 0:
            applied = pending  # what the host sent last cycle reaches the drivers now
            out = law.step(CYCLE * DT, leg.q_e, leg.sensor, stance)
            pending = tuple(out.current)
            if t >= STRIDE_S:
                torque.append(out.torque)
        leg.advance(DT, reference(phase, STRIDE_S), applied, powered, stance)
        if t >= STRIDE_S:
            hri.append(list(leg.hri))
    return np.asarray(hri), np.asarray(torque)


def rms(x: np.ndarray) -> np.ndarray:
    return np.sqrt((x**2).mean(axis=0))


def test_transparent_is_well_below_exo_off_on_every_joint_and_the_ankle_gains_least():
    off, _ = walk(powered=False)
    transparent, _ = walk(powered=True)
    ratio = rms(transparent) / rms(off)
    assert np.all(ratio < 0.5), ratio  # paper: 0.26 / 0.31 / 0.60
    assert ratio[2] == max(ratio), ratio  # the ankle, with the least compensation


def test_without_the_sensor_filter_the_papers_gains_chatter(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setattr(T, "SENSOR_FILTER_S", 0.0)
    _, torque = walk(powered=True, strides=2)
    saturated = np.abs(torque) > 2 * T.CURRENT_LIMIT_A * T.TORQUE_CONSTANT_NM_PER_A * T.N
    assert saturated.mean() > 0.2  # demands far past what the drivers give, most of the time
