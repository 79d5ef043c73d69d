"""The bench's pytest plugin (entry point ``pytest11``): test your own firmware from your own
pytest suite, the way pykiso and pytest-embedded are used.

``hil_system(DESCRIPTION, duration=..., clock=..., baseline=...)`` runs a system (a TOML file,
or a :class:`~bench.systems.model.System`) on the bench's runner in the test's ``tmp_path``
and returns a :class:`SystemResult`: the run, its timing report, its frames per line. Every
message's period and count and every line's load go into the JUnit XML as test properties.
With ``baseline=PATH`` the report is compared with a committed one (exactly: virtual time is
deterministic) and the test fails naming each field that differs; ``pytest
--hil-update-baselines`` writes the baselines instead.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import can
import pytest

from bench.systems.model import System

if TYPE_CHECKING:
    from bench.systems.runner import SystemRun


@dataclass
class SystemResult:
    run: SystemRun
    report: dict[str, Any]

    def frames(self, line: str) -> list[can.Message]:
        """The frames logged on ``line``, in bus-time order."""
        from bench.decode.logs import read_frames

        index = str([x.name for x in self.run.system.lines].index(line))
        return [m for m in read_frames(self.run.log_path) if str(m.channel) == index]

    def message(self, line: str, name: str) -> dict[str, Any]:
        """The timing report's entry of message ``name`` on ``line`` (count, periods, ...)."""
        entry: dict[str, Any] = self.report["lines"][line]["messages"][name]
        return entry


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("hil-bench")
    group.addoption("--hil-update-baselines", action="store_true", default=False,
                    help="write the hil_system baselines from this run instead of comparing")


@pytest.fixture
def hil_system(tmp_path: Path, record_property: Callable[[str, object], None],
               request: pytest.FixtureRequest) -> Callable[..., SystemResult]:
    """Run a system and return its result (see the module docstring)."""
    from bench.systems.report import system_report
    from bench.systems.runner import run_system
    from bench.systems.toml_file import load_system

    runs = iter(range(1_000_000))

    def run(description: str | Path | System, duration: float | None = None,
            clock: str = "virtual", baseline: str | Path | None = None) -> SystemResult:
        system = description if isinstance(description, System) else load_system(
            Path(description))
        if duration is not None:
            system = replace(system, duration_s=duration)
        workdir = tmp_path / f"hil-run-{next(runs)}"
        workdir.mkdir()
        done = run_system(system, workdir, clock)
        result = SystemResult(done, system_report(done))
        for line, entry in result.report["lines"].items():
            record_property(f"{line}: load_percent", entry["load_percent"])
            for name, message in entry["messages"].items():
                for key in ("count", "period_mean_ms", "jitter_p99_us"):
                    if key in message:
                        record_property(f"{line}.{name}: {key}", message[key])
        if baseline is not None:
            check_baseline(Path(baseline), result.report,
                           request.config.getoption("--hil-update-baselines"))
        return result

    return run


def check_baseline(path: Path, report: dict[str, Any], update: bool) -> None:
    from bench.timing.baseline import compare, load, save

    if update:
        save(path, report)
        return
    if not path.is_file():
        pytest.fail(f"no baseline {path}; write it with pytest --hil-update-baselines")
    differences = compare(report, load(path))
    if differences:
        pytest.fail(f"the run differs from its baseline {path}:\n" + "\n".join(
            str(d) for d in differences[:20]))
