"""What a scenario is to the command line and the suite: its name, one line of description,
its options, its default and shortest durations, and the function that runs it into a
:class:`~bench.verdict.Verdict`. Each system lists its own (``bench.systems.*.catalog``)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from bench.verdict import Verdict


@dataclass(frozen=True)
class Option:
    name: str
    default: Any
    choices: tuple[Any, ...] | None = None
    kind: type = str
    help: str = ""


@dataclass(frozen=True)
class Shortest:
    """The shortest run a scenario can judge, from what it measures: a run shorter than that
    would judge empty windows (NaN rows), so it is one error before anything starts."""

    seconds: float | Callable[[str, dict[str, Any]], float]  # of the scenario's name, options
    why: str

    def of(self, scenario: str, options: dict[str, Any]) -> float:
        seconds = self.seconds
        return float(seconds(scenario, options) if callable(seconds) else seconds)


@dataclass(frozen=True)
class Scenario:
    name: str
    summary: str
    run: Callable[..., Verdict]
    options: tuple[Option, ...] = ()
    duration_s: float = 6.0
    network: bool = True  # runs the system's network (has --clock, --log)
    extra: dict[str, Any] = field(default_factory=dict)
    control_cycle_ms: float | Callable[[dict[str, Any]], float] = 4.0  # what real time is held to
    shortest: Shortest = Shortest(0.0, "")

    def cycle_ms(self, options: dict[str, Any]) -> float:
        cycle = self.control_cycle_ms
        return float(cycle(options) if callable(cycle) else cycle)


SETTLE_S = 1.0  # every network scenario's first second settles (the loops take up the wearer)


def after_settling(cycle_s: float, what: str) -> Shortest:
    return Shortest(SETTLE_S + cycle_s, f"the first second settles, then one whole {what} "
                                        f"({cycle_s:.2f} s) is measured")
