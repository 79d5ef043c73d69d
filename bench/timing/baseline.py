"""Compare a timing report with its committed baseline, field by field.

Virtual time is exact, so counts and structure must match exactly. Times get a tolerance per
field name for what moves without a timing change: a frame's length depends on its payload
(stuff bits), so when a control law changes the values it sends, the frames behind it arrive
a few microseconds earlier or later. 20 us covers that many stuff bits across a queue of
frames and is 50 times smaller than the regressions the baselines are there to catch (a loop
1 ms slower, a message at the wrong cycle time). A difference names the field's path, the
baseline value, the new value and the tolerance. Fields new in the report and fields gone from
it are differences too.

A scenario's baseline also holds its closed-loop results (``results``: forces, the scale
reading, the foot pressure, tracking errors; every measurement that does not depend on the
wall clock), compared within ``RESULT_TOLERANCE`` of their value: in virtual time they are
deterministic, and 1 % is far below a regression worth catching (a stance support 5 % weaker
doubles what the wearer bears).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bench.timing.report import SCHEMA

# absolute tolerance per leaf field name, in the field's unit (absent = exact)
STUFFING_US = 20.0
TOLERANCES: dict[str, float] = {
    "load_percent": 0.05, "period_mean_ms": 1e-4, "period_min_ms": STUFFING_US / 1000,
    "period_max_ms": STUFFING_US / 1000, "jitter_p99_us": STUFFING_US,
    "worst_response_us": STUFFING_US, "wcrt_bound_us": 0.001,
    "p50_ms": STUFFING_US / 1000, "p99_ms": STUFFING_US / 1000, "max_ms": STUFFING_US / 1000,
    "cpu_load_percent": 0.01,
}


RESULT_TOLERANCE = 0.01  # relative, on each value under "results"
WALL_CLOCK_RESULTS = ("real-time factor", "delivery lag behind the wall clock (p99)")
# what a log alone cannot hold (``hil-bench timing LOG --baseline``): may be absent from it
LOG_CANNOT_HOLD = frozenset({"boards", "worst_response_us", "wcrt_bound_us", "results"})


def results_of(verdict: Any) -> dict[str, float]:
    """The verdict's measurements that a baseline keeps (not those of the wall clock)."""
    return {m.name: m.value for m in verdict.measurements if m.name not in WALL_CLOCK_RESULTS}


def with_results(report: Mapping[str, Any], verdict: Any) -> dict[str, Any]:
    return {**report, "results": results_of(verdict)}


@dataclass(frozen=True)
class Difference:
    field: str
    baseline: Any
    new: Any
    tolerance: float

    def __str__(self) -> str:
        return (f"{self.field}: baseline {self.baseline!r}, new {self.new!r} "
                f"(tolerance {self.tolerance:g})")


def compare(new: Any, baseline: Any, path: str = "",
            may_lack: frozenset[str] = frozenset()) -> list[Difference]:
    """Every field that differs, is missing from ``new`` or is new in it; ``may_lack``: field
    names ``new`` may lack (a log's report: :data:`LOG_CANNOT_HOLD`), and only those."""
    if isinstance(baseline, dict) and isinstance(new, dict):
        out: list[Difference] = []
        for key in sorted(set(baseline) | set(new), key=str):
            where = f"{path}.{key}" if path else str(key)
            if key not in new and key in may_lack:
                continue
            if key not in new:
                out.append(Difference(where, baseline[key], "(missing)", 0.0))
            elif key not in baseline:
                out.append(Difference(where, "(missing)", new[key], 0.0))
            else:
                out += compare(new[key], baseline[key], where, may_lack)
        return out
    leaf = path.rsplit(".", 1)[-1]
    tolerance = TOLERANCES.get(leaf, 0.0)
    if path.startswith("results.") and isinstance(baseline, int | float):
        tolerance = RESULT_TOLERANCE * abs(baseline)
    if isinstance(baseline, int | float) and isinstance(new, int | float) and not isinstance(
            baseline, bool):
        if math.isclose(new, baseline, rel_tol=0.0, abs_tol=tolerance + 1e-12):
            return []
    elif new == baseline:
        return []
    return [Difference(path, baseline, new, tolerance)]


REPORT_KEYS = ("schema", "window_s", "lines", "chains", "boards", "serial", "results")
UP_REPORT_KEYS = ("system",)  # the system's name, which up's timing report carries


def load(path: Path) -> dict[str, Any]:
    """A timing report from ``path``: a baseline, ``hil-bench timing -o``'s output, or the
    timing part of a ``run`` or ``up --report`` (under ``timing``)."""
    data: Any = json.loads(path.read_text())
    if isinstance(data, dict) and isinstance(data.get("timing"), dict):
        data = data["timing"]  # hil-bench run or up --report
    if not isinstance(data, dict) or data.get("schema", SCHEMA) != SCHEMA \
            or not set(data) & set(REPORT_KEYS):
        raise ValueError(f"it has no timing report ({SCHEMA!r}): give a baseline, "
                         "hil-bench timing's output, or a run's --report")
    return data


def timing_part(report: dict[str, Any]) -> dict[str, Any]:
    """What a log's timing report can be compared with: ``report`` without the system's name
    that ``hil-bench up``'s timing report carries."""
    return {key: value for key, value in report.items() if key not in UP_REPORT_KEYS}


def save(path: Path, report: Mapping[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=1, sort_keys=True) + "\n")


# Real time: a run against real adapters (or a log of one) is compared statistically. Counts
# within a relative share, means within a band, p99s below the baseline's plus a margin, and
# single samples (min, max, worst) not at all: one late frame is not a regression.
REALTIME_RELATIVE = {"count": 0.02, "frames": 0.02}
REALTIME_ABSOLUTE = {"load_percent": 1.0, "period_mean_ms": 0.02, "p50_ms": 0.5,
                     "cpu_load_percent": 2.0}
REALTIME_CEILING = {"jitter_p99_us": 1000.0, "p99_ms": 1.0}  # new <= baseline + margin
REALTIME_SKIPPED = {"period_min_ms", "period_max_ms", "max_ms", "worst_response_us",
                    "error_frames"}


def compare_realtime(new: Any, baseline: Any, path: str = "",
                     may_lack: frozenset[str] = frozenset()) -> list[Difference]:
    if isinstance(baseline, dict) and isinstance(new, dict):
        out: list[Difference] = []
        for key in sorted(set(baseline) | set(new), key=str):
            where = f"{path}.{key}" if path else str(key)
            if key in REALTIME_SKIPPED or (key in may_lack and key not in new):
                continue
            if key not in new or key not in baseline:
                out.append(Difference(where, baseline.get(key, "(missing)"),
                                      new.get(key, "(missing)"), 0.0))
            else:
                out += compare_realtime(new[key], baseline[key], where, may_lack)
        return out
    leaf = path.rsplit(".", 1)[-1]
    numbers = (isinstance(new, int | float) and isinstance(baseline, int | float)
               and not isinstance(baseline, bool))
    if not numbers:
        return [] if new == baseline else [Difference(path, baseline, new, 0.0)]
    if leaf in REALTIME_CEILING:
        margin = REALTIME_CEILING[leaf]
        return [] if new <= baseline + margin else [Difference(path, baseline, new, margin)]
    if leaf in REALTIME_RELATIVE:
        margin = REALTIME_RELATIVE[leaf] * abs(baseline)
    else:
        margin = REALTIME_ABSOLUTE.get(leaf, TOLERANCES.get(leaf, 0.0))
    return [] if abs(new - baseline) <= margin + 1e-12 else [
        Difference(path, baseline, new, margin)]
