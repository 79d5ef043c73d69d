"""One DBC message's frames encoded and decoded fast, with cantools' own results.

Python firmware encodes and decodes a frame per mailbox per cycle, and the seed systems' hosts
do the same: with cantools' ``Message.encode(strict=True)`` (its checks, its signal lookups by
name and two bitstruct packs a call) that was 30-60 % of a Python node's ISR
(docs/performance.md, "A frame's codec"). Every message of the bench's DBCs is little-endian
integers, so a frame is one Python integer: each signal's raw value shifted to its start bit.

The scaling is cantools' (each signal's ``conversion``, called as cantools calls it), so the
raw values, their rounding and the decoded types are cantools' by construction; what is done
here is only the bit layout and the strict checks, precomputed per message. Anything off that
path goes to cantools, whose result or error is then the answer: a message with a big-endian
or floating-point signal, or with multiplexers nested or more than one (every call), and a
call with a value cantools would refuse or treat specially (a choice's name, a value out of
range or too wide for its bits, a missing or an unknown signal, a multiplexer's value with no
case, a payload of the wrong length).
``hil_tests/unit/test_codec.py`` compares both over generated messages and values.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import Any

from cantools.database.conversion import IdentityConversion

# (name, start bit, width mask, sign bit (0: unsigned), raw of a value, lowest and highest
# value strict encoding accepts (None: no limit), a raw value that skips the range check)
_Encoding = tuple[str, int, int, int, Callable[[float], Any], float | None, float | None,
                  Any]
# (name, start bit, width mask, sign bit, scaled of a raw value (None: the raw value itself))
_Decoding = tuple[str, int, int, int, Callable[..., Any] | None]


class FrameCodec:
    """``encode(values)`` is ``bytes(message.encode(values, strict=True))`` and
    ``decode(data)`` is ``message.decode(data, decode_choices=False)``, for one cantools
    message; see the module docstring."""

    __slots__ = ("_by_selector", "_plain", "_selector", "fast", "length", "message")

    def __init__(self, message: Any) -> None:
        self.message = message
        self.length = int(message.length)
        top = _fast_codec(message)
        self.fast = top is not None
        self._plain: tuple[list[_Encoding], list[_Decoding]] = ([], [])
        self._selector: str | None = None  # the multiplexer's signal, if it has one
        self._by_selector: dict[int, tuple[list[_Encoding], list[_Decoding]]] = {}
        if top is None:
            return
        self._plain = _layout(top["signals"])
        for selector, cases in top["multiplexers"].items():  # (one, at most)
            self._selector = selector
            for value, node in cases.items():
                encodings, decodings = _layout([*top["signals"], *node["signals"]])
                self._by_selector[value] = encodings, decodings[len(top["signals"]):]

    def encode(self, values: dict[str, Any]) -> bytes:
        """The payload of ``values`` (every signal's, physical), checked as cantools' strict
        encoding checks it."""
        encodings = self._encodings_for(values) if self.fast and type(values) is dict else None
        if encodings is not None and len(values) == len(encodings):
            packed = 0
            try:
                for name, start, mask, sign, to_raw, lowest, highest, choices in encodings:
                    value = values[name]
                    if not isinstance(value, (int, float)):
                        break  # a choice's name, or a type only cantools knows what to do with
                    raw = to_raw(value)
                    if ((lowest is not None and value < lowest)
                            or (highest is not None and value > highest)) and not (
                            choices is not None and raw in choices):
                        break
                    if (raw < -sign or raw > mask - sign) if sign else (raw < 0 or raw > mask):
                        break  # too wide for its bits: bitstruct's error, below
                    packed |= (raw & mask) << start
                else:
                    return packed.to_bytes(self.length, "little")
            except (KeyError, ValueError, TypeError, OverflowError):
                pass  # cantools raises it (or its own error for it), below
        return bytes(self.message.encode(values, strict=True))

    def _encodings_for(self, values: dict[str, Any]) -> list[_Encoding] | None:
        if self._selector is None:
            return self._plain[0]
        selector = values.get(self._selector)
        if not isinstance(selector, (int, float)):
            return None
        try:
            case = self._by_selector.get(int(selector))  # the case, as cantools picks it
        except (ValueError, OverflowError):  # NaN, infinity
            return None
        return None if case is None else case[0]

    def decode(self, data: bytes) -> dict[str, Any]:
        """Every signal's physical value in ``data`` (no choices' names)."""
        if not self.fast or len(data) != self.length:
            return dict(self.message.decode(data, decode_choices=False))
        packed = int.from_bytes(data, "little")
        out = _unpack(packed, self._plain[1], {})
        if self._selector is not None:
            case = self._by_selector.get(int(out[self._selector]))
            if case is None:  # no such case: cantools' DecodeError
                return dict(self.message.decode(data, decode_choices=False))
            _unpack(packed, case[1], out)
        return out


def _fast_codec(message: Any) -> Any:
    """cantools' codec tree of ``message`` (its ``_codecs``: signals, and the multiplexers'
    cases) if the message is on the fast path, else None; a cantools whose tree looks
    otherwise leaves every message to cantools itself (the DBC test says so)."""
    try:
        top = message._codecs
        cases = [node for by_value in top["multiplexers"].values() for node in by_value.values()]
        plain = (not message.is_container and len(top["multiplexers"]) <= 1
                 and not any(node["multiplexers"] for node in cases))
        signals = [s for node in (top, *cases) for s in node["signals"]]
    except (AttributeError, KeyError, TypeError):
        return None
    if plain and all(s.byte_order == "little_endian" and not s.is_float for s in signals):
        return top
    return None


def _layout(signals: Any) -> tuple[list[_Encoding], list[_Decoding]]:
    """How each of ``signals`` is encoded and decoded."""
    encodings: list[_Encoding] = []
    decodings: list[_Decoding] = []
    for s in signals:
        conversion = s.conversion
        mask = (1 << s.length) - 1
        sign = 1 << (s.length - 1) if s.is_signed else 0
        tolerance = abs(conversion.scale) * 1e-6  # cantools' own slack, computed as it does
        lowest = None if s.minimum is None else s.minimum - tolerance
        highest = None if s.maximum is None else s.maximum + tolerance
        encodings.append((s.name, s.start, mask, sign, conversion.numeric_scaled_to_raw,
                          lowest, highest, conversion.choices or None))
        scaled = None if isinstance(conversion, IdentityConversion) else conversion.raw_to_scaled
        decodings.append((s.name, s.start, mask, sign, scaled))
    return encodings, decodings


def _unpack(packed: int, decodings: list[_Decoding], out: dict[str, Any]) -> dict[str, Any]:
    for name, start, mask, sign, scaled in decodings:
        raw = (packed >> start) & mask
        if sign and raw & sign:
            raw -= sign << 1
        out[name] = raw if scaled is None else scaled(raw, False)
    return out


@cache  # cantools messages hash by identity: one codec a message, made at its first frame
def codec(message: Any) -> FrameCodec:
    """The codec of one cantools message."""
    return FrameCodec(message)
