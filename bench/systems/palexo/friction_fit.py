"""Fit the asymmetric Stribeck model of Eq. 36 to (speed, mean torque) pairs.

Two methods, same objective ``J = 1/2 sum e_i^2`` (Eq. 39) and the paper's search ranges
(Fc, Fs in [0, 300], alpha in [0, 1], Vs in [0, 1000]):

- ``lsq`` (default): SciPy's bounded least squares (trust region reflective), started from
  several points, since the Stribeck speed makes the problem non-convex;
- ``ga``: the paper's genetic algorithm: random sampling selection proportional to fitness
  ``Cmax - J`` keeping the best individual (Eq. 40), uniform crossover with probability 0.9,
  Gaussian mutation with probability ``Pm(g) = 0.1 - 0.099 g / G`` (Eq. 41). The paper ran
  1000 x 50000; the defaults here are smaller (the fit converges long before) and settable.

Each direction's four parameters only see that direction's data, so the 8-parameter problem is
solved as two independent 4-parameter ones.
"""

from __future__ import annotations

import csv
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bench.errors import ConfigError
from firmware_emulators.stribeck import PAPER_FRICTION, Stribeck, one_side

LOW = np.array([0.0, 0.0, 0.0, 1e-6])
HIGH = np.array([300.0, 300.0, 1.0, 1000.0])


@dataclass
class Fit:
    model: Stribeck
    objective: float  # J = 1/2 sum e^2
    rms_error: float
    seconds: float
    method: str


def model_torque(model: Stribeck, speed: np.ndarray) -> np.ndarray:
    p = np.array(model.as_list()).reshape(2, 4)
    return np.where(speed > 0, one_side(p[0], speed), np.where(
        speed < 0, one_side(p[1], speed), 0.0)).reshape(speed.shape)


def synthetic(points: int = 50, noise: float = 2.0, seed: int = 0,
              model: Stribeck = PAPER_FRICTION) -> tuple[np.ndarray, np.ndarray]:
    """The paper's experiment in numbers: ``points`` speeds over -3000..3000 r/min (zero
    excluded), the mean torque per speed from ``model`` plus Gaussian noise."""
    half = points // 2
    speed = np.concatenate([-np.linspace(3000, 60, half),
                            np.linspace(60, 3000, points - half)])
    torque = model_torque(model, speed)
    return speed, torque + np.random.default_rng(seed).normal(0, noise, speed.shape)


def _split(speed: np.ndarray, torque: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    sides = [(speed[speed > 0], torque[speed > 0]), (speed[speed < 0], torque[speed < 0])]
    for s, _ in sides:
        if len(s) < 4:
            raise ConfigError("need at least 4 speeds in each direction to fit 4 parameters")
    return sides


def _lsq_side(speed: np.ndarray, torque: np.ndarray) -> np.ndarray:
    from scipy.optimize import least_squares  # here: SciPy's import (~0.3 s) would be every
    # hil-bench command's start-up (the scenario registry imports this module)

    best = None
    for vs in (50.0, 200.0, 500.0, 900.0):
        start = np.array([np.median(np.abs(torque)), np.abs(torque).min(), 0.01, vs])
        start = np.clip(start, LOW, HIGH)
        fit = least_squares(lambda p: one_side(p, speed) - torque, start,
                            bounds=(LOW, HIGH), method="trf")
        if best is None or fit.cost < best.cost:
            best = fit
    assert best is not None
    return np.asarray(best.x)


def _ga_side(speed: np.ndarray, torque: np.ndarray, population: int, generations: int,
             rng: np.random.Generator) -> np.ndarray:
    span = HIGH - LOW
    pop = LOW + rng.random((population, 4)) * span
    best, best_j = pop[0].copy(), np.inf
    for g in range(generations):
        j = 0.5 * np.sum((one_side(pop, speed) - torque) ** 2, axis=1)  # Eq. 39
        k = int(np.argmin(j))
        if j[k] < best_j:
            best, best_j = pop[k].copy(), float(j[k])
        fitness = j.max() - j  # Eq. 40
        total = fitness.sum()
        p = fitness / total if total > 0 else None
        parents = pop[rng.choice(population, size=population, p=p)]
        mates = parents[rng.permutation(population)]
        cross = (rng.random(population) < 0.9)[:, None] & (rng.random((population, 4)) < 0.5)
        children = np.where(cross, mates, parents)  # uniform crossover
        pm = 0.1 - (0.1 - 0.001) * g / generations  # Eq. 41
        mutate = rng.random((population, 4)) < pm
        sigma = span * 0.1 * (1 - g / generations) + span * 1e-3
        children = np.where(mutate, children + rng.normal(0, 1, children.shape) * sigma,
                            children)
        pop = np.clip(children, LOW, HIGH)
        pop[0] = best  # the optimal individual is preserved
    return best


def identify(speed: np.ndarray, torque: np.ndarray, method: str = "lsq",
             population: int = 200, generations: int = 400, seed: int = 0) -> Fit:
    speed, torque = np.asarray(speed, float), np.asarray(torque, float)
    if speed.shape != torque.shape or speed.ndim != 1:
        raise ConfigError("speed and torque must be equal-length 1-D sequences")
    started = time.perf_counter()
    rng = np.random.default_rng(seed)
    if method == "lsq":
        params = [_lsq_side(s, t) for s, t in _split(speed, torque)]
    elif method == "ga":
        params = [_ga_side(s, t, population, generations, rng) for s, t in
                  _split(speed, torque)]
    else:
        raise ConfigError(f"unknown method {method!r}: lsq or ga")
    seconds = time.perf_counter() - started
    model = Stribeck(*[float(v) for v in np.concatenate(params)])
    error = model_torque(model, speed) - torque
    return Fit(model, float(0.5 * np.sum(error ** 2)), float(np.sqrt(np.mean(error ** 2))),
               seconds, method)


def read_csv(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Rows of ``speed, torque`` (comment lines and a header row are skipped); one clear
    error for bad rows."""
    speeds, torques = [], []
    first = True
    try:
        with open(path, newline="") as handle:
            for number, row in enumerate(csv.reader(handle), start=1):
                if not row or row[0].strip().startswith("#"):
                    continue
                header, first = first, False
                try:
                    speed, torque = float(row[0]), float(row[1])
                except (ValueError, IndexError):
                    if header:
                        continue  # a header
                    raise ConfigError(f"{path}:{number}: expected 'speed, torque', got "
                                      f"{','.join(row)!r}") from None
                speeds.append(speed)
                torques.append(torque)
    except OSError as exc:
        raise ConfigError(f"cannot read {path}: {exc.strerror}") from None
    return np.array(speeds), np.array(torques)
