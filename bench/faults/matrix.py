"""Which cells a fault campaign runs: a scenario and the faults injected into one run of it.

Each system has a default matrix: every fault kind the bench injects, against the scenario
that exercises its whole network, at times after it has settled. A user's own is a TOML file:

    [[cell]]
    scenario = "palexo-squat"
    faults = ["crash:AngleL3@2"]
    duration = 3.2          # optional: the scenario's own default otherwise

Every cell is checked before anything runs (the scenario exists and runs a network, each
spec parses), each mistake one error naming the file and the cell.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from bench.bus.fault_spec import FaultSpec, parse_fault
from bench.errors import ConfigError
from bench.user_files import input_file


@dataclass(frozen=True)
class Cell:
    scenario: str
    faults: tuple[FaultSpec, ...]
    duration_s: float | None = None
    seed: int = 1

    @property
    def id(self) -> str:
        return f"{self.scenario}[{' '.join(f.text for f in self.faults)}]"


def _cells(scenario: str, duration_s: float, texts: list[str]) -> tuple[Cell, ...]:
    return tuple(Cell(scenario, (parse_fault(text),), duration_s) for text in texts)


DEFAULTS: dict[str, tuple[Cell, ...]] = {
    "palexo": _cells("palexo-squat", 3.2, [
        "crash:AngleL3@2", "crash:Master@2", "hang:MotorL1@2+0.3", "silent:InfoL@2+0.5",
        "babble:palexo.right@2+0.2", "bus-off:InfoL@2", "error-frames:palexo.left@1.5,rate=50",
        "delay:AngleL3@2,us=300", "bad-crc:AngleL1@2+0.3", "bad-counter:MotorR2@2+0.3",
        "stale:InfoR@2+0.5", "encoder:AngleL3@2+0.3,mode=parity",
        "adc:InfoL@2+0.5,channel=0,mode=short"]),
    "knee": _cells("knee-walk", 3.7, [
        "crash:Eha@2", "crash:Main@2", "hang:Eha@2+0.3", "silent:Main@2+0.3",
        "babble:knee@2+0.1", "bus-off:Eha@2", "error-frames:knee@1.5,rate=50",
        "delay:Eha@2,us=200", "bad-crc:Eha@2+0.3", "bad-counter:Main@2+0.3", "stale:Eha@2+0.3",
        "encoder:Main@2+0.3,mode=stuck,cs=2", "adc:Eha@2+0.3,channel=0,mode=drift,rate=2"]),
    "transp": _cells("transp-step", 4.0, [
        "crash:KneeLeft@2", "hang:AnkleLeft@2+0.3", "silent:HipRight@2+0.5",
        "babble:transp@2+0.1", "bus-off:HipLeft@2", "error-frames:transp@1.5,rate=50",
        "delay:KneeRight@2,us=200", "bad-crc:HipLeft@2+0.3", "bad-counter:AnkleRight@2+0.3",
        "stale:KneeLeft@2+0.3", "adc:HipRight@2+0.3,channel=0,mode=open"]),
}
SYSTEMS = tuple(DEFAULTS)


def default_matrix(system: str) -> tuple[Cell, ...]:
    if system not in DEFAULTS:
        raise ConfigError(f"campaign: unknown system {system!r}; choose one of "
                          f"{', '.join(SYSTEMS)}")
    return DEFAULTS[system]


def load_matrix(path: Path) -> tuple[Cell, ...]:
    input_file(path, "--faults")
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    items = data.get("cell")
    if set(data) - {"cell"} or not isinstance(items, list) or not items:
        raise ConfigError(f"{path}: give the cells as [[cell]] tables (scenario, faults, "
                          "duration), and nothing else")
    return tuple(_cell(path, k, item) for k, item in enumerate(items))


def _cell(path: Path, index: int, item: object) -> Cell:
    from bench.scenarios.registry import SCENARIOS

    where = f"{path}: cell[{index}]"
    if not isinstance(item, dict) or set(item) - {"scenario", "faults", "duration", "seed"}:
        raise ConfigError(f"{where}: a table of scenario, faults, duration and seed")
    name, texts = item.get("scenario"), item.get("faults")
    scenario = SCENARIOS.get(name) if isinstance(name, str) else None
    if scenario is None or not scenario.network:
        networks = ", ".join(s.name for s in SCENARIOS.values() if s.network)
        raise ConfigError(f"{where}: scenario {name!r}: choose one that runs a network "
                          f"({networks})")
    if not isinstance(texts, list) or not texts or not all(isinstance(t, str) for t in texts):
        raise ConfigError(f"{where}: faults = [\"KIND:TARGET@TIME...\", ...]")
    duration, seed = item.get("duration"), item.get("seed", 1)
    if duration is not None and (isinstance(duration, bool) or not isinstance(
            duration, int | float) or duration <= 0):
        raise ConfigError(f"{where}: duration is a positive number of seconds")
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ConfigError(f"{where}: seed is a whole number")
    return Cell(scenario.name, tuple(parse_fault(t, f"{where}: faults") for t in texts),
                None if duration is None else float(duration), seed)
