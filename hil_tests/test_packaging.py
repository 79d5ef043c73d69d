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
