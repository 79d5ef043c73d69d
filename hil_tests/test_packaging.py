"""What the wheel carries: the packages pyproject.toml selects (the DBC files as package data
are checked by the wheel install of .ci/run)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import setuptools

ROOT = Path(__file__).resolve().parents[1]


def test_the_wheel_carries_the_bench_and_the_firmware_and_nothing_else_at_top_level() -> None:
    """``include = ["bench*"]`` also matched ``benchmarks``, which landed in site-packages."""
    find = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"][
        "packages"]["find"]
    packages = setuptools.find_namespace_packages(str(ROOT), include=find["include"])  # as pip
    assert {name.split(".")[0] for name in packages} == {"bench", "firmware_emulators"}
    assert "bench.decode" in packages and "firmware_emulators.hal" in packages


def test_the_wheel_carries_what_a_c_board_is_compiled_from() -> None:
    """C firmware is compiled at run time against the bench's driverlib and runtime, from the
    installed package: every header and source under c_board, every seed system's C nodes, and
    the E2E checksum the model compiles in must be package data."""
    import fnmatch

    data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"][
        "package-data"]
    for package, folders in (("firmware_emulators", ["c_board", "firmware"]),  # (every node's C)
                             ("bench", ["contract"])):
        base = ROOT / package
        files = [p.relative_to(base).as_posix() for folder in folders
                 for p in (base / folder).rglob("*")
                 if p.suffix in {".c", ".h"} and not p.name.startswith("_")]
        assert len(files) >= (20 if package == "firmware_emulators" else 1)
        missing = [f for f in files
                   if not any(fnmatch.fnmatchcase(f, pattern) for pattern in data[package])]
        assert missing == [], package
