"""The PALExo control laws, the friction model and its identification, and the SEM, without
processes: the numbers the scenarios rest on."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bench.errors import ConfigError
from bench.friction.identify import identify, model_torque, read_csv, synthetic
from bench.scenarios.smc_sim import simulate
from firmware_emulators.firmware.palexo.control import (
    friction_compensation,
)
from firmware_emulators.plant.palexo import params as P
from firmware_emulators.stribeck import PAPER_FRICTION


def test_stribeck_is_eq_42() -> None:
    f = PAPER_FRICTION
    assert f(0.0) == 0.0
    assert f(3000.0) == pytest.approx(146.551 + (87.302 - 146.551) * math.exp(
        -((3000 / 451.965) ** 2)) + 0.0253 * 3000)
    assert f(-1.0) == pytest.approx(-(153.038 + (88.462 - 153.038) * math.exp(
        -((1 / 455.247) ** 2))) - 0.021)
    assert friction_compensation("none", f, 500.0) == 0.0
    assert friction_compensation("constant", f, -500.0) == pytest.approx(-(87.302 + 88.462) / 2)
    assert friction_compensation("identified", f, 500.0) == f(500.0)


@given(st.floats(-900, 900, allow_nan=False))
def test_sem_force_and_compression_are_inverse(force: float) -> None:
    assert P.sem_force(P.sem_compression(force)) == pytest.approx(force, abs=1e-9)


def test_sem_has_three_stiffness_levels() -> None:
    slopes = [(P.sem_force(q + 1e-4) - P.sem_force(q)) / 1e-4 for q in (0.002, 0.007, 0.02)]
    assert slopes == pytest.approx([5_000, 10_000, 100_000])


def test_smc_simulation_reproduces_fig_11_and_12() -> None:
    without, with_ = simulate(False), simulate(True)
    late = without.t >= 5
    assert 3.0 < np.abs(without.error_mm).max() < 4.5  # paper: about 3.8 mm
    assert np.mean(without.error_mm[late]) > 2.5  # a standing error (paper: above 3)
    assert np.abs(with_.error_mm).max() < np.abs(without.error_mm).max() / 2
    assert np.abs(with_.error_mm[late]).max() < 0.2  # paper: swings about 0 by ~0.12 mm
    offset = np.mean(with_.d_estimate[late] - with_.disturbance[late])
    assert offset == pytest.approx(3.0, abs=0.1)  # delta f + delta G = 2 + 1


@pytest.mark.parametrize("method", ["lsq", "ga"])
def test_identification_recovers_the_papers_parameters(method: str) -> None:
    speed, torque = synthetic(points=50, noise=2.0, seed=3)
    fit = identify(speed, torque, method, population=200, generations=300, seed=1)
    truth = np.array(PAPER_FRICTION.as_list())
    got = np.array(fit.model.as_list())
    for k in (0, 1, 4, 5):  # Coulomb and static levels
        assert got[k] == pytest.approx(truth[k], rel=0.05)
    for k in (3, 7):  # Stribeck speeds
        assert got[k] == pytest.approx(truth[k], rel=0.15)
    assert fit.rms_error < 3.0  # at the noise level (2.0)
    grid = np.linspace(-3000, 3000, 601)
    assert np.max(np.abs(model_torque(fit.model, grid) - model_torque(PAPER_FRICTION, grid))) < 6


def test_bad_friction_data_is_one_clear_error(tmp_path) -> None:
    data = tmp_path / "friction.csv"
    data.write_text("speed,torque\n100,150\n200,oops\n")
    with pytest.raises(ConfigError, match=r"friction.csv:3"):
        read_csv(data)
    with pytest.raises(ConfigError, match="cannot read"):
        read_csv(tmp_path / "missing.csv")
    data.write_text("speed,torque\n100,150\n200,160\n")
    speed, torque = read_csv(data)
    with pytest.raises(ConfigError, match="at least 4 speeds"):
        identify(speed, torque)
