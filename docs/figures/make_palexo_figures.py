"""Run every PALExo experiment on the bench and draw its curves, so docs/palexo.md can show
instead of tell. Writes ``docs/figures/palexo_*.png`` and ``palexo_results.json`` (the
numbers quoted in the fidelity table)::

    pip install -e '.[docs]' && python docs/figures/make_palexo_figures.py

About 15 network runs of 6 s of bus time each; a few minutes on two cores.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from bench.scenarios.network import Setup, run_network
from bench.scenarios.palexo import decode_run, sem_forces
from bench.scenarios.smc_sim import simulate

OUT = Path(__file__).resolve().parent
DURATION = 6.0


def network(setup: Setup) -> tuple[object, dict]:
    with tempfile.TemporaryDirectory() as tmp:
        run = run_network(setup, Path(tmp))
        _, decoded = decode_run(run)
        return run, decoded


def swing_and_friction(results: dict) -> None:
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for ax, (motion, mode, key, values) in zip(axes, (
            ("swing", "swing_following", "controller", ("pid", "smc", "smc-dob")),
            ("friction", "friction_test", "compensation", ("none", "constant", "identified"))),
            strict=True):
        for value in values:
            kwargs = {"controller": value} if key == "controller" else {
                "controller": "pid", "compensation": value}
            _, decoded = network(Setup(motion, mode, duration_s=DURATION, **kwargs))
            t, forces = sem_forces(decoded)
            ax.plot(t, forces[0], label=value, lw=1)
            results[f"{motion}/{value}"] = {
                "peak_abs_N": float(np.abs(forces).max()), "min_N": float(forces[0].min()),
                "max_N": float(forces[0].max())}
        ax.set_ylabel("SEM force, left front (N)")
        ax.set_title(f"palexo-{motion} --{key} ...")
        ax.legend(loc="upper right")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("bus time (s)")
    fig.tight_layout()
    fig.savefig(OUT / "palexo_swing_friction.png", dpi=110)


def squat_and_walk(results: dict) -> None:
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for load in (0.0, 25.0, 45.0, 66.0):
        run, _ = network(Setup("squat", "squat", load=load, duration_s=DURATION))
        t, scale = run.truth["t"], run.truth["scale_kg"]
        axes[0].plot(t, scale, label=f"{load:g} kg", lw=1)
        keep = (t >= 1.0) & (t < 5.0)
        results[f"squat/{load:g}"] = {"scale_mean_kg": float(scale[keep].mean())}
    axes[0].set_ylabel("scale under the wearer (kg)")
    axes[0].set_title("palexo-squat --load ...")
    for load in (0.0, 25.0, 45.0):
        run, _ = network(Setup("walk", "walk", load=load, duration_s=DURATION + 1.2))
        t, foot = run.truth["t"], run.truth["right_foot_kg"]
        axes[1].plot(t, foot, label=f"{load:g} kg", lw=1)
        on = (t >= 1.0) & (run.truth["right_on_ground"] > 0)
        results[f"walk/{load:g}"] = {"right_foot_stance_mean_kg": float(foot[on].mean())}
    axes[1].set_ylabel("right foot pressure (kg)")
    axes[1].set_title("palexo-walk --load ...")
    axes[1].set_xlabel("bus time (s)")
    for ax in axes:
        ax.legend(loc="upper right")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "palexo_squat_walk.png", dpi=110)


def smc(results: dict) -> None:
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for observer in (False, True):
        r = simulate(observer)
        label = "SMC + DOB" if observer else "SMC"
        axes[0].plot(r.t, r.error_mm, label=label)
        if observer:
            axes[1].plot(r.t, r.d_estimate, label="observed d_e")
            axes[1].plot(r.t, r.disturbance, label="injected d(t)")
        results[f"smc-sim/{label}"] = {"max_error_mm": float(np.abs(r.error_mm).max())}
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
    squat_and_walk(results)
    (OUT / "palexo_results.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
