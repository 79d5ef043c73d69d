"""TRANSP's friction identification (Table 1) as a HIL scenario: through the emulated joints
only, what the strain gauges and the drivers' monitors report, never the plant's own
friction (the host program is :mod:`bench.systems.transp.identify`)."""

from __future__ import annotations

import numpy as np

from bench.errors import ConfigError
from bench.systems.request import RunRequest
from bench.systems.transp import measures as M
from bench.systems.transp.identify import SEGMENT_S
from bench.systems.transp.identify import duration_s as needed
from bench.systems.transp.scenarios import add_timing, finish, run_recorded
from bench.systems.transp.system import TranspSetup
from bench.verdict import Verdict
from firmware_emulators.firmware.transp.network import NODES
from firmware_emulators.plant.transp.exo_model import TABLE1

HELD = 0.25  # a segment whose measured mean speed is within 25 % of its ramp's held its speed
CONFIDENCE_SE = 3.0  # Table 1's value must lie within 3 standard errors of the fit


def friction(request: RunRequest) -> Verdict:
    """Table 1 identified through the emulated joints: the exoskeleton on its test stand,
    every joint driven along ramps at 9 speeds over 0..1 rad/s both ways, friction = the
    driver's motor torque - the strain gauges' torque (segment means), Eq. 7 fitted per joint
    (both legs) with ``scipy.optimize.least_squares`` on the segments that held their speed,
    side by side with Table 1."""
    from bench.systems.transp.friction_fit import NAMES, fit_eq7  # SciPy: only when it runs

    duration_s = request.duration_s
    if duration_s is not None and abs(duration_s - needed()) > 1e-9:
        raise ConfigError(f"transp-friction: --duration {duration_s:g}: the identification's "
                          f"schedule sets it ({needed():g} s: 9 speeds, both ways, "
                          f"{SEGMENT_S:g} s each); leave --duration out")
    setup = TranspSetup("transparent", seed=request.seed, duration_s=needed(),
                        clock=request.clock, motion="stand")
    run, session = run_recorded(setup, request)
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
    add_timing(verdict, run)
    return finish(verdict, run, session)
