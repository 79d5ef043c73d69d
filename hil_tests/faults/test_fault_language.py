"""The fault language: every valid spec parses back to itself from its text, and every
mistake (kind, form, keys, times, targets a system does not have) is one clear error."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from bench.bus.fault_spec import KINDS, FaultSpec, parse_fault
from bench.errors import ConfigError
from bench.systems.fault_plan import plan_faults
from bench.systems.palexo.system import Setup, palexo_system

NAMES = st.from_regex(r"[A-Za-z][A-Za-z0-9._-]{0,12}", fullmatch=True)
TIMES = st.decimals(min_value=0, max_value=100, places=3).map(float)


@st.composite
def specs(draw: st.DrawFn) -> FaultSpec:
    kind = KINDS[draw(st.sampled_from(sorted(KINDS)))]
    duration = draw(st.none() | TIMES.filter(lambda d: d > 0)) if kind.duration else None
    params: dict[str, float | str] = {}
    for key, (number_type, _) in kind.keys.items():
        if isinstance(number_type, tuple):
            params[key] = draw(st.sampled_from(number_type))
        elif key == "step":
            params[key] = float(draw(st.sampled_from([0, *range(2, 16)])))
        elif number_type is int:
            low = 1 if key in ("count", "every") else 0
            params[key] = float(draw(st.integers(low, 0x7FF if key == "id" else 8)))
        else:
            params[key] = float(draw(st.integers(1, 10_000)))
    return FaultSpec(kind.name, draw(NAMES), draw(TIMES), duration, params)


@given(specs())
def test_a_spec_parses_back_from_its_text(spec: FaultSpec) -> None:
    assert parse_fault(spec.text) == spec


def test_the_examples_of_the_docs_parse() -> None:
    crash = parse_fault("crash:MotorL1@2.0")
    assert (crash.kind, crash.target, crash.start_ns, crash.end_ns) == ("crash", "MotorL1",
                                                                         2_000_000_000, None)
    babble = parse_fault("babble:palexo.left@1.5+0.5,id=0x000")
    assert babble.end_ns == 2_000_000_000 and babble.params == {"id": 0, "dlc": 8}
    assert parse_fault("delay:AngleL3@2+1,us=300").params == {"us": 300.0}


@pytest.mark.parametrize(("text", "says"), [
    ("crash:MotorL1", "write KIND:TARGET@TIME"),
    ("explode:MotorL1@1", "unknown fault kind 'explode'; choose one of crash"),
    ("crash:MotorL1@2+1", "a crash fault has no duration"),
    ("hang:MotorL1@2+0", "a duration above 0"),
    ("delay:AngleL3@2", "the delay fault needs us="),
    ("delay:AngleL3@2,us=abc", "us='abc' is not a number"),
    ("delay:AngleL3@2,us=inf", "must be a finite number"),
    ("babble:palexo.left@1,id=0x800", "a standard ID"),
    ("babble:palexo.left@1,rate=5", "'rate=5' is not a key=value of the babble fault"),
    ("error-frames:palexo.left@1,rate=0", "above 0"),
    ("error-frames:palexo.left@1,rate=1,rate=2", "rate is given twice"),
    ("encoder:AngleL3@1,mode=broken", "mode='broken': choose one of stuck, parity"),
    ("adc:InfoL@1", "the adc fault needs channel="),
    ("bad-counter:InfoL@1,step=1", "1 is the normal count"),
])
def test_a_malformed_spec_is_one_clear_error(text: str, says: str) -> None:
    with pytest.raises(ConfigError, match="--fault") as error:
        parse_fault(text)
    assert says in str(error.value)


@pytest.mark.parametrize(("text", "says"), [
    ("crash:MotorX9@2", "has no board 'MotorX9' (its boards: Master, MotorL1"),
    ("babble:palexo.middle@2", "has no line 'palexo.middle' (its lines: palexo.left"),
    ("crash:MotorL1@6", "starts at 6 s, and the run ends at 6 s"),
    ("hang:MotorL1@5+2", "ends at 7 s, after the run's end at 6 s"),
])
def test_a_spec_the_system_cannot_take_is_one_clear_error(tmp_path: object, text: str,
                                                          says: str) -> None:
    system = palexo_system(Setup("squat", "squat"), tmp_path)  # type: ignore[arg-type]
    with pytest.raises(ConfigError) as error:
        plan_faults(system, [parse_fault(text)])
    assert says in str(error.value)


@pytest.mark.parametrize(("text", "says"), [
    # the kernel alone (hil-bench bus): its lines and links, its end; boards it cannot know
    ("silent:MotorL1@1", "a silent fault is injected by the board, not the kernel: give it to "
                         "hil-bench run, up or emulate"),
    ("babble:other@1", "the kernel has no line 'other' (its lines: can0)"),
    ("serial-drop:gui@1", "the kernel has no serial link 'gui' (its serial links: none)"),
    ("error-frames:can0@2", "it starts at 2 s, and the run ends at 2 s"),
])
def test_a_spec_the_kernel_cannot_take_is_one_clear_error(text: str, says: str) -> None:
    from bench.bus.config import KernelConfig, LineSpec

    with pytest.raises(ConfigError) as error:
        KernelConfig([LineSpec("can0", 1_000_000)], until_ns=2_000_000_000,
                     faults=[parse_fault(text)])
    assert says in str(error.value)
    KernelConfig([LineSpec("can0", 1_000_000)], until_ns=2_000_000_000,
                 faults=[parse_fault("crash:AnyBoard@1")])  # boards join later: not known


@pytest.mark.parametrize(("text", "on_can", "says"), [
    ("crash:Sensor@1", True, "a crash fault is injected by the kernel, not board Sensor"),
    ("silent:Other@1", True, "board Sensor has no board 'Other' (its boards: Sensor)"),
    ("delay:Sensor@1,us=5", False, "Sensor is on no CAN line"),
])
def test_a_spec_the_board_cannot_take_is_one_clear_error(text: str, on_can: bool,
                                                         says: str) -> None:
    from bench.bus.fault_targets import FaultTargets, check_fault

    board = FaultTargets("board Sensor", ["Sensor"], on_can=["Sensor"] if on_can else [],
                         layer="board")
    with pytest.raises(ConfigError) as error:
        check_fault(parse_fault(text), board)
    assert says in str(error.value)


def test_crashed_and_stopped_boards_run_alone() -> None:
    from bench.systems.fault_plan import FaultPlan

    plan = FaultPlan(tuple(parse_fault(t) for t in (
        "crash:MotorL1@2", "hang:AngleL3@1+1", "silent:InfoL@1", "delay:MotorR2@1,us=5")))
    assert plan.isolated == {"MotorL1", "AngleL3"} and plan.crashed == {"MotorL1"}
    assert [f.text for f in plan.kernel] == ["crash:MotorL1@2", "hang:AngleL3@1+1"]
    assert [f.kind for f in plan.board("InfoL")] == ["silent"]


def test_each_kind_has_its_handler_in_its_layer_and_only_there() -> None:
    """The kinds are one table (fault_spec.KINDS); the layer it names holds the kind's start
    and end, so that a kind without one, or one the other layer handles, fails here."""
    from bench.bus.fault_spec import KINDS
    from bench.bus.server.injection import HANDLERS
    from firmware_emulators.boards.faults import ACTIONS, MODEL_KINDS

    assert set(HANDLERS) == {k.name for k in KINDS.values() if k.layer == "kernel"}
    assert not set(ACTIONS) & set(MODEL_KINDS)  # the model's, or the Python HAL's
    assert {*ACTIONS, *MODEL_KINDS} == {k.name for k in KINDS.values() if k.layer == "board"}
    # a kernel kind with an end handler takes a duration (its end is when it is undone)
    assert all(KINDS[name].duration for name, (_, end) in HANDLERS.items() if end is not None)
