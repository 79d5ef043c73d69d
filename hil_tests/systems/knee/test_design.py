"""Where the profile's sets and weights come from (docs/knee.md), and the knee estimate's
verdict row judging them: on the normative cycle, with the firmware's own inference, the row
fails for the bench's old output sets and measures what the derived ones do."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from bench.systems.knee.estimate import add_estimate
from bench.verdict import Verdict
from firmware_emulators.firmware.knee import design, fuzzy, profile
from firmware_emulators.plant import gait
from firmware_emulators.plant.knee import geometry


def test_the_levels_spread_evenly_over_the_walking_knee_and_sit_on_the_stroke_by_eq1():
    knee = [max(0.0, gait.fourier(gait.KNEE_FIT, k / 2000)) for k in range(2000)]
    levels = design.knee_levels_deg()
    assert levels[0] == pytest.approx(max(knee), abs=0.05)
    assert levels[-1] == pytest.approx(min(knee), abs=0.05)
    assert np.diff(levels) == pytest.approx([np.diff(levels)[0]] * 4)
    assert design.output_sets().peaks_mm == pytest.approx([geometry.stroke_mm(k) for k in levels])


def squared_error(section: int, w: float) -> float:
    cycle, sets = design.normative_cycle(), design.output_sets()
    total = 0.0
    for left, right, knee, stance in zip(cycle.hip_left, cycle.hip_right, cycle.knee,
                                         cycle.stance, strict=True):
        if design.section(left) == section:
            centre = sets.centre_of_area(fuzzy.fire(left, right, "stance" if stance else "swing"))
            total += (w * centre - geometry.stroke_mm(knee)) ** 2
    return total


@pytest.mark.parametrize("section", range(len(design.PAPER_WEIGHTS)))
def test_each_weight_is_the_papers_value_that_fits_its_section_best(section):
    chosen = design.weights()[section]
    assert chosen in design.PAPER_WEIGHTS
    errors = {w: squared_error(section, w) for w in design.PAPER_WEIGHTS}
    if not any(errors.values()):  # a section the gait never enters keeps 1
        assert chosen == 1.0
    else:
        assert errors[chosen] == min(errors.values()), errors


def test_above_the_tables_the_stance_knee_follows_the_hip_one_for_one():
    at_top = profile.infer(40.0, 42.0, "stance")
    higher = profile.infer(70.0, 72.0, "stance")
    assert higher.knee_deg == pytest.approx(at_top.knee_deg + 30.0)
    assert higher.stroke_mm == pytest.approx(geometry.stroke_mm(at_top.knee_deg + 30.0))
    # in swing the rules' open shoulder holds: one foot on the ground is not a seat
    assert profile.infer(70.0, 72.0, "swing").knee_deg == pytest.approx(
        profile.infer(40.0, 42.0, "swing").knee_deg)


def old_profile(left: float, right: float, phase: str) -> float:
    """The bench's first sets, written out again: triangles at 0, 30 .. 120 mm, 30 mm
    half-width, on a 0..120 mm grid, and weights 0.5 .. 1.0 rising with the left hip."""
    grid = np.arange(0.0, 121.0)
    f = np.zeros_like(grid)
    for firing in fuzzy.fire(left, right, phase):
        if firing.output is not None:
            peak = 30.0 * fuzzy.OUTPUTS.index(firing.output)
            set_ = np.maximum(0.0, 1 - np.abs(grid - peak) / 30)
            f = np.maximum(f, np.minimum(firing.strength, set_))
    return (0.5 + 0.1 * design.section(left)) * float(f @ grid / f.sum())


def estimate_rows(stroke_of) -> dict[str, object]:
    """The verdict's estimate rows for four seconds of the normative walk at 90 steps/min,
    sampled every 1 ms, with the true phase choosing the table."""
    t = np.arange(0, 4000) / 1000
    phase = (t / (120 / 90)) % 1.0
    hips = [(gait.fourier(gait.HIP_FIT, p), gait.fourier(gait.HIP_FIT, (p + 0.5) % 1))
            for p in phase]
    stance = phase < gait.STANCE_FRACTION
    strokes = [stroke_of(left, right, "stance" if s else "swing")
               for (left, right), s in zip(hips, stance, strict=True)]
    command = SimpleNamespace(timestamps=t, signals={"StrokeReference": np.array(strokes)})
    truth = {"t": t, "wearer_knee": np.maximum(0.0, [gait.fourier(gait.KNEE_FIT, p)
                                                      for p in phase]),
             "left_stance": stance.astype(float)}
    verdict = Verdict("estimate", {})
    add_estimate(verdict, command, truth)
    return {m.name: m for m in verdict.measurements}


def test_the_estimate_row_fails_for_the_old_sets_and_the_derived_ones_cut_the_error():
    old = estimate_rows(old_profile)
    new = estimate_rows(lambda *args: profile.infer(*args).stroke_mm)
    for phase in ("swing", "stance"):
        rms = f"knee estimate error in {phase} (rms)"
        assert old[rms].passed is False, old[rms]
        assert new[rms].value < 0.8 * old[rms].value
    # the limit is a fifth of the knee's range (about 54 deg), the same for old and new
    assert new["knee estimate error in swing (rms)"].high == pytest.approx(
        0.2 * (design.knee_levels_deg()[0] - design.knee_levels_deg()[-1]), rel=0.01)
    # what the derived sets do on the normative cycle: close in swing; in stance Table 2's
    # M at mid-stance (left hip 10, right 20 deg) asks for ~32 deg while the knee is nearly
    # straight (docs/knee.md): the row fails, and says so
    assert new["knee estimate error in swing (rms)"].passed
    assert new["knee estimate error in stance (rms)"].passed is False
    assert new["knee estimate error in stance (max)"].passed
