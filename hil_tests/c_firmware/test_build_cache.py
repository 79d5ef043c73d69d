"""What a cold build of a system's C boards compiles: the runtime once per board model and
variant, each DBC's generated C once (it uses none of a firmware's own defines), and each
firmware's own sources per board; boards built at once, the first failure in their order
reported."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.errors import FirmwareBuildError
from bench.systems.palexo.c_nodes import c_firmware
from firmware_emulators.boards.spec import board_spec
from firmware_emulators.c_firmware import CFirmware, build_all
from firmware_emulators.firmware.palexo.network import nodes
from hil_tests.c_firmware.c_systems import HEAD


def test_two_nodes_of_one_dbc_share_its_objects_and_the_runtimes(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HIL_BENCH_CACHE", str(tmp_path))
    specs = [spec for spec in nodes() if spec.firmware == "palexo-motor"][:2]
    firmwares = [c_firmware(spec) for spec in specs]
    assert firmwares[0] is not None and firmwares[1] is not None
    assert firmwares[0].defines != firmwares[1].defines  # (each node its own build)
    built = build_all([(f, board_spec("f28335")) for f in firmwares if f is not None])
    assert len(set(built)) == 2 and all(path.is_file() for path in built)
    names = [path.name for path in (tmp_path / "c-firmware").iterdir()]
    assert sum(name.startswith("runtime-") for name in names) == 1
    assert sum(name.startswith("dbc-objects-") for name in names) == 1


def test_the_first_failure_in_order_is_the_one_raised(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HIL_BENCH_CACHE", str(tmp_path / "cache"))
    sources = []
    for name, text in (("good", "void main(void)\n{\n    for (;;) {\n    }\n}\n"),
                       ("first", "void main(void)\n{\n    int x = ;\n}\n"),
                       ("second", "void main(void)\n{\n    int y = ;\n}\n")):
        path = tmp_path / f"{name}.c"
        path.write_text(HEAD + text)
        sources.append(CFirmware((path,)))
    with pytest.raises(FirmwareBuildError) as failed:
        build_all([(firmware, board_spec("f28379d")) for firmware in sources])
    assert "first.c" in str(failed.value) and "second.c" not in str(failed.value)
