"""The wearer's gait differs between conditions only by the device: unpowered and worn, the
exoskeleton's impedance shortens the stride; with that impedance scaled towards zero, the same
walk (the same cadence and stride draws) is the free one. (The step height it changes little
at the device's slow cadence, -0.8 % at 50.9 steps/min against -14 % at 93.7: the
wearer's unbounded effort keeps the range and only delays the knee; docs/transparent.md.)"""

from __future__ import annotations

import numpy as np
import pytest

from bench.systems.transp import gait_params as G
from firmware_emulators.plant.transp import params as P
from firmware_emulators.plant.transp.plant import TranspPlant

KEYS = ("stride_length_m", "step_height_m", "hip_rom_deg", "knee_rom_deg", "stance_pct")


def gait(mode: str, impedance: float) -> dict[str, float]:
    """Eight seconds at the paper's 50.9 steps/min, no current in any motor (the plant alone,
    no network)."""
    plant = TranspPlant(mode, 50.9, 0, 1, "walk", impedance, trial=":same")
    for _ in range(8000):
        plant.advance(0.001, [0.0] * 12)
    truth = {key: np.array(values) for key, values in plant.truth.items()}
    return G.summary(G.strides(truth, P.subject(0), 120 / 50.9))


@pytest.fixture(scope="module")
def free() -> dict[str, float]:
    return gait("no-exo", 1.0)


def test_without_its_impedance_the_unpowered_device_walks_as_the_free_leg(free):
    worn = gait("exo-off", 0.01)
    for key in KEYS:
        assert worn[key] == pytest.approx(free[key], rel=2e-3), key


def test_with_it_the_stride_is_shorter(free):
    worn = gait("exo-off", 1.0)
    assert worn["stride_length_m"] < 0.97 * free["stride_length_m"]
    assert worn["hip_rom_deg"] < free["hip_rom_deg"]
    assert worn["stance_pct"] == pytest.approx(free["stance_pct"])  # the timing is the wearer's
