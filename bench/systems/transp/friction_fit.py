"""Fit TRANSP's friction model, Eq. 7 made odd in speed,

    tau_f(w) = sign(w) (tau_C + (tau_S - tau_C) exp(-(w / w_S)^2)) + sigma w,

to (speed, mean friction torque) pairs with SciPy's bounded least squares, from several
Stribeck speeds (the problem is not convex in w_S), and say how well each parameter is
determined: its standard error from the fit's Jacobian. Speeds far above w_S leave tau_S and
w_S undetermined (the exponential is zero there); the errors show it instead of hiding it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bench.errors import ConfigError
from firmware_emulators.stribeck import one_side

NAMES = ("tau_C", "tau_S", "w_S", "sigma")
LOW = np.array([0.0, 0.0, 1e-4, 0.0])
HIGH = np.array([50.0, 50.0, 1.0, 50.0])


@dataclass(frozen=True)
class Eq7Fit:
    params: tuple[float, float, float, float]  # tau_C, tau_S, w_S, sigma (Table 1's order)
    stderr: tuple[float, float, float, float]
    rms_error: float


def model(params: np.ndarray, speed: np.ndarray) -> np.ndarray:
    tau_c, tau_s, w_s, sigma = params
    return one_side(np.array([tau_c, tau_s, sigma, w_s]), speed)


def fit_eq7(speed: np.ndarray, friction: np.ndarray) -> Eq7Fit:
    speed, friction = np.asarray(speed, float), np.asarray(friction, float)
    if speed.shape != friction.shape or speed.ndim != 1 or len(speed) < 5:
        raise ConfigError("need at least 5 (speed, friction) pairs of equal length to fit Eq. 7")
    from scipy.optimize import least_squares  # here: not at every command's start-up

    best = None
    for w_s in (0.003, 0.01, 0.03, 0.1):
        level = float(np.median(np.abs(friction)))
        start = np.clip(np.array([level, level, w_s, 1.0]), LOW, HIGH)
        found = least_squares(lambda p: model(p, speed) - friction, start, bounds=(LOW, HIGH),
                              method="trf")
        if best is None or found.cost < best.cost:
            best = found
    assert best is not None
    residual = best.fun
    dof = max(1, len(speed) - 4)
    variance = float(residual @ residual) / dof
    try:
        covariance = np.linalg.pinv(best.jac.T @ best.jac) * variance
        stderr = np.sqrt(np.clip(np.diag(covariance), 0, None))
    except np.linalg.LinAlgError:
        stderr = np.full(4, np.inf)
    p = tuple(float(v) for v in best.x)
    return Eq7Fit(p, tuple(float(v) for v in stderr),  # type: ignore[arg-type]
                  float(np.sqrt(np.mean(residual**2))))
