"""The knee-estimate row on made-up runs whose errors are known exactly: what it measures
(the window, the phases, rms, max and mean) and where its limits sit."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from bench.systems.knee.estimate import add_estimate, knee_estimate
from bench.verdict import Verdict
from firmware_emulators.plant.knee import geometry


def made_up(error_swing: float, error_stance: float, before: float = 40.0,
            leaves_s: float = 0.0003):
    """Three seconds at 1 kHz: the knee ramps 0..60 deg; swing in the first half of the
    measured window, stance after; each frame leaves 0.3 ms after its ISR's start. Before the
    settling second the estimate is ``before`` deg off (never measured)."""
    isr = np.arange(3000) / 1000
    knee = 20.0 * isr
    stance = isr >= 2.0
    error = np.where(stance, error_stance, error_swing)
    error[isr < 1.0] = before
    command = SimpleNamespace(timestamps=isr + leaves_s, signals={
        "StrokeReference": np.array([geometry.stroke_mm(k + e)
                                     for k, e in zip(knee, error, strict=True)])})
    return command, {"t": isr, "wearer_knee": knee, "left_stance": stance.astype(float)}


def test_rms_max_and_mean_per_phase_inside_the_window():
    got = knee_estimate(*made_up(3.0, -5.0))
    assert got["knee_range"] == pytest.approx(39.98)  # 20..59.98 deg: from the first second
    assert (got["swing_rms"], got["swing_max"], got["swing_mean"]) == pytest.approx(
        (3.0, 3.0, 3.0), abs=1e-9)
    assert (got["stance_rms"], got["stance_max"], got["stance_mean"]) == pytest.approx(
        (5.0, 5.0, -5.0), abs=1e-9)


def test_a_frame_on_its_isrs_start_is_measured_against_that_instant():
    # frames stamped exactly on the ISR's start: the first at 1.000 s is inside the window
    # (the knee's range starts at 20.0 deg) and each is judged against its own instant
    got = knee_estimate(*made_up(3.0, -5.0, leaves_s=0.0))
    assert got["knee_range"] == pytest.approx(39.98, abs=1e-9)
    assert got["swing_max"] == pytest.approx(3.0, abs=1e-9)
    assert got["stance_max"] == pytest.approx(5.0, abs=1e-9)


def test_mixed_errors_give_their_rms_not_their_mean():
    command, truth = made_up(0.0, 0.0)
    error = np.where(np.arange(len(truth["t"])) % 2 == 0, 4.0, -2.0)
    command.signals["StrokeReference"] = np.array(
        [geometry.stroke_mm(k + e) for k, e in zip(truth["wearer_knee"], error, strict=True)])
    got = knee_estimate(command, truth)
    assert got["swing_rms"] == pytest.approx(np.sqrt(10.0), abs=1e-9)
    assert got["swing_max"] == pytest.approx(4.0, abs=1e-9)
    assert got["swing_mean"] == pytest.approx(1.0, abs=1e-9)


def test_a_motion_in_stance_throughout_has_no_swing_rows():
    command, truth = made_up(2.0, 2.0)
    truth["left_stance"] = np.ones_like(truth["t"])
    verdict = Verdict("estimate", {})
    add_estimate(verdict, command, truth)
    assert [m.name for m in verdict.measurements] == [
        "knee estimate error in stance (rms)", "knee estimate error in stance (max)"]


@pytest.mark.parametrize(("error", "rms_passes", "max_passes"), [
    (7.9, True, True), (8.1, False, True), (19.9, False, True), (20.1, False, False)])
def test_the_limits_are_a_fifth_and_a_half_of_the_knees_range(error, rms_passes, max_passes):
    verdict = Verdict("estimate", {})
    add_estimate(verdict, *made_up(error, error), prefix="x: ")
    rows = {m.name: m for m in verdict.measurements}
    scale = 39.98
    for phase in ("swing", "stance"):
        rms, peak = rows[f"x: knee estimate error in {phase} (rms)"], rows[
            f"x: knee estimate error in {phase} (max)"]
        assert (rms.low, rms.high) == pytest.approx((0.0, 0.2 * scale))
        assert (peak.low, peak.high) == pytest.approx((0.0, 0.5 * scale))
        assert (rms.passed, peak.passed) == (rms_passes, max_passes)
