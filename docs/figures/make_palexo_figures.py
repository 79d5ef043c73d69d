"""Run every PALExo experiment on the bench and draw its curves, so docs/palexo.md can show
instead of tell. Writes ``docs/figures/palexo_*.png`` and ``palexo_results.json`` (the
numbers quoted in the fidelity table)::

    pip install -e '.[docs]' && python docs/figures/make_palexo_figures.py

About 25 network runs at each scenario's default length; several minutes on two cores. The
numbers are the scenarios' own (the same functions ``hil-bench run`` calls, the same seed).
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from bench.scenarios.registry import SCENARIOS
from bench.systems.palexo import identify as palexo_identify
from bench.systems.palexo import scenarios as palexo
from bench.systems.palexo.friction_fit import model_torque
from bench.systems.palexo.scenarios import current_ripple, decode_run, sem_forces
from bench.systems.palexo.smc_sim import simulate
from bench.systems.palexo.system import Setup, identified_friction, run_network
from bench.systems.request import RunRequest
from firmware_emulators.firmware.palexo.force_control import DISTURBANCE_BOUND_N
from firmware_emulators.firmware.palexo.network import LINES
from firmware_emulators.plant.palexo import params as P
from firmware_emulators.stribeck import PAPER_FRICTION, Stribeck

OUT = Path(__file__).resolve().parent


def default_s(name: str) -> float:
    return SCENARIOS[name].duration_s


def network(setup: Setup) -> tuple[object, dict]:
    with tempfile.TemporaryDirectory() as tmp:
        run = run_network(setup, Path(tmp))
        _, decoded = decode_run(run)
        return run, decoded


def value(verdict: object, name: str) -> float:
    return float(verdict.get(name).value)  # type: ignore[attr-defined]


def swing_and_friction(results: dict) -> None:
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for law in ("pid", "smc", "smc-dob"):
        _, decoded = network(Setup("swing", "swing_following", law,
                                   duration_s=default_s("palexo-swing")))
        t, forces = sem_forces(decoded)
        axes[0].plot(t, forces[0], label=law, lw=1)
        status = decoded[LINES["L"]]["MotorStatus_MotorL1"]
        keep = status.timestamps >= 1.0
        axes[1].plot(status.timestamps[keep], status.signals["Current"][keep], label=law, lw=0.7)
        results[f"swing/{law}"] = {
            "peak_abs_N": float(np.abs(forces).max()), "min_N": float(forces[0].min()),
            "max_N": float(forces[0].max()), "rms_N": float(np.sqrt(np.mean(forces ** 2))),
            "current_jitter_A": current_ripple(decoded)}
    axes[0].set_ylabel("SEM force, left front (N)")
    axes[0].set_title("palexo-swing --controller ...")
    axes[1].set_ylabel("motor current, left front (A)")
    axes[1].set_title("the same runs: what each law puts on the motor")
    for mode in ("none", "constant", "identified"):
        _, decoded = network(Setup("friction", "friction_test", "pid", mode,
                                   duration_s=default_s("palexo-friction")))
        t, forces = sem_forces(decoded)
        axes[2].plot(t, forces[0], label=mode, lw=1)
        results[f"friction/{mode}"] = {"peak_abs_N": float(np.abs(forces[0]).max())}
    axes[2].set_ylabel("SEM force, left front (N)")
    axes[2].set_title("palexo-friction --compensation ...")
    axes[-1].set_xlabel("bus time (s)")
    for ax in axes:
        ax.legend(loc="upper right")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "palexo_swing_friction.png", dpi=110)


def switching_gain(results: dict) -> None:
    """What the swing result of Eq. 25 depends on: its switching bound, against Eq. 34's."""
    bounds = (2.0, 5.0, 10.0, DISTURBANCE_BOUND_N, 40.0)
    rows = []
    for bound in bounds:
        _, decoded = network(Setup("swing", "swing_following", "smc",
                                   duration_s=default_s("palexo-swing"),
                                   node_params=(("Master", "switching_bound", str(bound)),)))
        _, forces = sem_forces(decoded)
        rows.append((float(np.abs(forces).max()), float(np.sqrt(np.mean(forces ** 2))),
                     current_ripple(decoded)))
    results["swing/smc-by-switching-bound"] = {f"{b:g}": r for b, r in zip(bounds, rows,
                                                                          strict=True)}
    dob = results["swing/smc-dob"]
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.6))
    for ax, k, key, label in zip(axes, range(3), ("peak_abs_N", "rms_N", "current_jitter_A"),
                                 ("peak |SEM force| (N)", "rms SEM force (N)",
                                  "current jitter (A rms)"), strict=True):
        ax.plot(bounds, [r[k] for r in rows], "o-", label="SMC (Eq. 25, sgn)")
        ax.axhline(dob[key], color="C2", ls="--", label="SMC + DOB (Eq. 34)")
        ax.axvline(DISTURBANCE_BOUND_N, color="grey", lw=0.8)
        ax.set_xlabel("switching bound d_U = -d_L (N)")
        ax.set_title(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("palexo-swing --controller smc, the master's switching bound varied "
                 "(grey: the default, Eq. 23's bound)", fontsize=9)
    fig.tight_layout()
    fig.savefig(OUT / "palexo_switching_gain.png", dpi=110)


def identification(results: dict) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run = run_network(palexo_identify.setup(1, "virtual"), Path(tmp))
        _, decoded = decode_run(run)
    _, speed, torque = palexo_identify.segment_means(decoded[LINES["L"]])
    fitted = Stribeck(*(identified_friction() or PAPER_FRICTION.as_list()))
    grid = np.linspace(-3000, 3000, 601)
    grid = grid[grid != 0]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(grid, model_torque(P.TRUE_FRICTION, grid), color="k", lw=1.5,
            label="the plant's true friction (Eq. 36, without the ripple)")
    ax.plot(grid, model_torque(PAPER_FRICTION, grid), ":", label="the paper's Eq. 42")
    ax.plot(grid, model_torque(fitted, grid), "--", label="identified (least squares)")
    ax.plot(speed, torque, "o", ms=4, label="mean torque per speed, measured on the bus")
    ax.set_xlabel("motor speed (r/min)")
    ax.set_ylabel("friction (torque units)")
    ax.set_title("hil-bench run palexo-identify")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "palexo_identify.png", dpi=110)
    results["identify"] = {"speeds": len(speed), "lsq": fitted.as_list()}


def squat_and_walk(results: dict) -> None:
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for load in (0.0, 25.0, 45.0, 66.0):
        run, _ = network(Setup("squat", "squat", load=load,
                               duration_s=default_s("palexo-squat")))
        t, scale = run.truth["t"], run.truth["scale_kg"]  # type: ignore[attr-defined]
        axes[0].plot(t, scale, label=f"{load:g} kg", lw=1)
    axes[0].set_ylabel("scale under the wearer (kg)")
    axes[0].set_title("palexo-squat --load ...")
    for load in (0.0, 25.0, 45.0):
        run, _ = network(Setup("walk", "walk", load=load, duration_s=default_s("palexo-walk")))
        t, foot = run.truth["t"], run.truth["right_foot_kg"]  # type: ignore[attr-defined]
        axes[1].plot(t, foot, label=f"{load:g} kg", lw=1)
    axes[1].set_ylabel("right foot pressure (kg)")
    axes[1].set_title("palexo-walk --load ...")
    axes[1].set_xlabel("bus time (s)")
    for ax in axes:
        ax.legend(loc="upper right")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "palexo_squat_walk.png", dpi=110)
    with tempfile.TemporaryDirectory() as tmp:  # the numbers: the scenarios' verdicts
        for load in (0.0, 25.0, 45.0, 66.0):
            (Path(tmp) / f"s{load}").mkdir()
            verdict = palexo.squat(RunRequest(Path(tmp) / f"s{load}"), load)
            results[f"squat/{load:g}"] = {
                "scale_mean_kg": value(verdict, "scale reading (mean)"),
                "without_exoskeleton_kg": value(
                    verdict, "scale reading without the exoskeleton (mean)")}
        for load in (0.0, 25.0, 45.0):
            (Path(tmp) / f"w{load}").mkdir()
            verdict = palexo.walk(RunRequest(Path(tmp) / f"w{load}"), load)
            results[f"walk/{load:g}"] = {"right_foot_stance_mean_kg": value(
                verdict, "right foot pressure in stance (mean)"), "jolt_kg": value(
                verdict, "jolt at stance/swing switching")}


def smc(results: dict) -> None:
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for observer in (False, True):
        r = simulate(observer)
        label = "SMC + DOB" if observer else "SMC"
        late = r.error_mm[r.t >= 5]
        axes[0].plot(r.t, r.error_mm, label=label)
        if observer:
            axes[1].plot(r.t, r.d_estimate, label="observed d_e")
            axes[1].plot(r.t, r.disturbance, label="injected d(t)")
        results[f"smc-sim/{label}"] = {"max_error_mm": float(np.abs(r.error_mm).max()),
                                       "steady_mean_mm": float(late.mean()),
                                       "steady_amplitude_mm": float(np.ptp(late) / 2)}
    axes[0].set_ylabel("tracking error (mm)")
    axes[1].set_ylabel("disturbance (N)")
    axes[1].set_xlabel("t (s)")
    for ax in axes:
        ax.legend()
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "palexo_smc_sim.png", dpi=110)


def main() -> None:
    results: dict = {}
    smc(results)
    swing_and_friction(results)
    switching_gain(results)
    identification(results)
    squat_and_walk(results)
    (OUT / "palexo_results.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
