"""The TRANSP experiments (TRANSP §III) as HIL scenarios over the TRANSP network: walking
with the exoskeleton unpowered or transparent, the comparison over five subjects with the
paper's statistics, the step up/down test and the friction identification. Limits express
the paper's claims in kind (orderings, ratios); the paper's own numbers sit in the notes, and
docs/transparent.md puts them side by side with the bench's.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from bench.decode.logs import frames_by_line
from bench.errors import ConfigError
from bench.record.spec import RecordSpec
from bench.scenarios import transp_measures as M
from bench.scenarios.transp_system import TranspRun, TranspSetup, run_transp
from bench.scenarios.transp_timing import add_realtime, add_transp_timing
from bench.verdict import Verdict
from firmware_emulators.firmware.transp.network import LINE
from firmware_emulators.plant.transp import params as P
from firmware_emulators.plant.transp.motions import StepUp

if TYPE_CHECKING:
    from bench.record.session import RecordingSession

PAPER = {  # TRANSP §III, N m: hip, knee, ankle
    "rms_exo_off": (7.8, 6.7, 4.2), "rms_transparent": (2.0, 2.1, 2.5),
    "peak_exo_off": (13.8, 16.1, 9.6), "peak_transparent": (3.8, 4.1, 6.5),
    "actuator_peak": (12.7, 28.2, 9.4),
}
WELL_BELOW = 0.5  # hip and knee: the paper's ratios are 0.26 and 0.31
STRIDES_NEEDED = 3.2  # one settles, then at least one whole stride between two heel strikes


def check_walk(name: str, setup: TranspSetup) -> None:
    """One clear error before anything runs, instead of measurements with nothing to
    measure."""
    shortest = STRIDES_NEEDED * setup.stride_s
    if setup.duration_s < shortest:
        raise ConfigError(f"{name}: --duration {setup.duration_s:g}: give at least "
                          f"{shortest:.1f} s at {setup.speed_m_s:g} m/s (a stride lasts "
                          f"{setup.stride_s:.2f} s: the first settles, then whole strides are "
                          "measured)")


def _run(setup: TranspSetup, workdir: Path, progress: bool, record: RecordSpec | None,
         socket: Path | None) -> tuple[TranspRun, RecordingSession | None]:
    from bench.scenarios.transp_record import open_session

    session = open_session(record, setup)
    try:
        return run_transp(setup, workdir, progress, session, socket=socket), session
    except BaseException:
        if session is not None:
            session.close()
        raise


def interaction_of(run: TranspRun) -> tuple[dict[str, dict[str, float]], dict[str, float]]:
    mask = M.whole_strides(run.truth, run.setup.stride_s)
    return M.interaction(run.truth, mask), M.gait_deviation(run.truth, mask)


def measure_run(verdict: Verdict, run: TranspRun) -> dict[str, Any]:
    """The measures every TRANSP walk makes (information; the claims are checked by the
    caller against a reference run)."""
    stats, deviation = interaction_of(run)
    mode = run.setup.mode.replace("-", "_")
    for k, joint in enumerate(M.JOINTS):
        paper = PAPER.get(f"rms_{mode}")
        verdict.add(f"rms_tau_hri_{joint}_Nm", stats[joint]["rms"], "N m",
                    note=f"{joint}: RMS of the interaction torque over whole strides, both "
                         "legs" + (f"; paper {paper[k]:g}" if paper else ""))
        paper = PAPER.get(f"peak_{mode}")
        verdict.add(f"peak_tau_hri_{joint}_Nm", stats[joint]["peak"], "N m",
                    note=f"{joint}: peak |tau_HRI|" + (f"; paper {paper[k]:g}" if paper else ""))
    if run.setup.mode == "transparent":
        for k, joint in enumerate(M.JOINTS):
            verdict.add(f"actuator torque peak, {joint}", stats[joint]["actuator_peak"], "N m",
                        note=f"p95 {stats[joint]['actuator_p95']:.1f} N m; the 8 A limit is "
                             f"47.2 N m; paper: up to {PAPER['actuator_peak'][k]:g}")
    for joint in M.JOINTS:
        verdict.add(f"wearer's {joint}: RMS from the free gait", deviation[joint], "deg",
                    note="the wearer's angle against the normative curve at its phase")
    if run.setup.mode != "no-exo":
        errors = M.estimate_error(run.truth, run.control, run.setup.stride_s)
        verdict.add("host's tau_HRI estimate: RMS error (hip, knee, ankle mean)",
                    sum(errors.values()) / 3, "N m",
                    note="tau_sensor - tau_dyn against the cuffs' torque; " + ", ".join(
                        f"{j} {v:.2f}" for j, v in errors.items()))
        verdict.add("host cycles late (a node reported twice before the last came)",
                    float(run.control["late"]), "", 0, 0)
    frames = frames_by_line(Path(run.log_path), [LINE])[LINE]
    add_transp_timing(verdict, frames, run)
    add_realtime(verdict, run)
    return {"stats": stats, "deviation": deviation}


def add_claims(verdict: Verdict, powered: dict[str, Any], off: dict[str, Any]) -> None:
    """TRANSP's claim in kind: transparent well below exo-off on hip and knee, below it on the
    ankle, the ankle reduced least; the peaks lower too; the walk bent less."""
    ratios = {j: powered["stats"][j]["rms"] / off["stats"][j]["rms"] for j in M.JOINTS}
    paper = {j: t / o for j, t, o in zip(M.JOINTS, PAPER["rms_transparent"],
                                         PAPER["rms_exo_off"], strict=True)}
    for joint in M.JOINTS:
        verdict.add(f"RMS tau_HRI transparent / exo-off, {joint}", ratios[joint], "", 0,
                    1.0 if joint == "ankle" else WELL_BELOW,
                    note=f"paper {paper[joint]:.2f}; exo-off {off['stats'][joint]['rms']:.2f} "
                         "N m, same wearer and seed")
    verdict.add("ankle's ratio over the largest of hip's and knee's",
                ratios["ankle"] / max(ratios["hip"], ratios["knee"]), "", 1.0,
                note="the paper's ankle is reduced least (0.60 against 0.26, 0.31)")
    for k, joint in enumerate(M.JOINTS):
        verdict.add(f"peak tau_HRI transparent / exo-off, {joint}",
                    powered["stats"][joint]["peak"] / off["stats"][joint]["peak"], "", 0, 1.0,
                    note=f"paper {PAPER['peak_transparent'][k]:g} / {PAPER['peak_exo_off'][k]:g}")
    for joint in M.JOINTS:
        verdict.add(f"wearer's {joint} bent from the free gait: transparent / exo-off",
                    powered["deviation"][joint] / off["deviation"][joint], "", 0, 1.0,
                    note="a transparent device leaves the walk closer to the wearer's own")


def finish(verdict: Verdict, run: TranspRun, session: RecordingSession | None) -> Verdict:
    if session is not None:
        from bench.scenarios.transp_record import record_end

        try:
            record_end(session, run, verdict)
        finally:
            session.close()
    return verdict


def walk(workdir: Path, mode: str = "transparent", speed: float = 0.5, subject: int = 0,
         rate: int = 500, duration_s: float = 8.0, seed: int = 1, clock: str = "virtual",
         progress: bool = False, record: RecordSpec | None = None,
         socket: Path | None = None, variant: dict[str, Any] | None = None) -> Verdict:
    """Walking with the exoskeleton in ``mode``; transparent is judged against an exo-off run
    of the same wearer and seed beside it."""
    setup = replace(TranspSetup(mode, speed, subject, seed, rate, duration_s, clock),
                    **(variant or {}))
    check_walk("transp-walk", setup)
    run, session = _run(setup, workdir, progress, record, socket)
    verdict = Verdict("transp-walk", {"mode": mode, "speed": speed, "subject": subject,
                                      "rate": rate},
                      bus_s=duration_s, wall_s=run.wall_s + run.startup_s)
    measured = measure_run(verdict, run)
    if mode == "transparent":
        where = workdir / "exo-off"
        where.mkdir(exist_ok=True)
        off = run_transp(replace(setup, mode="exo-off", clock="virtual"), where)
        stats, deviation = interaction_of(off)
        add_claims(verdict, measured, {"stats": stats, "deviation": deviation})
        verdict.wall_s += off.wall_s + off.startup_s
    return finish(verdict, run, session)


SUBJECTS = 5  # the paper's five (72.2 +- 12.1 kg, 1.76 +- 0.04 m), drawn with the seed
SIGNIFICANCE = 0.05


def compare(workdir: Path, speed: float = 0.5, duration_s: float = 8.0, seed: int = 1,
            clock: str = "virtual", progress: bool = False, record: RecordSpec | None = None,
            socket: Path | None = None) -> Verdict:
    """Both modes over five subjects drawn from the paper's anthropometrics: per joint the
    mean +- sd of the RMS interaction torque, the ratio of the means, a paired t-test of
    transparent against exo-off (one-sided: lower) and a Shapiro-Wilk test of the paired
    differences, as the paper reports its statistics (SciPy)."""
    from scipy import stats as S

    del record, socket, progress
    check_walk("transp-compare", TranspSetup(speed_m_s=speed, duration_s=duration_s))
    verdict = Verdict("transp-compare", {"speed": speed}, bus_s=2 * SUBJECTS * duration_s)
    rms: dict[str, dict[str, list[float]]] = {m: {j: [] for j in M.JOINTS}
                                              for m in ("exo-off", "transparent")}
    for number in range(1, SUBJECTS + 1):
        for mode in rms:
            where = workdir / f"{mode}-{number}"
            where.mkdir(exist_ok=True)
            run = run_transp(TranspSetup(mode, speed, number, seed, duration_s=duration_s,
                                         clock=clock), where)
            verdict.wall_s += run.wall_s + run.startup_s
            found, _ = interaction_of(run)
            for joint in M.JOINTS:
                rms[mode][joint].append(found[joint]["rms"])
    people = [P.subject(n, seed) for n in range(1, SUBJECTS + 1)]
    verdict.add("subjects' mass (mean)", sum(p.mass_kg for p in people) / SUBJECTS, "kg",
                note="paper 72.2 +- 12.1 kg; " + ", ".join(f"{p.mass_kg:.0f}" for p in people))
    verdict.add("subjects' height (mean)", sum(p.height_m for p in people) / SUBJECTS, "m",
                note="paper 1.76 +- 0.04 m; " + ", ".join(f"{p.height_m:.2f}" for p in people))
    paper = {j: t / o for j, t, o in zip(M.JOINTS, PAPER["rms_transparent"],
                                         PAPER["rms_exo_off"], strict=True)}
    ratios = {}
    for k, joint in enumerate(M.JOINTS):
        off, powered = np.array(rms["exo-off"][joint]), np.array(rms["transparent"][joint])
        for mode, values in (("exo-off", off), ("transparent", powered)):
            verdict.add(f"rms_tau_hri_{joint}_Nm, {mode} (mean of {SUBJECTS})", values.mean(),
                        "N m", note=f"sd {values.std(ddof=1):.2f}; paper "
                                    f"{PAPER['rms_' + mode.replace('-', '_')][k]:g}")
        ratios[joint] = powered.mean() / off.mean()
        verdict.add(f"{joint}: transparent / exo-off (means)", ratios[joint], "", 0,
                    1.0 if joint == "ankle" else WELL_BELOW, note=f"paper {paper[joint]:.2f}")
        test = S.ttest_rel(powered, off, alternative="less")
        verdict.add(f"{joint}: paired t-test, transparent < exo-off (p)", test.pvalue, "", 0,
                    SIGNIFICANCE, note=f"t = {test.statistic:.2f}, {SUBJECTS - 1} dof")
        normal = S.shapiro(powered - off)
        verdict.add(f"{joint}: Shapiro-Wilk of the differences (p)", normal.pvalue, "",
                    note=f"W = {normal.statistic:.3f}; p > {SIGNIFICANCE:g}: no evidence against "
                         "normality, the t-test's assumption (five subjects say little)")
    verdict.add("ankle's ratio over the largest of hip's and knee's",
                ratios["ankle"] / max(ratios["hip"], ratios["knee"]), "", 1.0,
                note="the paper's ankle is reduced least")
    return verdict


PAPER_STEP_PEAK = (5.0, 5.0, 3.0)  # TRANSP §III: max interaction torque in the step test, N m


def step_peaks(run: TranspRun) -> dict[str, float]:
    """The lifted (left) leg's peak |tau_HRI| per joint, from the first lift on."""
    keep = run.truth["t"] >= StepUp.REST_S
    return {joint: float(np.abs(run.truth[f"left_{joint}_hri"][keep]).max())
            for joint in M.JOINTS}


def step(workdir: Path, duration_s: float = 4.0, seed: int = 1, clock: str = "virtual",
         progress: bool = False, record: RecordSpec | None = None,
         socket: Path | None = None) -> Verdict:
    """The step up/down test: the left leg lifted to about 90 / 90 / 20 deg in 1.5 s and
    lowered, transparent, against the same test with the motors unpowered."""
    if duration_s < StepUp.CYCLE_S:
        raise ConfigError(f"transp-step: --duration {duration_s:g}: give at least "
                          f"{StepUp.CYCLE_S:g} s (one lift and lowering, with the rests)")
    setup = TranspSetup("transparent", seed=seed, duration_s=duration_s, clock=clock,
                        motion="step")
    run, session = _run(setup, workdir, progress, record, socket)
    verdict = Verdict("transp-step", {}, bus_s=duration_s, wall_s=run.wall_s + run.startup_s)
    where = workdir / "exo-off"
    where.mkdir(exist_ok=True)
    off = run_transp(replace(setup, mode="exo-off", clock="virtual"), where)
    verdict.wall_s += off.wall_s + off.startup_s
    powered, unpowered = step_peaks(run), step_peaks(off)
    for joint, paper in zip(M.JOINTS, (90, 90, 20), strict=True):
        verdict.add(f"wearer's {joint} at the top of the lift",
                    float(np.degrees(np.abs(run.truth[f"left_{joint}_q_h"]).max())), "deg",
                    note=f"reached in {StepUp.MOVE_S:g} s; paper: about {paper} deg")
    for k, joint in enumerate(M.JOINTS):
        verdict.add(f"peak_tau_hri_{joint}_Nm", powered[joint], "N m",
                    note=f"{joint}, transparent; paper: about {PAPER_STEP_PEAK[k]:g} N m; "
                         f"exo-off {unpowered[joint]:.1f} N m")
    for joint in M.JOINTS:
        verdict.add(f"peak tau_HRI transparent / exo-off, {joint}",
                    powered[joint] / unpowered[joint], "", 0, 1.0,
                    note="the device is less felt when transparent, in the fastest move too")
    verdict.add("ankle's peak over the smaller of hip's and knee's",
                powered["ankle"] / min(powered["hip"], powered["knee"]), "", 0, 1.0,
                note="paper: 3 N m at the ankle against 5 at hip and knee")
    verdict.add("host cycles late (a node reported twice before the last came)",
                float(run.control["late"]), "", 0, 0)
    frames = frames_by_line(Path(run.log_path), [LINE])[LINE]
    add_transp_timing(verdict, frames, run)
    add_realtime(verdict, run)
    return finish(verdict, run, session)


HELD = 0.25  # a segment whose measured mean speed is within 25 % of its ramp's held its speed
CONFIDENCE_SE = 3.0  # Table 1's value must lie within 3 standard errors of the fit


def friction(workdir: Path, duration_s: float = 18.6, seed: int = 1, clock: str = "virtual",
             progress: bool = False, record: RecordSpec | None = None,
             socket: Path | None = None) -> Verdict:
    """Table 1 identified through the emulated joints: the exoskeleton on its test stand,
    every joint driven along ramps at 9 speeds over 0..1 rad/s both ways, friction = the
    driver's motor torque - the strain gauges' torque (segment means), Eq. 7 fitted per joint
    (both legs) with ``scipy.optimize.least_squares`` on the segments that held their speed,
    side by side with Table 1."""
    from bench.contract.exo_model import TABLE1
    from bench.friction.eq7 import NAMES, fit_eq7
    from bench.scenarios.transp_identify import SEGMENT_S
    from bench.scenarios.transp_identify import duration_s as needed
    from firmware_emulators.firmware.transp.network import NODES

    if abs(duration_s - needed()) > 1e-9:
        raise ConfigError(f"transp-friction: --duration {duration_s:g}: the identification's "
                          f"schedule sets it ({needed():g} s: 9 speeds, both ways, "
                          f"{SEGMENT_S:g} s each); leave --duration out")
    setup = TranspSetup("transparent", seed=seed, duration_s=needed(), clock=clock,
                        motion="stand")
    run, session = _run(setup, workdir, progress, record, socket)
    verdict = Verdict("transp-friction", {}, bus_s=setup.duration_s,
                      wall_s=run.wall_s + run.startup_s)
    table = run.control
    for joint in M.JOINTS:
        rows = np.isin(table["node"], [NODES.index(f"{joint.title()}{leg}")
                                       for leg in ("Left", "Right")])
        speed, measured = table["speed"][rows], table["measured_speed"][rows]
        held = np.abs(measured - speed) <= HELD * np.abs(speed)
        fit = fit_eq7(speed[held], table["friction"][rows][held])
        verdict.add(f"{joint}: segments that held their speed", float(held.sum()), "", 12,
                    note=f"of {len(speed)}; the slowest stick and slip (the Stribeck dip "
                         "below 0.05 rad/s), their mean is not Eq. 7 at the ramp's speed")
        verdict.add(f"{joint}: fit RMS residual", fit.rms_error, "N m")
        for k, name in enumerate(NAMES):
            value, error, truth = fit.params[k], fit.stderr[k], TABLE1[joint][k]
            unit = {"w_S": "rad/s", "sigma": "N m s/rad"}.get(name, "N m")
            verdict.add(f"{joint}: identified {name}", value, unit,
                        note=f"+- {error:.3g} (standard error); Table 1: {truth:g}")
            if name in ("tau_C", "sigma"):
                verdict.add(f"{joint}: {name} - Table 1, in standard errors",
                            (value - truth) / error if error > 0 else float("inf"), "",
                            -CONFIDENCE_SE, CONFIDENCE_SE,
                            note=f"{value:.3g} against {truth:g} "
                                 f"({100 * (value / truth - 1):+.0f} %)")
    frames = frames_by_line(Path(run.log_path), [LINE])[LINE]
    add_transp_timing(verdict, frames, run)
    return finish(verdict, run, session)
