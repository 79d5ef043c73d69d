"""The two-board example with its controller in C (examples/c_board): the same bus log as
the Python controller's, byte for byte, run after run."""

from __future__ import annotations

import json
import re
from pathlib import Path

from hil_tests.c_firmware.c_systems import ROOT, frames, up

EXAMPLES = ROOT / "examples"


def test_the_c_controller_gives_the_python_controllers_log(tmp_path: Path) -> None:
    logs = []
    for example in ("c_board", "two_boards", "c_board"):
        log, report = tmp_path / f"{len(logs)}.blf", tmp_path / f"{len(logs)}.json"
        done = up(EXAMPLES / example / "system.toml", "--duration", "0.5", "--log", log,
                  "--report", report)
        assert done.returncode == 0, done.stdout + done.stderr
        # the boards table says what a C board's main() did: the example's idles after set-up
        main_column = re.search(r"Controller .*│ (\S.*\S) +│\n", done.stdout)
        assert (main_column and main_column[1]) == ("idle, 2 turns" if example == "c_board"
                                                    else None)
        logs.append(log.read_bytes())
    assert logs[0] == logs[1] == logs[2]
    assert len(frames(tmp_path / "0.blf")) == 98  # 49 sensor values and 49 commands
    controller = json.loads(report.read_text())["timing"]["boards"]["Controller"]
    # its 5,000-cycle ISR every 10 ms on the 200 MHz F28379D: 25 us of every 10 ms
    assert abs(controller["cpu_load_percent"] - 0.25) < 0.01, controller
