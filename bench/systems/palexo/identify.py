"""``palexo-identify``: the PALExo friction identification through the emulated cylinder, as
the paper did it (§III.D): the master drives the rig's cylinder in speed mode at 50 constant
speeds between -3000 and 3000 r/min (``firmware/palexo/identify.py``), and the host, from the
bus log alone, takes for each speed the mean motor current over the constant-speed part of the
stroke (its second half), turns it into the drivers' torque units and fits Eq. 36 by least
squares and by the genetic algorithm.

The plant's true friction (Eq. 42 moved by up to +-10 % per parameter, ``params.py``) is only
used afterwards, to say how far the fit is from it. The fitted parameters are what the master
compensates with in ``palexo-friction --compensation identified`` and the other PALExo
scenarios: the committed ``bench/systems/palexo/identified.json`` is this scenario's
result, written by ``hil-bench run palexo-identify --write-parameters
bench/systems/palexo/identified.json`` (a test checks that it is what the scenario gives).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from bench.errors import ConfigError
from bench.systems.palexo.friction_fit import Fit, identify, model_torque
from bench.systems.palexo.system import Run, Setup
from bench.units import NS_PER_S
from bench.verdict import Verdict
from firmware_emulators.firmware.palexo.identify import SpeedSchedule
from firmware_emulators.firmware.palexo.network import CYCLE_NS, LINES
from firmware_emulators.plant.palexo import params as P
from firmware_emulators.stribeck import Stribeck

MOTOR = "MotorL1"
GA_POPULATION, GA_GENERATIONS = 200, 400  # the paper's 1000 x 50000 is settable in identify


def duration_s() -> float:
    return SpeedSchedule().cycles * CYCLE_NS / NS_PER_S + 0.1


def segment_means(decoded: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(commanded rpm, measured mean rpm, mean torque units) per constant-speed segment, from
    the master's commands and the driver's status on the bus."""
    command = decoded[f"MotorCommand_{MOTOR}"]
    status = decoded[f"MotorStatus_{MOTOR}"]
    in_speed = np.asarray(command.signals["ControlMode"]) == 1  # raw: 1 is "speed"
    speed_cmd = np.asarray(command.signals["SpeedCommand"], dtype=float)
    value = np.where(in_speed, np.nan_to_num(speed_cmd), np.nan)
    edges = np.flatnonzero(np.diff(value) != 0) + 1  # nan != nan: every rest frame an edge
    commanded, measured, torque = [], [], []
    for start, end in zip(np.r_[0, edges], np.r_[edges, len(value)], strict=True):
        if not in_speed[start] or end - start < 10:
            continue
        t0, t1 = command.timestamps[start], command.timestamps[end - 1]
        keep = (status.timestamps >= (t0 + t1) / 2) & (status.timestamps <= t1)
        commanded.append(P.rpm(value[start] / 1000))
        measured.append(P.rpm(np.mean(status.signals["Speed"][keep]) / 1000))
        torque.append(np.mean(status.signals["Current"][keep]) * P.FORCE_PER_AMP
                      / P.NEWTON_PER_FRICTION_UNIT)
    return np.array(commanded), np.array(measured), np.array(torque)


def fits(speed: np.ndarray, torque: np.ndarray, seed: int) -> dict[str, Fit]:
    return {method: identify(speed, torque, method, GA_POPULATION, GA_GENERATIONS, seed)
            for method in ("lsq", "ga")}


def model_error(fit: Fit, truth: Stribeck = P.TRUE_FRICTION) -> float:
    """The largest difference between the fit and the plant's true friction (Eq. 36 without
    the ripple along the stroke) over the identified range, relative to the true value."""
    grid = np.linspace(-3000, 3000, 1201)
    grid = grid[np.abs(grid) >= SpeedSchedule().speeds_rpm[0]]
    true = model_torque(truth, grid)
    return float(np.max(np.abs(model_torque(fit.model, grid) - true) / np.abs(true)))


def write_parameters(path: Path, result: dict[str, Fit]) -> None:
    body: dict[str, object] = {method: fit.model.as_list() for method, fit in result.items()}
    body["note"] = ("Eq. 36 fitted by hil-bench run palexo-identify (seed 1): the master's "
                    "friction model. Regenerate with --write-parameters.")
    try:
        path.write_text(json.dumps(body, indent=1) + "\n")
    except OSError as exc:
        raise ConfigError(f"cannot write {path}: {exc.strerror}") from None


def add_results(verdict: Verdict, run: Run, decoded: dict[str, Any],
                write: Path | None) -> None:
    commanded, measured, torque = segment_means(decoded[LINES["L"]])
    verdict.add("constant-speed segments measured", len(commanded), "", 50, 50,
                note="the paper: 50 speeds between -3000 and 3000 r/min")
    verdict.add("worst mean speed off its command", float(np.max(np.abs(
        measured - commanded) / np.abs(commanded))) * 100, "%",
                note="the velocity loop against the friction's ripple; the fit uses the "
                     "measured mean speed")
    result = fits(measured, torque, run.setup.seed)
    for method, fit in result.items():
        verdict.add(f"{method}: J = 1/2 sum e^2", fit.objective, "",
                    note="Eq. 39 on the bench's measurements (the paper: 298.666 on its own)")
        verdict.add(f"{method}: largest error against the plant's true friction",
                    100 * model_error(fit), "%",
                    note="over +-120..3000 r/min, against Eq. 36 without the +-5 % ripple "
                         "along the stroke")
    verdict.add("GA's J over least squares' J", result["ga"].objective
                / result["lsq"].objective, "", 1.0 - 1e-9, 1.1,
                note="the paper's GA finds the least-squares optimum (within 10 %)")
    lsq = result["lsq"].model.as_list()
    for name, got, true in zip(("Fc+", "Fs+", "alpha+", "Vs+", "Fc-", "Fs-", "alpha-", "Vs-"),
                               lsq, P.TRUE_FRICTION.as_list(), strict=True):
        verdict.add(f"lsq {name} (true {true:.4g})", got, "", note="identified")
    if write is not None:
        write_parameters(write, result)


def setup(seed: int, clock: str) -> Setup:
    return Setup("identify", "identify", "pid", "none", duration_s=duration_s(), seed=seed,
                 clock=clock)
