"""The judging of a run with faults (``bench.scenarios.fault_reactions``) on bus traffic made
up here, so that each rule is seen to fail: a reaction after its deadline or never, another
board's period off beyond its WCRT bound, a fault ridden through that triggers a reaction, and
a run of two faults judged with both in view (the README's KNEE example, run for real, last)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bench.bus.fault_spec import parse_fault
from bench.scenarios.fault_reactions import (
    Reaction,
    add_reactions,
    first_missed_frame,
    shown_at,
    triggered,
)
from bench.verdict import Verdict

CYCLE_S = 0.01
END_S = 3.0
# board A supervises board B: it flags B lost within 3 cycles of B's first missed frame
FLAGS_B = Reaction("A flags B as lost", frozenset({"B"}), "L", "AStatus", "Lost", 1.0,
                   3 * CYCLE_S, "3 cycles of supervision")
SENT_BY = {"A": [("L", "AStatus")], "B": [("L", "BCommand")]}
LINES = {"A": ("L",), "B": ("L",)}


@dataclass
class Frames:
    timestamps: np.ndarray
    signals: dict[str, np.ndarray]


def traffic(lost_from: float | None = None, lost_until: float = END_S,
            b_silent: tuple[float, float] | None = None) -> dict[str, dict[str, Frames]]:
    """A's status every cycle (``Lost`` 1 from ``lost_from`` to ``lost_until``), B's command
    every cycle but while ``b_silent``."""
    t = np.arange(1, round(END_S / CYCLE_S)) * CYCLE_S
    lost = np.zeros_like(t)
    if lost_from is not None:
        lost[(t >= lost_from - 1e-9) & (t < lost_until)] = 1.0
    b = t if b_silent is None else t[(t < b_silent[0]) | (t >= b_silent[1])]
    return {"L": {"AStatus": Frames(t, {"Lost": lost}), "BCommand": Frames(b, {})}}


def report(a_period_max_ms: float = 10.0) -> dict[str, Any]:
    entry = {"cycle_ms": 10.0, "period_min_ms": 10.0, "wcrt_bound_us": 100.0}
    return {"lines": {"L": {"messages": {"AStatus": {**entry, "period_max_ms": a_period_max_ms},
                                         "BCommand": {**entry, "period_max_ms": 10.0}}}}}


def judged(decoded: dict[str, dict[str, Frames]], *faults: str,
           a_period_max_ms: float = 10.0) -> Verdict:
    verdict = Verdict("made-up", {}, bus_s=END_S, report=report(a_period_max_ms))
    add_reactions(verdict, decoded, [parse_fault(f) for f in faults], (FLAGS_B,), SENT_BY,
                  CYCLE_S, LINES)
    return verdict


def row(verdict: Verdict, ending: str) -> Any:
    return next(m for m in verdict.measurements if m.name.endswith(ending))


@pytest.mark.parametrize(("flagged_at", "passed"), [
    (1.03, True),   # B's first missed frame is due at 1.01: 2 cycles later
    (1.05, False),  # 4 cycles: late
    (None, False),  # never
])
def test_a_reaction_passes_by_its_deadline_only(flagged_at: float | None, passed: bool) -> None:
    verdict = judged(traffic(flagged_at, b_silent=(1.005, 1.5)), "silent:B@1+0.5")
    reaction = row(verdict, "A flags B as lost")
    assert reaction.passed is passed
    if flagged_at is not None:
        assert reaction.value == pytest.approx((flagged_at - 1.01) / CYCLE_S)
    assert verdict.passed is passed


@pytest.mark.parametrize(("period_max_ms", "passed"), [(10.1, True), (10.2, False)])
def test_every_other_board_keeps_its_period_within_its_wcrt_bound(period_max_ms: float,
                                                                  passed: bool) -> None:
    verdict = judged(traffic(1.03, b_silent=(1.005, 1.5)), "silent:B@1+0.5",
                     a_period_max_ms=period_max_ms)
    timing = row(verdict, "every other board kept its timing")
    assert timing.value == pytest.approx(1e3 * (period_max_ms - 10.0) - 100.0)
    assert timing.passed is passed and verdict.passed is passed


def test_a_fault_ridden_through_must_not_trigger_the_reaction() -> None:
    verdict = judged(traffic(0.8, lost_until=0.9), "error-frames:L@0.5+1")
    assert row(verdict, "A flags B as lost").passed is False
    assert judged(traffic(), "error-frames:L@0.5+1").passed


def test_two_faults_are_judged_each_with_the_other_in_view() -> None:
    """B silenced by one fault while error frames go on: A's flag is the silence's reaction,
    not the error frames' (before, it failed them), and the silence cannot be asked to keep
    the others' timing while the error frames delay every frame. A flag outside the silence
    still fails the error frames."""
    faults = ("silent:B@1+0.5", "error-frames:L@0.5+2")
    verdict = judged(traffic(1.03, lost_until=1.52, b_silent=(1.005, 1.5)), *faults,
                     a_period_max_ms=12.0)
    assert row(verdict, "silent:B@1+0.5: A flags B as lost").passed is True
    ridden = row(verdict, "error-frames:L@0.5+2: A flags B as lost")
    assert ridden.passed is True and ridden.value == 0
    timing = row(verdict, "silent:B@1+0.5: every other board kept its timing")
    assert timing.passed is None and "error-frames:L@0.5+2 is on the wire" in timing.note
    assert verdict.passed
    stray = traffic(1.03, lost_until=1.52, b_silent=(1.005, 1.5))
    stray["L"]["AStatus"].signals["Lost"][(stray["L"]["AStatus"].timestamps > 2.0)
                                          & (stray["L"]["AStatus"].timestamps < 2.1)] = 1.0
    again = judged(stray, *faults)
    assert row(again, "error-frames:L@0.5+2: A flags B as lost").passed is False


def test_the_two_fault_example_of_the_readme_passes_with_both_reactions_judged(
        tmp_path: Path) -> None:
    from bench.systems.fault_plan import parse_faults
    from bench.systems.knee import scenarios as knee
    from bench.systems.request import RunRequest

    faults = parse_faults(["silent:Main@2+0.3", "error-frames:knee@1.5,rate=50"])
    verdict = knee.walk(RunRequest(tmp_path, 4.0, faults=tuple(faults)))
    names = {m.name: m for m in verdict.measurements if m.limited}
    lost = "silent:Main@2+0.3: the EHA holds its position and reports the reference lost"
    assert names[lost].passed
    assert names["error-frames:knee@1.5,rate=50: the EHA holds its position and reports the "
                 "reference lost"].passed
    assert verdict.passed, verdict.failures()


def one_message(times: list[float], values: list[float] | None = None) -> dict[str, Any]:
    stamps = np.array(times)
    signals = {"Lost": np.array(values if values is not None else [0.0] * len(times))}
    return {"L": {"AStatus": Frames(stamps, signals)}}


def test_a_reaction_held_for_frames_in_a_row_counts_from_the_first_of_them() -> None:
    held = Reaction("A holds", frozenset({"B"}), "L", "AStatus", "Lost", 0.0, 1.0,
                    tolerance=0.05, hold=3)
    t = [1.00, 1.01, 1.02, 1.03, 1.04, 1.05, 1.06]
    near_zero = [0.5, 0.04, 0.04, 0.5, 0.0, -0.05, 0.01]  # two, then three in a row
    assert shown_at(one_message(t, near_zero), held, 1.0, END_S) == 1.04
    assert math.isnan(shown_at(one_message(t, [0.5, 0.04, 0.04, 0.5, 0.06, 0.0, 0.0]), held,
                               1.0, END_S))  # 0.06 is outside the tolerance: only two
    single = Reaction("A flags", frozenset({"B"}), "L", "AStatus", "Lost", 1.0, 1.0)
    assert shown_at(one_message(t, [0, 0, 1, 0, 0, 0, 0]), single, 1.01, END_S) == 1.02
    assert math.isnan(shown_at(one_message(t, [0, 0, 1, 0, 0, 0, 0]), single, 1.0, END_S,
                               excluded=[(1.015, 1.025)]))  # in another fault's window


def test_a_message_that_stops_shows_when_its_first_missing_frame_was_due() -> None:
    stops = Reaction("A stops", frozenset({"B"}), "L", "AStatus", None, within_s=1.0)
    steady = [k / 100 for k in range(100, 200)]  # every 10 ms, 1.00 .. 1.99
    assert shown_at(one_message([*steady[:50], 1.9, 1.91]), stops, 1.2, 3.0) == \
        pytest.approx(1.5)  # last 1.49, a gap of more than 3 periods: due at 1.50
    assert math.isnan(shown_at(one_message(steady), stops, 1.2, 1.995))  # it never stopped
    assert shown_at(one_message(steady), stops, 1.2, 3.0) == pytest.approx(2.0)  # the run's
    assert math.isnan(shown_at(one_message([1.0, 1.5]), stops, 1.2, 3.0))  # one before: no
    # period to know; a gap of two periods is a late frame, not a stop
    assert math.isnan(shown_at(one_message([1.0, 1.01, 1.02, 1.04, 1.06]), stops, 1.02, 1.065))


def test_the_first_missed_frame_is_one_median_period_after_the_last_one_before_the_fault(
        ) -> None:
    sent = {"B": [("L", "AStatus")], "C": [("L", "Other")]}
    fault = parse_fault("silent:B@1.05+0.1")
    decoded = one_message([1.0, 1.02, 1.04, 1.2])  # 20 ms: the next was due at 1.06
    assert first_missed_frame(decoded, fault, sent) == pytest.approx(1.06)
    assert first_missed_frame(one_message([1.0, 1.04]), fault, sent) == pytest.approx(1.08)
    assert first_missed_frame(one_message([1.04]), fault, sent) == 1.05  # no period: the start
    assert first_missed_frame(decoded, parse_fault("babble:L@1.05+0.1"), sent) == 1.05


def test_a_fault_concerns_the_reactions_of_its_board_or_of_every_board_on_its_line() -> None:
    general = Reaction("safe state", frozenset({"B"}), "L", "AStatus", "Lost", 1.0)
    own = Reaction("B reports", frozenset({"B"}), "L", "AStatus", "Lost", 2.0,
                   kinds=frozenset({"encoder"}))
    other = Reaction("C lost", frozenset({"C"}), "L", "AStatus", "Lost", 1.0)
    lines = {"B": ("L",), "C": ("M",)}
    reactions = (general, own, other)
    assert triggered(reactions, parse_fault("crash:B@1"), lines) == [general]
    assert triggered(reactions, parse_fault("babble:L@1+0.1"), lines) == [general]
    assert triggered(reactions, parse_fault("babble:M@1+0.1"), lines) == [other]
    specific = Reaction("safe state", frozenset({"B"}), "L", "AStatus", "Lost", 3.0,
                        kinds=frozenset({"encoder"}))  # replaces the general one of its name
    assert triggered((general, specific), parse_fault("encoder:B@1+0.1"), lines) == [specific]


def test_a_reaction_at_once_passes_and_timing_half_a_microsecond_over_its_bound_fails(
        ) -> None:
    quick = judged(traffic(1.01, b_silent=(1.005, 1.5)), "silent:B@1+0.5",
                   a_period_max_ms=10.1005)
    reaction = row(quick, "A flags B as lost")
    assert reaction.value == pytest.approx(0.0) and reaction.passed  # with the missed frame
    timing = row(quick, "every other board kept its timing")
    assert timing.value == pytest.approx(0.5) and timing.passed is False  # 0.5 us over R


def test_a_stop_needs_more_than_three_periods_of_silence_and_two_frames_before() -> None:
    stops = Reaction("A stops", frozenset({"B"}), "L", "AStatus", None, within_s=1.0)
    before = [1.0, 1.01, 1.02]
    assert shown_at(one_message([*before, 1.055, 1.065]), stops, 1.02, 1.07) == \
        pytest.approx(1.03)  # 3.5 periods: stopped, its next frame was due at 1.03
    assert shown_at(one_message([1.0, 1.01, 1.05]), stops, 1.015, 1.06) == \
        pytest.approx(1.02)  # exactly two frames before the fault are enough for a period


def test_a_reaction_on_two_lines_counts_where_it_shows_first() -> None:
    on_l = Reaction("A flags B", frozenset({"B"}), "L", "AStatus", "Lost", 1.0, 0.05)
    on_m = Reaction("A flags B", frozenset({"B"}), "M", "AStatus", "Lost", 1.0, 0.05)
    t = list(np.arange(1, 300) * CYCLE_S)
    late = [1.0 if x >= 1.04 - 1e-9 else 0.0 for x in t]
    early = [1.0 if x >= 1.02 - 1e-9 else 0.0 for x in t]
    decoded = {"L": one_message(t, late)["L"], "M": one_message(t, early)["L"]}
    decoded["L"]["BCommand"] = Frames(np.array([x for x in t if x < 1.005]), {})
    verdict = Verdict("made-up", {}, bus_s=END_S, report=report())
    add_reactions(verdict, decoded, [parse_fault("silent:B@1+0.5")], (on_l, on_m),
                  {"A": [("L", "AStatus")], "B": [("L", "BCommand")]}, CYCLE_S,
                  {"A": ("L", "M"), "B": ("L",)})
    flagged = row(verdict, "A flags B")
    assert flagged.value == pytest.approx(1.0) and "on M" in flagged.note  # 1.02, not 1.04


def test_the_other_faults_window_lasts_the_reactions_deadline_past_its_end() -> None:
    """B silent 1.0 .. 1.5: A may still flag it until 1.5 plus the 30 ms deadline; a flag at
    1.52 is the silence's, one at 1.6 is the error frames' to answer for."""
    faults = ("silent:B@1+0.5", "error-frames:L@0.5+2")
    for until, passes in ((1.53, True), (1.61, False)):
        decoded = traffic(1.03, lost_until=until, b_silent=(1.005, 1.5))
        ridden = row(judged(decoded, *faults), "error-frames:L@0.5+2: A flags B as lost")
        assert ridden.passed is passes, until


def test_a_fault_no_reaction_names_leaves_the_run_to_its_own_limits_and_says_so() -> None:
    verdict = Verdict("made-up", {}, bus_s=END_S, report=report())
    verdict.add("period", 10.0, "ms", 9.9, 10.1)
    add_reactions(verdict, traffic(), [parse_fault("crash:C@1")], (FLAGS_B,), SENT_BY,
                  CYCLE_S, {**LINES, "C": ("L",)})
    said = row(verdict, "faults without a declared reaction")
    assert said.passed is None and said.note == ("crash:C@1: the run is judged by the "
                                                 "scenario's own limits")
    assert verdict.get("period").passed is True  # still judged
