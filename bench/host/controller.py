"""The host controller: a DBC-driven node that scenario and test code talks to the boards with.

What it keeps from cantools' ``Tester`` (DBC names everywhere, rest-bus sending of the messages
the node owns at their GenMsgCycleTime) and what it fixes: ``expect`` returns the decoded
message *with its bus timestamp* and raises :class:`~bench.errors.BenchTimeoutError` naming the
message, the condition and the time waited (never None); floats compare with a tolerance (half
the signal's resolution unless given); the node never matches frames it sent itself; a
malformed frame (wrong DLC, undecodable, failing checksum) is counted and kept for the report
and never stops reception; every frame seen is kept per message and handed out as numpy arrays.

Two ways to run it, one core: :class:`TimedHost` is a timed participant of the kernel (cyclic
sends and ``expect`` deadlines in bus time: deterministic), :class:`BusHost` sits on any
python-can bus in real time (a Notifier receives, a thread sends the cyclic messages).
"""

from __future__ import annotations

import math
import threading
import time
from collections import defaultdict
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import can
import numpy as np
from cantools.database.errors import DecodeError, EncodeError

from bench.bus.client.participant import Participant
from bench.contract.e2e import ALIVE, CHECKSUM, protect, valid_checksum
from bench.errors import BenchTimeoutError, ConfigError
from bench.units import NS_PER_S as NS

Where = Mapping[str, float | str] | Callable[[dict[str, Any]], bool] | None


@dataclass
class Decoded:
    """A received message: its name, bus time in seconds and decoded signal values."""

    name: str
    timestamp: float
    signals: dict[str, Any]

    def __getitem__(self, signal: str) -> Any:
        return self.signals[signal]


@dataclass
class HostCore:
    """The transport-independent part: encoding, matching, history, malformed frames."""

    db: Any
    node: str
    tolerance: dict[str, float] = field(default_factory=dict)
    counters: dict[str, int] = field(default_factory=lambda: defaultdict(int))
    values: dict[str, dict[str, float]] = field(default_factory=dict)
    history: dict[str, list[tuple[float, dict[str, Any]]]] = field(
        default_factory=lambda: defaultdict(list))
    malformed: dict[str, list[tuple[float, bytes, str]]] = field(
        default_factory=lambda: defaultdict(list))
    waiting: list[Decoded] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.node not in {n.name for n in self.db.nodes}:
            raise ConfigError(f"node {self.node!r} is not in the DBC's node list")
        self._by_id = {(m.frame_id, m.is_extended_frame): m for m in self.db.messages}

    def message(self, name: str) -> Any:
        try:
            return self.db.get_message_by_name(name)
        except KeyError:
            raise ConfigError(f"no message {name!r} in the DBC") from None

    def owned_cyclic(self) -> list[Any]:
        return [m for m in self.db.messages if self.node in m.senders and m.cycle_time]

    def update(self, name: str, signals: Mapping[str, float]) -> dict[str, float]:
        """What ``name`` carries from now on: the given signals over the previous values
        (initially each signal's minimum, or 0 where 0 is allowed)."""
        spec = self.message(name)
        values = self.values.setdefault(name, {
            s.name: max(s.minimum, 0) if s.minimum is not None else 0
            for s in spec.signals if s.name not in (ALIVE, CHECKSUM)})
        unknown = set(signals) - set(values)
        if unknown:
            raise ConfigError(f"{name} has no signal {', '.join(sorted(unknown))}")
        values.update(signals)
        return values

    def encode(self, name: str, signals: Mapping[str, float] | None = None) -> can.Message:
        spec = self.message(name)
        values = self.update(name, signals or {})
        try:
            data = protect(spec, values, self.counters[name])
        except (EncodeError, KeyError, ValueError) as exc:
            raise ConfigError(f"{name}: {exc}") from exc
        self.counters[name] += 1
        return can.Message(arbitration_id=spec.frame_id, is_extended_id=spec.is_extended_frame,
                           data=data)

    def receive(self, msg: can.Message) -> Decoded | None:
        """Decode, check and keep ``msg``; None for own, unknown or malformed frames."""
        if not msg.is_rx or msg.is_error_frame or msg.is_remote_frame:
            return None
        spec = self._by_id.get((msg.arbitration_id, msg.is_extended_id))
        if spec is None or self.node in spec.senders:
            return None  # not ours to match: unknown, or a message this node sends itself
        data = bytes(msg.data)
        try:
            if len(data) != spec.length:
                raise DecodeError(f"DLC {len(data)}, the DBC says {spec.length}")
            if not valid_checksum(spec, data):
                raise DecodeError("checksum does not match")
            signals = spec.decode(data, allow_truncated=False, allow_excess=False)
        except (DecodeError, ValueError) as exc:
            self.malformed[spec.name].append((msg.timestamp, data, str(exc)))
            return None
        decoded = Decoded(spec.name, msg.timestamp, dict(signals))
        self.history[spec.name].append((msg.timestamp, decoded.signals))
        return decoded

    def matches(self, decoded: Decoded, name: str, where: Where) -> bool:
        if decoded.name != name:
            return False
        if where is None:
            return True
        if callable(where):
            return bool(where(decoded.signals))
        spec = self.message(name)
        for signal, wanted in where.items():
            value = decoded.signals.get(signal)
            if isinstance(wanted, str) or not isinstance(value, int | float):
                if str(value) != str(wanted):
                    return False
                continue
            scale = spec.get_signal_by_name(signal).scale
            tolerance = self.tolerance.get(signal, abs(scale) / 2)
            if not math.isclose(value, wanted, rel_tol=0.0, abs_tol=tolerance + 1e-12):
                return False
        return True

    def take(self, name: str, where: Where) -> Decoded | None:
        for i, decoded in enumerate(self.waiting):
            if self.matches(decoded, name, where):
                del self.waiting[: i + 1]
                return decoded
        return None

    def arrays(self, name: str) -> dict[str, np.ndarray]:
        """``timestamp`` and every numeric signal of ``name`` as arrays, one entry per frame."""
        rows = self.history.get(name, [])
        out = {"timestamp": np.array([t for t, _ in rows], dtype=float)}
        for signal in self.message(name).signals:
            values = [v.get(signal.name) for _, v in rows]
            if all(isinstance(v, int | float) for v in values):
                out[signal.name] = np.array(values, dtype=float)
        return out


def command_every(node: Participant, db: Any, sender: str, line: str, message: str,
                  signals: Mapping[str, Any], period_ns: int) -> None:
    """A host's cyclic command: ``message`` with these ``signals`` on ``line`` every
    ``period_ns`` from bus time 0 (E2E fields filled in by :class:`HostCore`)."""
    core, port = HostCore(db, sender), node.port(line)
    port.set_filters([])  # it only sends: a port that received would keep every frame unread
    node.call_every(period_ns, lambda: port.send(core.encode(message, dict(signals))),
                    first_ns=0)


def describe(where: Where) -> str:
    if where is None:
        return "any value"
    if callable(where):
        return getattr(where, "__name__", "a predicate")
    return ", ".join(f"{k} == {v}" for k, v in where.items())


class TimedHost:
    """The host as a timed participant on a kernel line (deterministic in virtual time)."""

    def __init__(self, core: HostCore, node: Participant, line: str) -> None:
        self.core, self.node = core, node
        # every frame wakes it: ``expect`` returns at the frame's bus time, not at its deadline,
        # so what the test sends next follows the frame it waited for
        self.port = node.port(line, wake_on_rx=True)
        self.port.on_message = self._on_message
        for spec in core.owned_cyclic():
            node.call_every(int(spec.cycle_time * NS // 1000), self._cyclic(spec.name),
                            first_ns=node.now)

    def _cyclic(self, name: str) -> Callable[[], None]:
        return lambda: self.send(name)

    def _on_message(self, msg: can.Message) -> None:
        decoded = self.core.receive(msg)
        if decoded is not None:
            self.core.waiting.append(decoded)

    def send(self, name: str, signals: Mapping[str, float] | None = None) -> None:
        self.port.send(self.core.encode(name, signals))

    def update(self, name: str, signals: Mapping[str, float]) -> None:
        """Change what the next cyclic frames of ``name`` carry."""
        self.core.update(name, signals)

    def expect(self, name: str, where: Where = None, within: float = 1.0) -> Decoded:
        self.core.message(name)
        start = self.node.now
        deadline = start + int(within * NS)
        while True:
            found = self.core.take(name, where)
            if found is not None:
                return found
            if self.node.now >= deadline:
                raise BenchTimeoutError(
                    f"{name} with {describe(where)}: not seen within {within:g} s of bus time "
                    f"(waited from {start / NS:.6f} s to {self.node.now / NS:.6f} s)")
            self.node.step(wake_at=deadline)


class BusHost:
    """The host on any python-can bus, in real time."""

    def __init__(self, core: HostCore, bus: can.BusABC) -> None:
        self.core, self.bus = core, bus
        self._changed = threading.Condition()
        self._stop = threading.Event()
        self.notifier = can.Notifier(bus, [self._on_message])
        self._cyclic = threading.Thread(target=self._send_cyclic, daemon=True, name="host-tx")
        self._cyclic.start()

    def _on_message(self, msg: can.Message) -> None:
        decoded = self.core.receive(msg)
        if decoded is not None:
            with self._changed:
                self.core.waiting.append(decoded)
                self._changed.notify_all()

    def _send_cyclic(self) -> None:
        specs = self.core.owned_cyclic()
        due = {s.name: time.monotonic() for s in specs}
        while not self._stop.is_set() and specs:
            name = min(due, key=due.__getitem__)
            if self._stop.wait(max(0.0, due[name] - time.monotonic())):
                return
            with self._changed:
                self.bus.send(self.core.encode(name))
            period = self.core.message(name).cycle_time / 1000
            due[name] += period

    def send(self, name: str, signals: Mapping[str, float] | None = None) -> None:
        with self._changed:
            self.bus.send(self.core.encode(name, signals))

    def update(self, name: str, signals: Mapping[str, float]) -> None:
        with self._changed:
            self.core.update(name, signals)

    def expect(self, name: str, where: Where = None, within: float = 1.0) -> Decoded:
        self.core.message(name)
        deadline = time.monotonic() + within
        with self._changed:
            while True:
                found = self.core.take(name, where)
                if found is not None:
                    return found
                left = deadline - time.monotonic()
                if left <= 0:
                    raise BenchTimeoutError(
                        f"{name} with {describe(where)}: not seen within {within:g} s")
                self._changed.wait(left)

    def stop(self) -> None:
        self._stop.set()
        self._cyclic.join(5)
        self.notifier.stop()
