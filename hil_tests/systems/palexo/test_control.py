"""The PALExo control laws, the friction model and its identification, and the SEM, without
processes: the numbers the scenarios rest on."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import brentq

from bench.errors import ConfigError
from bench.systems.palexo import smc_sim
from bench.systems.palexo.friction_fit import identify, model_torque, read_csv, synthetic
from bench.systems.palexo.smc_sim import simulate
from firmware_emulators.firmware.palexo.control import (
    Nominal,
    SlidingMode,
    SmcGains,
    friction_compensation,
)
from firmware_emulators.firmware.palexo.force_control import (
    REFERENCE_SPEED_RESOLUTION,
    ChainForceControl,
)
from firmware_emulators.firmware.palexo.identify import SpeedSchedule
from firmware_emulators.plant.palexo import params as P
from firmware_emulators.plant.palexo import physics
from firmware_emulators.stribeck import PAPER_FRICTION, perturbed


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
    assert physics.sem_force(physics.sem_compression(force)) == pytest.approx(force, abs=1e-9)


def test_sem_has_three_stiffness_levels() -> None:
    slopes = [(physics.sem_force(q + 1e-4) - physics.sem_force(q)) / 1e-4
              for q in (0.002, 0.007, 0.02)]
    assert slopes == pytest.approx([5_000, 10_000, 100_000])


@pytest.mark.parametrize("c", [8.0, 12.0, 20.0])
@pytest.mark.parametrize("delta", [0.0, smc_sim.WITH.delta, 0.007, 0.02])
def test_smc_simulation_keeps_the_papers_claims_whatever_c_and_delta(
        monkeypatch: pytest.MonkeyPatch, c: float, delta: float) -> None:
    """The paper gives neither c nor Eq. 34's boundary layer; Eq. 25 runs with sgn(s), as
    printed. Over a range of both: with the observer the standing error is gone, the error
    swings less, and once the observer has learnt the model's errors (delta f + delta G, which
    its estimate sits above d(t) by) the error is smaller everywhere. Its whole-run maximum is
    in its first 0.2 s, while it learns: larger than Eq. 25's for every layer (sgn(s) with
    M eta + d1 = 3.2 N has the authority over the 3 N at once), so the paper's "smaller max
    error" is not what this model shows (palexo-smc-sim fails that row)."""
    monkeypatch.setattr(smc_sim, "WITHOUT", replace(smc_sim.WITHOUT, c=c))
    monkeypatch.setattr(smc_sim, "WITH", replace(smc_sim.WITH, c=c, delta=delta))
    without, with_ = simulate(False), simulate(True)
    late = without.t >= 5
    assert np.mean(without.error_mm[late]) > 0.05  # a standing error
    assert abs(np.mean(with_.error_mm[late])) < 0.05 * np.mean(without.error_mm[late])
    assert np.ptp(with_.error_mm[late]) < np.ptp(without.error_mm[late])
    settled = without.t >= 1
    assert np.abs(with_.error_mm[settled]).max() < 0.7 * np.abs(without.error_mm[settled]).max()
    assert with_.t[np.argmax(np.abs(with_.error_mm))] < 0.2
    if delta > 0:
        assert np.abs(with_.error_mm).max() > np.abs(without.error_mm).max()
    offset = np.mean(with_.d_estimate[late] - with_.disturbance[late])
    assert offset == pytest.approx(3.0, abs=0.1)  # delta f + delta G = 2 + 1


@pytest.mark.parametrize("c", [8.0, 12.0, 20.0])
@pytest.mark.parametrize("delta", [0.002, 0.007, 0.02])
def test_a_boundary_layer_on_eq25_is_what_leaves_its_standing_error(
        monkeypatch: pytest.MonkeyPatch, c: float, delta: float) -> None:
    """The mechanism: inside a layer the switching term is proportional to s, so the model's
    errors (3 N) are held by a standing s* where M k s* + (M eta + d1) s*/(s* + delta) = 3,
    and e = s*/c. The paper's "above 3, about 3.5 mm" is what such a layer gives (c = 8,
    delta = 0.007: 3.7 mm); with sgn(s) the error stays under 0.25 mm."""
    monkeypatch.setattr(smc_sim, "WITHOUT", replace(smc_sim.WITHOUT, c=c, delta=delta))
    run = simulate(False)
    g, mass = smc_sim.WITHOUT, smc_sim.NOMINAL.mass
    d1 = (g.d_upper - g.d_lower) / 2
    s = brentq(lambda s: mass * g.k * s + (mass * g.eta + d1) * s / (s + delta) - 3.0, 0, 1)
    assert np.mean(run.error_mm[run.t >= 5]) == pytest.approx(1000 * s / c, rel=0.05)
    monkeypatch.setattr(smc_sim, "WITHOUT", replace(smc_sim.WITHOUT, c=c, delta=0.0))
    assert np.abs(simulate(False).error_mm).max() < 0.1 * 1000 * s / c + 0.25


def test_eq34s_layer_is_the_thinnest_that_does_not_chatter() -> None:
    """Inside the layer the sampled s shrinks by (1 - lam T) a period: at the derived delta
    lam T = 1 (s reaches zero in one period, the boundary), above it s never changes sign, at a
    third of it s flips every period."""
    def flips(delta: float) -> float:
        law = smc_sim.SlidingMode(smc_sim.NOMINAL, replace(smc_sim.WITH, delta=delta), False)
        s = 1e-4
        signs = []
        for _ in range(50):  # s' = -(eta + d1/M) sat(s) - k s, held for a period
            g = law.gains
            sat = law.switching(s)
            s -= ((g.eta + (g.d_upper - g.d_lower) / 2 / law.nominal.mass) * sat
                  + g.k * s) * smc_sim.CONTROL_DT
            signs.append(np.sign(s))
        return float(np.mean(np.diff(signs) != 0))

    assert flips(1.2 * smc_sim.WITH.delta) == 0
    assert flips(smc_sim.WITH.delta / 3) > 0.9


def test_the_switching_term_works_against_any_bounded_disturbance() -> None:
    """Eq. 24 corrected: with ``d_c = d2 + d1 sgn(s)``, ``s (d - d_c) <= 0`` for every
    ``d_L <= d <= d_U``: the law's switching part has the sign of s and the size
    ``M eta + d1`` (the paper's ``d2 - d1 sgn(s)`` would give ``M eta - d1``)."""
    gains = SmcGains(c=10.0, eta=2.0, k=5.0, d_lower=-3.0, d_upper=5.0)
    nominal = Nominal(1.5, 0.0, 0.0, 0.0)
    law = SlidingMode(nominal, gains, observer=False)
    d1, d2 = 4.0, 1.0
    for s in (-0.2, 0.2):  # e = 0, e' = s: u = M (c e' + eta sgn s + k s) + d2 + d1 sgn s
        u = law.step(0.001, 0.0, s, 0.0, 0.0)
        linear = nominal.mass * (gains.c * s + gains.k * s) + d2
        assert u - linear == pytest.approx(math.copysign(nominal.mass * gains.eta + d1, s))
        for d in np.linspace(gains.d_lower, gains.d_upper, 9):
            assert s * (d - (d2 + d1 * math.copysign(1, s))) <= 0


def test_friction_compensation_follows_the_reference_speed() -> None:
    """Eq. 36 at x_d' = x' + e' (not the rod's own speed, zero at a reversal); below one ADC
    code per cycle the direction is unknown and the compensation fades out."""
    chain = ChainForceControl("smc", "identified", PAPER_FRICTION)
    edge = REFERENCE_SPEED_RESOLUTION
    assert chain.friction(0.0) == 0.0
    assert chain.friction(edge / 2) == pytest.approx(chain.friction(edge) / 2)
    assert chain.friction(0.05) == pytest.approx(
        PAPER_FRICTION(P.rpm(0.05)) * P.NEWTON_PER_FRICTION_UNIT)
    assert chain.friction(-0.05) < 0
    assert ChainForceControl("smc", "none").friction(0.05) == 0.0


def test_the_plants_friction_is_a_unit_of_the_papers_not_the_paper_itself() -> None:
    truth, paper = P.TRUE_FRICTION.as_list(), PAPER_FRICTION.as_list()
    ratios = [t / p for t, p in zip(truth, paper, strict=True)]
    assert all(abs(r - 1) <= P.FRICTION_SPREAD for r in ratios)
    assert max(abs(r - 1) for r in ratios) > 0.05  # it does differ
    assert perturbed(PAPER_FRICTION, 0.1, P.FRICTION_UNIT_SEED) == P.TRUE_FRICTION  # seeded
    # The torque unit from the motor and the screw: 0.1 % of 1.273 N m, 10 mm lead, 90 %.
    assert pytest.approx(0.720, abs=5e-4) == P.NEWTON_PER_FRICTION_UNIT


def test_the_identification_schedule_is_the_papers() -> None:
    schedule = SpeedSchedule()
    speeds = sorted(schedule.speeds_rpm)
    assert len(speeds) == 50 and speeds[0] == -3000 and speeds[-1] == 3000
    assert sum(schedule.speeds_rpm) == 0  # each forward run has its way back
    assert schedule.speed_rpm(schedule.start_cycles - 1) is None
    assert schedule.speed_rpm(schedule.start_cycles) == 120.0
    assert schedule.speed_rpm(schedule.cycles) is None
    longest = max(abs(rpm) for rpm in speeds) / 60 * P.LEAD_M * schedule.segment_cycles * 0.004
    assert longest < P.STROKE[1] - P.STROKE[0] - 0.02  # no end stop reached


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
