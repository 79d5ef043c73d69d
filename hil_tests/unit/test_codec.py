"""The fast frame codec against cantools: the same bytes, the same values (and their types),
the same errors, over generated messages and values and over every message of the bench's
DBCs (bench/contract/codec.py)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import cantools
import pytest
from cantools.database.can import Message, Signal
from cantools.database.conversion import BaseConversion
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.contract.codec import FrameCodec, codec
from bench.contract.e2e import protect

DBC = Path(__file__).resolve().parents[2] / "dbc"


def outcome(call: Any) -> tuple[str, Any]:
    try:
        result = call()
    except Exception as exc:
        return ("error", type(exc))
    if isinstance(result, dict):
        return ("dict", [(k, v, type(v)) for k, v in result.items()])
    return ("value", bytes(result))


@st.composite
def messages(draw: st.DrawFn) -> Message:
    """A little-endian message of 1-8 bytes with 1-6 signals that do not overlap."""
    length = draw(st.integers(1, 8))
    bits, signals = 0, []
    for k in range(draw(st.integers(1, 6))):
        gap = draw(st.integers(0, 4))
        width = draw(st.integers(1, 20))
        if bits + gap + width > length * 8:
            break
        kind = draw(st.sampled_from(["identity", "integer", "linear"]))
        scale: float = 1
        offset: float = 0
        if kind == "integer":
            scale, offset = draw(st.integers(1, 5)), draw(st.integers(-50, 50))
        elif kind == "linear":
            scale = draw(st.sampled_from([0.001, 0.004, 0.02, 0.05, 0.1, 0.5, 2.5]))
            offset = draw(st.sampled_from([0.0, -10.0, 3.25]))
        choices = draw(st.none() | st.just({0: "Off", 1: "On"}))
        conversion = BaseConversion.factory(scale=scale, offset=offset, choices=choices,
                                            is_float=False)
        limits = draw(st.none() | st.tuples(st.floats(-100, 0), st.floats(0, 100)))
        signals.append(Signal(f"S{k}", start=bits + gap, length=width,
                              is_signed=draw(st.booleans()), conversion=conversion,
                              minimum=None if limits is None else limits[0],
                              maximum=None if limits is None else limits[1]))
        bits += gap + width
    if not signals:
        signals.append(Signal("S0", start=0, length=1))
    if len(signals) > 1 and signals[0].length > 1 and draw(st.booleans()):
        signals[0].is_multiplexer = True  # S0 picks which of the others are in the frame
        for signal in signals[1:]:
            if draw(st.booleans()):
                signal.multiplexer_ids = [draw(st.integers(0, 2))]
                signal.multiplexer_signal = "S0"
    return Message(frame_id=0x123, name="M", length=length, signals=signals)


values = st.one_of(st.integers(-(2**21), 2**21), st.floats(-1e4, 1e4),
                   st.sampled_from([0, 1, True, 0.5, -0.5, 1.5, 2.5, "On", "Nope", math.nan]))


def fitting(signal: Signal) -> st.SearchStrategy[float]:
    """Values the signal encodes: a raw value its bits hold, scaled, within its limits."""
    low, high = (-(1 << (signal.length - 1)), (1 << (signal.length - 1)) - 1) if (
        signal.is_signed) else (0, (1 << signal.length) - 1)
    scale, offset = signal.conversion.scale, signal.conversion.offset
    scaled = st.integers(low, high).map(lambda raw: raw * scale + offset)
    lowest = -math.inf if signal.minimum is None else signal.minimum
    highest = math.inf if signal.maximum is None else signal.maximum
    return scaled.filter(lambda value: lowest <= value <= highest)


@settings(max_examples=400, deadline=None)
@given(message=messages(), data=st.data())
def test_encode_is_cantools_strict_encode(message: Message, data: st.DataObject) -> None:
    names = [s.name for s in message.signals]
    odd = data.draw(st.booleans())  # a quarter of the calls with any values, the rest fitting
    signals = {s.name: data.draw(values if odd and data.draw(st.booleans()) else fitting(s))
               for s in message.signals}
    shape = data.draw(st.sampled_from(["all"] * 6 + ["missing", "extra"]))
    if shape == "missing":
        signals.pop(names[0])
    elif shape == "extra":
        signals["Unknown"] = 1
    fast = FrameCodec(message)
    assert fast.fast
    assert outcome(lambda: fast.encode(signals)) == outcome(
        lambda: message.encode(signals, strict=True))


@settings(max_examples=400, deadline=None)
@given(message=messages(), data=st.data())
def test_decode_is_cantools_decode(message: Message, data: st.DataObject) -> None:
    payload = data.draw(st.binary(min_size=message.length, max_size=message.length)
                        | st.binary(max_size=10))
    fast = FrameCodec(message)
    assert outcome(lambda: fast.decode(payload)) == outcome(
        lambda: message.decode(payload, decode_choices=False))


@pytest.mark.parametrize("dbc", sorted(DBC.glob("*.dbc")), ids=lambda path: path.name)
def test_every_message_of_the_benchs_dbcs(dbc: Path) -> None:
    """Each message's frames are cantools' (PALExo's multiplexed motor commands in both
    cases)."""
    db = cantools.database.load_file(dbc)
    for message in db.messages:
        fast = codec(message)
        assert fast.fast, message.name
        for seed in range(4):
            payload = bytes((37 * k + 11 * seed + message.frame_id) & 0xFF
                            for k in range(message.length))
            assert outcome(lambda f=fast, d=payload: f.decode(d)) == outcome(
                lambda m=message, d=payload: m.decode(d, decode_choices=False)), message.name
        cases = [None]
        if message.is_multiplexed():
            selector = next(s for s in message.signals if s.is_multiplexer)
            cases = sorted({i for s in message.signals for i in s.multiplexer_ids or ()})
        for case in cases:
            signals = {s.name: s.minimum if s.minimum is not None else 0
                       for s in message.signals if case is None or s.is_multiplexer
                       or s.multiplexer_ids is None or case in s.multiplexer_ids}
            if case is not None:
                signals[selector.name] = case
            encoded = message.encode(signals, strict=True)
            assert fast.encode(signals) == encoded, message.name
            decoded = message.decode(encoded, decode_choices=False)
            assert fast.encode(dict(decoded)) == message.encode(dict(decoded), strict=True)


def test_protect_uses_it_and_still_checks_ranges() -> None:
    """A protected frame is the codec's; a value out of the DBC's range is cantools' error."""
    db = cantools.database.load_file(DBC / "transparent_exo.dbc")
    command = db.get_message_by_name("CurrentCommand_Left")
    signals = {"HipCurrent": 1.0, "KneeCurrent": -0.5, "AnkleCurrent": 0.25, "Enable": 1}
    frame = protect(command, signals, 3)
    assert command.decode(frame, decode_choices=False)["AliveCounter"] == 3
    assert codec(command).decode(frame)["HipCurrent"] == pytest.approx(1.0)
    with pytest.raises(cantools.database.EncodeError):
        protect(command, {**signals, "HipCurrent": 9.0}, 3)


def test_the_edges_cantools_allows() -> None:
    """cantools' slack of a millionth of the scale at each limit, a value table's raw value
    outside the limits, and a big-endian signal (which only cantools encodes here)."""
    tight = Signal("S", start=0, length=12, is_signed=True, minimum=-1.0, maximum=1.0,
                   conversion=BaseConversion.factory(scale=0.004, offset=0.0, is_float=False))
    chosen = Signal("Mode", start=12, length=4, minimum=2, maximum=5,
                    conversion=BaseConversion.factory(scale=1, offset=0,
                                                      choices={0: "Off"}, is_float=False))
    message = Message(frame_id=1, name="Edges", length=2, signals=[tight, chosen])
    fast = codec(message)
    for value in (-1.0 - 0.004 * 5e-7, 1.0 + 0.004 * 5e-7, -1.0 - 0.004 * 2e-6):
        for mode in (0, 3, 1):
            signals = {"S": value, "Mode": mode}
            assert outcome(lambda s=signals: fast.encode(s)) == outcome(
                lambda s=signals: message.encode(s, strict=True)), signals
    accepted = [{"S": -1.0 - 0.004 * 5e-7, "Mode": 3}, {"S": 1.0 + 0.004 * 5e-7, "Mode": 2},
                {"S": 0.5, "Mode": 0}]
    expected = [message.encode(signals, strict=True) for signals in accepted]

    def not_cantools(*args: object, **kwargs: object) -> bytes:
        raise AssertionError("what cantools accepts is encoded without it")

    message.encode = not_cantools  # type: ignore[method-assign]
    assert [fast.encode(signals) for signals in accepted] == expected
    motorola = Message(frame_id=2, name="Motorola", length=2, signals=[
        Signal("B", start=7, length=12, byte_order="big_endian")])
    assert not codec(motorola).fast
    assert codec(motorola).encode({"B": 0x123}) == motorola.encode({"B": 0x123})
    assert codec(motorola).decode(b"\x12\x30") == motorola.decode(b"\x12\x30")


def test_two_multiplexers_are_cantools() -> None:
    """Two selectors in one message: only cantools picks the cases (the codec takes one)."""
    signals = [Signal("A", start=0, length=2, is_multiplexer=True),
               Signal("B", start=2, length=2, is_multiplexer=True),
               Signal("X", start=4, length=4, multiplexer_ids=[1], multiplexer_signal="A"),
               Signal("Y", start=8, length=4, multiplexer_ids=[2], multiplexer_signal="B")]
    message = Message(frame_id=3, name="Two", length=2, signals=signals)
    assert not codec(message).fast
    values = {"A": 1, "B": 2, "X": 5, "Y": 9}
    assert codec(message).encode(values) == message.encode(values, strict=True)
    assert codec(message).decode(b"\x59\x09") == message.decode(b"\x59\x09", decode_choices=False)


def test_nested_multiplexers_and_containers_are_cantools() -> None:
    """A selector inside a case, and a container message: only cantools does those."""
    nested = Message(frame_id=4, name="Nested", length=2, signals=[
        Signal("A", start=0, length=2, is_multiplexer=True),
        Signal("B", start=2, length=2, is_multiplexer=True, multiplexer_ids=[1],
               multiplexer_signal="A"),
        Signal("X", start=4, length=4, multiplexer_ids=[2], multiplexer_signal="B")])
    assert not codec(nested).fast
    assert codec(nested).encode({"A": 1, "B": 2, "X": 5}) == nested.encode(
        {"A": 1, "B": 2, "X": 5}, strict=True)
    assert codec(nested).decode(b"\x59\x00") == {"A": 1, "B": 2, "X": 5}
    child = Message(frame_id=5, name="Child", length=2, header_id=0x10,
                    signals=[Signal("C", start=0, length=8)])
    box = Message(frame_id=6, name="Box", length=8, signals=[], contained_messages=[child])
    assert not codec(box).fast
    assert outcome(lambda: codec(box).decode(bytes(8))) == outcome(
        lambda: box.decode(bytes(8), decode_choices=False))
