"""What a command's start-up imports. ``hil-bench COMMAND`` builds the parser of that command
alone (all of them for help or a mistyped command), so the scenario registry, the kernel,
SciPy and pyarrow are paid for by the commands that use them, not by ``decode`` on a ten-line
log."""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import bench.cli.main as main_module
from bench.cli.main import COMMANDS, modules_for, subcommands
from bench.contract.dbc import shipped_dbc

CHECK = """
import sys
from pathlib import Path
from bench.cli.main import main
log = Path(sys.argv[2])
log.write_text("(1.000000) can0 120#01020304\\n")
assert main(["decode", "--dbc", sys.argv[1], "--format", "jsonl", str(log)]) == 0
heavy = ("scipy", "pyarrow", "bench.scenarios.registry", "bench.bus.server.kernel")
print(" ".join(sorted(m for m in heavy if m in sys.modules)), file=sys.stderr)
"""


def test_a_text_decode_imports_no_scenario_no_kernel_no_scipy_no_pyarrow(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, "-c", CHECK, str(shipped_dbc("palexo_left.dbc")),
                           str(tmp_path / "one.log")], capture_output=True, text=True,
                          timeout=60, check=True)
    assert '"message": "Angle_AngleL1"' in done.stdout
    assert done.stderr.split() == []


def names_of(modules: tuple[object, ...]) -> list[str]:
    commands = argparse.ArgumentParser().add_subparsers()
    for module in modules:
        module.add_parser(commands)  # type: ignore[attr-defined]
    return sorted(commands.choices)


def test_each_command_is_built_from_its_own_module_alone() -> None:
    # every *_cmd module of the package is a command (one left out would vanish from the CLI)
    package = Path(main_module.__file__).parent
    assert sorted(COMMANDS.values()) == sorted(f.stem for f in package.glob("*_cmd.py"))
    assert names_of(subcommands()) == sorted(COMMANDS)
    for name in COMMANDS:
        assert names_of(modules_for(["-v", name, "--help"])) == [name], name
    assert names_of(modules_for(["--help"])) == sorted(COMMANDS)
    assert names_of(modules_for(["decod", "x"])) == sorted(COMMANDS)  # a mistake lists all
