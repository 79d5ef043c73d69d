"""The committed baselines' bus logs, pinned: every frame of every run a baseline scenario made
(its time to the nanosecond, line, ID, flags and data), digested, against
``hil_tests/baselines/logs.json``.

A timing baseline compares statistics with tolerances; this compares the frames themselves, so
a change of the kernel's or the boards' design (the native core, C firmware) that moves one
frame by one nanosecond fails here, and says which run. Digested from the decoded frames, not
the file's bytes, so that another zlib's compression of the same frames still matches.
``--hil-update-baselines`` writes the file instead.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from bench.decode.blf_arrays import BlfArrayReader

PINS = Path(__file__).resolve().parent / "baselines" / "logs.json"


def log_digest(path: Path) -> dict[str, object]:
    """Frames and the SHA-256 of their columns, in file order."""
    digest, frames = hashlib.sha256(), 0
    with BlfArrayReader(path) as reader:
        for chunk in reader:
            frames += len(chunk)
            ns = np.rint((chunk.stamps - reader.start) * 1e9).astype(np.int64)
            for column in (ns, chunk.channel, chunk.can_ids, chunk.extended, chunk.remote,
                           chunk.error, chunk.rx, chunk.dlc, chunk.payloads):
                digest.update(np.ascontiguousarray(column).tobytes())
    return {"frames": frames, "sha256": digest.hexdigest()}


def run_logs(workdir: Path) -> dict[str, dict[str, object]]:
    """Every run's log under ``workdir`` (a scenario's reference runs are in folders of their
    own), by its path from there."""
    return {str(path.relative_to(workdir)): log_digest(path)
            for path in sorted(workdir.rglob("*.blf"))}


def check_logs(request: pytest.FixtureRequest, name: str, workdir: Path) -> None:
    pins = json.loads(PINS.read_text()) if PINS.is_file() else {}
    got = run_logs(workdir)
    assert got, f"{name}: no bus log under {workdir}"
    if request.config.getoption("--hil-update-baselines"):
        pins[name] = got
        PINS.write_text(json.dumps(dict(sorted(pins.items())), indent=1) + "\n")
        return
    if name not in pins:
        pytest.fail(f"{name}: its logs are not pinned in {PINS}; write them with "
                    "pytest --hil-update-baselines")
    changed = [f"{log}: {pins[name].get(log)} -> {digest}" for log, digest in got.items()
               if pins[name].get(log) != digest]
    missing = sorted(set(pins[name]) - set(got))
    assert not changed and not missing, (
        f"{name}: the bus logs differ from the pinned ones: " + "; ".join(changed)
        + (f"; not written: {', '.join(missing)}" if missing else ""))
