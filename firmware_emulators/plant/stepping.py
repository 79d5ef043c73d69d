"""Stepping a plant on the kernel's clock: fixed physics steps, with the steps of one control
window computed in one wake.

A plant steps every ``step_ns`` against inputs it samples (motor commands) and publishes what
its sensors show after each step for the instant it holds. Woken once per step, it costs the
kernel and itself one round trip per millisecond, most of the network's wakes. But its inputs
only change when the drivers' ISRs write them, once per control cycle at a fixed phase; between
two such instants every step is already determined. So the plant wakes only at chosen steps of
each ``cycle`` (``wakes``, offsets in steps), computes every step up to its next wake on the
inputs held then, and publishes each step's values for its own instant (the kernel holds future
values until they are due). Subscribers see exactly what one wake per step gives them
(``hil_tests/systems/palexo/test_plant_window.py`` compares the logs byte for byte).

That holds only if no input changes inside a computed window; an input that does (a driver
running late, another schedule) stops the plant with :class:`LookaheadError` naming the input
and the instants, instead of a silently different run. In real time, where inputs can come
from boards off the kernel at wall-clock moments (``hil-bench run --bus``), such an input is
held from the next wake on, as a sampled plant holds it, and counted (``late_inputs``).
Values equal to the one already
published are not sent again: subscribers hold the last value anyway.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Protocol, TypeVar

import numpy as np

from bench.bus.client.participant import Participant, SignalIn
from bench.errors import BenchError, ConfigError, LookaheadError
from bench.units import NS_PER_S

Advance = Callable[[Sequence[float]], None]  # one step on these input values
Sensors = Callable[[], dict[str, float]]  # what the sensors show now


class WindowedStepper:
    """Steps a plant, waking at the ``wakes`` offsets of each ``cycle`` of steps; see the
    module docstring."""

    def __init__(self, node: Participant, inputs: Sequence[str], advance: Advance,
                 sensors: Sensors, step_ns: int, cycle: int = 1,
                 wakes: Sequence[int] = (0,), publish_at: Sequence[int] | None = None) -> None:
        if cycle < 1 or not wakes or len(set(wakes)) != len(wakes) or not all(
                0 <= w < cycle for w in wakes):
            raise ConfigError(f"plant wakes at steps {list(wakes)} of a {cycle}-step cycle: "
                              "give distinct steps inside the cycle")
        self.node, self.advance, self.sensors = node, advance, sensors
        self.step_ns, self.cycle, self.wake_offsets = step_ns, cycle, sorted(wakes)
        if publish_at is not None and not all(0 <= w < cycle for w in publish_at):
            raise ConfigError(f"plant publishes at steps {list(publish_at)} of a {cycle}-step "
                              "cycle: give steps inside the cycle")
        self.publish_at = None if publish_at is None else frozenset(publish_at)
        self.inputs: list[SignalIn] = [node.signal_in(name) for name in inputs]
        self.outputs = {name: node.signal_out(name) for name in sensors()}
        self._held: dict[str, float] = {}
        self._seen = [0] * len(self.inputs)
        self._last_step_ns = -1  # the last step instant computed on held inputs
        self.wake_count = 0
        self.late_inputs = 0  # realtime: inputs that changed inside a computed window

    def start(self) -> None:
        """Publish the initial state and schedule the first window at bus time 0. Every
        later value holds from a step after the wake at the earliest (``_wake``), which the
        kernel is told: the boards sampling them run ahead of the plant's wakes by that."""
        self._publish(0)
        self.node.publish_ahead(self.step_ns)
        self.node.call_at(0, self._wake)

    def _publish(self, at: int) -> None:
        held = self._held
        fresh = {name: value for name, value in self.sensors().items() if held.get(name) != value}
        if fresh:
            held.update(fresh)
            outputs = self.outputs
            self.node.publish_many([(outputs[name], value) for name, value in fresh.items()], at)

    def _check_inputs(self) -> None:
        """Every input update since the last wake must come after the steps computed then."""
        for k, signal in enumerate(self.inputs):
            fresh, self._seen[k] = signal.updates - self._seen[k], signal.updates
            if self.cycle == 1 or not fresh:
                continue
            if fresh > 1 or signal.updated_ns <= self._last_step_ns:
                if self.node.realtime:  # wall-clock inputs (boards off the kernel): held
                    self.late_inputs += 1  # from this wake on, as a sampled plant would
                    continue
                raise LookaheadError(
                    f"input {signal.name} changed {fresh} time(s) up to "
                    f"{signal.updated_ns / 1e6:.3f} ms, inside the window the plant had already "
                    f"computed (steps up to {self._last_step_ns / 1e6:.3f} ms on the inputs held "
                    f"before): its inputs may change only just before the steps it wakes at "
                    f"({self.wake_offsets} of every {self.cycle}); run it woken every step")

    def _wake(self) -> None:
        self.wake_count += 1
        self._check_inputs()
        now, step = self.node.now, self.step_ns
        offset = now // step % self.cycle
        count = next((w for w in self.wake_offsets if w > offset),
                     self.wake_offsets[0] + self.cycle) - offset
        values = [signal.value or 0.0 for signal in self.inputs]
        for k in range(count):
            self.advance(values)
            at = now + (k + 1) * step
            if self.publish_at is None or at // step % self.cycle in self.publish_at:
                self._publish(at)
        self._last_step_ns = now + (count - 1) * step
        self.node.call_at(now + count * step, self._wake)


class Truth:
    """What a plant keeps of each step for a scenario's measures: a row a step (appending one
    tuple costs less than appending to a list per column), its columns when asked."""

    def __init__(self, columns: Sequence[str]) -> None:
        self.columns = tuple(columns)
        self.rows: list[tuple[float, ...]] = []

    def add(self, values: Sequence[float]) -> None:
        self.rows.append(tuple(map(float, values)))

    def as_columns(self) -> dict[str, list[float]]:
        columns = list(zip(*self.rows, strict=True)) or [()] * len(self.columns)
        return {key: list(column) for key, column in zip(self.columns, columns, strict=True)}


def save_truth(truth: dict[str, list[float]], path: Path, until_s: float | None = None) -> None:
    """Write a plant's truth (``truth["t"]`` and its columns) up to ``until_s``: a windowed
    plant has computed a little past the run's end."""
    rows = len(truth["t"])
    if until_s is not None:
        rows = sum(1 for t in truth["t"] if t <= until_s + 1e-9)
    np.savez(path, **{k: np.asarray(v[:rows]) for k, v in truth.items()})  # type: ignore[arg-type]


class Plant(Protocol):
    def save_truth(self, path: Path, until_s: float | None = None) -> None: ...


P = TypeVar("P", bound=Plant)


def serve_plant(name: str, socket: str | None, make: Callable[[], P],
                start: Callable[[Participant, P], object], truth: Path | None) -> int:
    """A plant process from start to end: the plant made, joined to the kernel as ``name``,
    ``start`` (its stepping scheduled), served until the run ends, its truth saved; a mistake
    in its arguments or the run is one line on stderr and exit code 2."""
    try:
        plant = make()
        with Participant(name, socket) as node:
            start(node, plant)
            node.run()
            end_s = node.now / NS_PER_S
    except BenchError as exc:
        print(f"plant {name}: error: {exc}", file=sys.stderr)
        return 2
    if truth is not None:
        plant.save_truth(truth, end_s)
    return 0
