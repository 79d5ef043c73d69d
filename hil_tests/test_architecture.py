"""The house, read from the real imports (docs/make_rooms.py): the rooms form no cycle, the
firmware never imports the host, a generic room holds nothing of one system, and the rooms
table of docs/architecture.md is what the code says."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs"))
import make_rooms  # noqa: E402

SYSTEMS = ("bench.systems.palexo", "bench.systems.knee", "bench.systems.transp")
# what firmware, boards and plants may use of the bench: the bus they are on, the contract
# both sides share, the errors and units; never the host's rooms
FIRMWARE_MAY_IMPORT = {"bench.bus", "bench.bus.client", "bench.contract", "bench.errors",
                       "bench.units"}


@pytest.fixture(scope="module")
def arrows() -> dict[str, set[str]]:
    return make_rooms.graph()[1]


def test_the_rooms_form_no_cycle(arrows: dict[str, set[str]]) -> None:
    def cycle_from(room: str, path: list[str]) -> list[str] | None:
        for target in sorted(arrows.get(room, ())):
            if target in path:
                return [*path[path.index(target):], target]
            found = cycle_from(target, [*path, target])
            if found:
                return found
        return None

    for room in sorted(arrows):
        assert cycle_from(room, [room]) is None, " -> ".join(cycle_from(room, [room]) or [])


def test_firmware_never_imports_the_host(arrows: dict[str, set[str]]) -> None:
    for room, targets in arrows.items():
        if room.startswith("firmware_emulators"):
            host = {t for t in targets if t.startswith("bench")} - FIRMWARE_MAY_IMPORT
            assert not host, f"{room} imports {sorted(host)}"


def test_a_generic_room_holds_nothing_of_one_system(arrows: dict[str, set[str]]) -> None:
    """Only the command line (a thin layer: `hil-bench gui` is KNEE's reader, `identify-
    friction` PALExo's fit) and the systems themselves import a system's package; the
    registry finds the catalogs by name (bench.systems.seeds)."""
    for room, targets in arrows.items():
        if room in SYSTEMS or room == "bench.cli":
            continue
        assert not targets & set(SYSTEMS), f"{room} imports {sorted(targets & set(SYSTEMS))}"
    for system in SYSTEMS:
        others = set(SYSTEMS) - {system}
        assert not arrows[system] & others, f"{system} imports {sorted(arrows[system] & others)}"


def test_the_rooms_table_is_current() -> None:
    done = subprocess.run([sys.executable, str(ROOT / "docs" / "make_rooms.py"), "--check"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
