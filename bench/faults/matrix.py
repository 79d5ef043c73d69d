"""Which cells a fault campaign runs: a scenario and the faults injected into one run of it.

Each seed system has a default matrix (its ``catalog.py``, gathered by the scenario registry):
every fault kind the bench injects, against the scenario that exercises its whole network, at
times after it has settled. A user's own is a TOML file:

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


def cells(scenario: str, duration_s: float, texts: list[str]) -> tuple[Cell, ...]:
    """One cell per fault, each alone in a run of ``scenario`` (a system's default matrix)."""
    return tuple(Cell(scenario, (parse_fault(text),), duration_s) for text in texts)


def default_matrix(system: str) -> tuple[Cell, ...]:
    """The system's default fault campaign: every fault kind against its whole network."""
    from bench.scenarios.registry import catalog
    from bench.systems.seeds import SYSTEMS

    if system not in SYSTEMS:
        raise ConfigError(f"campaign: unknown system {system!r}; choose one of "
                          f"{', '.join(SYSTEMS)}")
    return tuple(catalog(system).FAULT_MATRIX)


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
