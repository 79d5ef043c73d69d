"""The PALExo plant's physics (``physics.py``, in C), without processes: each part of the model
does what docs/palexo.md says, against oracles written here from the description."""

from __future__ import annotations

import dataclasses
import math

import pytest

from firmware_emulators.plant.palexo import motions as M
from firmware_emulators.plant.palexo import params as P
from firmware_emulators.plant.palexo import physics
from firmware_emulators.plant.palexo.plant import PalexoPlant
from firmware_emulators.stribeck import PAPER_FRICTION


def rod(plant: PalexoPlant, motor: str = "MotorL1") -> tuple[float, float, float]:
    sensors = plant.sensors()
    return tuple(sensors[f"{motor}.{what}"] for what in ("position", "speed", "current"))


def breakaway_amps(x: float) -> float:
    """The current whose force equals the positive breakaway friction at ``x``."""
    ripple = 1 + P.FRICTION_RIPPLE * math.sin(2 * math.pi * x / P.FRICTION_RIPPLE_PERIOD)
    return P.TRUE_FRICTION.fs_pos * P.NEWTON_PER_FRICTION_UNIT * ripple / P.FORCE_PER_AMP


def test_the_rod_sticks_below_its_breakaway_friction_and_moves_above_it() -> None:
    """Karnopp: on the rig with the SEM's end free (``identify``), a current just under the
    breakaway force leaves the rod at rest; just over, it moves outwards."""
    stuck = PalexoPlant("identify")
    x0 = rod(stuck)[0]
    below = 0.95 * breakaway_amps(x0)
    for _ in range(200):
        stuck.advance(0.001, [below, 0.0, 0.0, 0.0])
    assert rod(stuck)[:2] == (x0, 0.0)
    moving = PalexoPlant("identify")
    for _ in range(200):
        moving.advance(0.001, [1.05 * breakaway_amps(x0), 0.0, 0.0, 0.0])
    x, v, _ = rod(moving)
    assert x > x0 and v > 0


def test_the_current_loop_is_first_order_and_the_ends_stop_the_rod() -> None:
    plant = PalexoPlant("identify")
    plant.advance(0.001, [10.0, 0.0, 0.0, 0.0])  # one time constant
    assert rod(plant)[2] == pytest.approx(10.0 * (1 - math.exp(-1)), rel=1e-12)
    plant.advance(0.001, [50.0, 0.0, 0.0, 0.0])  # limited to the DBC's 20 A
    assert rod(plant)[2] < P.CURRENT_LIMIT
    for _ in range(3000):
        plant.advance(0.001, [20.0, 0.0, 0.0, 0.0])
    assert rod(plant)[:2] == (P.STROKE[1], 0.0)


def test_a_chain_length_is_the_distance_between_its_anchors() -> None:
    hip, knee, ankle = 20.0, 35.0, 10.0
    h, k = math.radians(hip), math.radians(knee)
    ax = P.THIGH * math.sin(h) + P.SHANK * math.sin(h - k)
    ay = -(P.THIGH * math.cos(h) + P.SHANK * math.cos(h - k))
    foot = math.radians(hip - knee + ankle)
    for (tx, ty), (sx, sy), (extension, inclination) in zip(
            P.TOP_ANCHORS, P.SHOE_ANCHORS, physics.chains(hip, knee, ankle), strict=True):
        bx = ax + sx * math.cos(foot) - sy * math.sin(foot)
        by = ay + sx * math.sin(foot) + sy * math.cos(foot)
        assert extension + P.CHAIN_FIXED_LENGTH == pytest.approx(math.dist((bx, by), (tx, ty)))
        assert inclination == pytest.approx(math.atan2(bx - tx, ty - by))


def test_the_squats_upper_body_acceleration_is_its_hips_height_twice_differentiated() -> None:
    def height(t: float) -> float:
        return (P.THIGH + P.SHANK) * math.cos(math.radians(physics.pose_at("squat", t).left.hip))

    step = 1e-3
    for t in (0.3, 0.9, 1.4):
        second = (height(t + step) - 2 * height(t) + height(t - step)) / step ** 2
        assert physics.pose_at("squat", t).upper_accel == pytest.approx(second, rel=1e-3)


def test_walking_legs_are_half_a_cycle_apart_and_stand_sixty_percent() -> None:
    samples = [physics.pose_at("walk", k * M.GAIT_S / 1000) for k in range(1000)]
    on_ground = sum(p.left.on_ground for p in samples) / len(samples)
    assert on_ground == pytest.approx(M.STANCE_FRACTION, abs=0.002)
    half, now = physics.pose_at("walk", 0.2 + M.GAIT_S / 2).right, physics.pose_at("walk", 0.2).left
    assert dataclasses.astuple(half) == pytest.approx(dataclasses.astuple(now))


def test_sensors_start_relaxed_and_the_truth_has_a_row_per_step() -> None:
    plant = PalexoPlant("squat", load_kg=25.0)
    sensors = plant.sensors()
    assert tuple(sensors) == physics.SENSORS
    assert sensors["InfoL.sem1"] == pytest.approx(1.5)  # the rheostat's relaxed middle
    for _ in range(5):
        plant.advance(0.001, [0.0] * 4)
    truth = plant.truth
    assert tuple(truth) == physics.TRUTH and len(truth["t"]) == 5
    assert truth["t"][-1] == pytest.approx(0.005)
    # standing in the squat's first instant, nothing carried: the wearer bears it all
    assert truth["human_force"][0] == pytest.approx(
        (P.EXO_UPPER_MASS + 25.0) * (P.G + physics.pose_at("squat", 0.001).upper_accel),
        rel=0.05)


def test_the_cylinders_friction_is_the_firmwares_eq_36() -> None:
    """One implementation: the compensation's model and the plant's are the same C."""
    assert PAPER_FRICTION(300.0) == pytest.approx(
        (146.551 + (87.302 - 146.551) * math.exp(-((300 / 451.965) ** 2))) + 0.0253 * 300)


def test_bad_calls_are_one_clear_error() -> None:
    plant = PalexoPlant("walk")
    with pytest.raises(ValueError, match="four"):
        plant.advance(0.001, [0.0] * 3)
    with pytest.raises(ValueError, match="substeps"):
        plant.advance(1.0, [0.0] * 4)
    with pytest.raises(TypeError, match="constants"):
        physics._physics.configure(g=9.81)
    assert physics.sem_force(0.006) == pytest.approx(0.005 * 5000 + 0.001 * 10000)
