"""Compare a timing report with its committed baseline, field by field.

Virtual time is exact, so most fields must match exactly; the tolerances below are stated per
field name for what may move without a timing change (floating-point sums, and the plant's
numerics). A difference names the field's path, the baseline value, the new value and the
tolerance. Fields new in the report and fields gone from it are differences too.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

# absolute tolerance per leaf field name (0 = exact)
TOLERANCES: dict[str, float] = {
    "load_percent": 0.001, "period_mean_ms": 1e-6, "period_min_ms": 1e-6,
    "period_max_ms": 1e-6, "jitter_p99_us": 0.01, "worst_response_us": 0.001,
    "wcrt_bound_us": 0.001, "p50_ms": 1e-6, "p99_ms": 1e-6, "max_ms": 1e-6,
    "cpu_load_percent": 0.001,
}


@dataclass(frozen=True)
class Difference:
    field: str
    baseline: Any
    new: Any
    tolerance: float

    def __str__(self) -> str:
        return (f"{self.field}: baseline {self.baseline!r}, new {self.new!r} "
                f"(tolerance {self.tolerance:g})")


def compare(new: Any, baseline: Any, path: str = "") -> list[Difference]:
    if isinstance(baseline, dict) and isinstance(new, dict):
        out: list[Difference] = []
        for key in sorted(set(baseline) | set(new), key=str):
            where = f"{path}.{key}" if path else str(key)
            if key not in new:
                out.append(Difference(where, baseline[key], "(missing)", 0.0))
            elif key not in baseline:
                out.append(Difference(where, "(missing)", new[key], 0.0))
            else:
                out += compare(new[key], baseline[key], where)
        return out
    leaf = path.rsplit(".", 1)[-1]
    tolerance = TOLERANCES.get(leaf, 0.0)
    if isinstance(baseline, int | float) and isinstance(new, int | float) and not isinstance(
            baseline, bool):
        if math.isclose(new, baseline, rel_tol=0.0, abs_tol=tolerance + 1e-12):
            return []
    elif new == baseline:
        return []
    return [Difference(path, baseline, new, tolerance)]


def load(path: Path) -> dict[str, Any]:
    data: dict[str, Any] = json.loads(path.read_text())
    return data


def save(path: Path, report: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=1, sort_keys=True) + "\n")
