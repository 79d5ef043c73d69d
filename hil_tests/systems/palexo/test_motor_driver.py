"""The PALExo motor driver's C firmware (firmware_emulators/firmware/palexo/c/motor_driver.c)
on a rod of its own: a Python board stands for the cylinder (1.5 kg at 20 N/A against 60 N of
Coulomb friction, stepped every 1 ms) and for the master (a speed command every cycle, E2E
protected). The velocity loop holds the commanded speed with the friction's current, and its
integral does not wind up while the rod is held against a stop: reversed, the current follows
within a few cycles, where an unbounded integral would hold it for a second."""

from __future__ import annotations

from pathlib import Path

import can

from bench.contract.dbc import load_dbc, shipped_dbc
from bench.systems.palexo.c_nodes import c_firmware
from bench.systems.runner import run_system
from bench.systems.toml_file import load_system
from firmware_emulators.firmware.palexo.network import nodes

ROD = '''
from bench.errors import ConfigError
from firmware_emulators.firmware.palexo.network import message
from firmware_emulators.firmware.sender import Sender

MASS, FORCE_PER_AMP, FRICTION = 1.5, 20.0, 60.0


def rod(board):
    """The cylinder (held at its position from HOLD_S to RELEASE_S) and the master's speed
    command: +100 mm/s, then -100 mm/s from REVERSE_S on."""
    hold, release = board.param("hold_s", 99.0), board.param("release_s", 99.0)
    reverse = board.param("reverse_s", 99.0)
    for pin in ("position", "speed", "current"):
        board.outputs.bind(pin, "MotorL1." + pin)
    board.inputs.bind("command", "MotorL1.current_cmd")
    state = {"x": 0.1, "v": 0.0, "i": 0.0}
    sender = Sender(board, message("palexo.left", "MotorCommand_MotorL1"), 0)

    def step():
        now = board.node.now / 1e9
        try:
            state["i"] = board.inputs.get("command")
        except ConfigError:  # (no value published yet)
            state["i"] = 0.0
        drive = FORCE_PER_AMP * state["i"]
        v = state["v"]
        if hold <= now < release:
            v = 0.0
        elif v == 0.0 and abs(drive) <= FRICTION:
            v = 0.0
        else:
            friction = FRICTION if (v > 0 or (v == 0 and drive > 0)) else -FRICTION
            v += 0.001 * (drive - friction) / MASS
        state["v"], state["x"] = v, state["x"] + 0.001 * v
        for pin, key in (("position", "x"), ("speed", "v"), ("current", "i")):
            board.outputs.write(board.node.now, pin, state[key])

    def command():
        speed = -100.0 if board.node.now / 1e9 >= reverse else 100.0
        sender.send({"Enable": 1, "ControlMode": 1, "SpeedCommand": speed})

    board.timer("rod", 1_000_000, step, 100, first_ns=0)
    board.timer("command", 4_000_000, command, 100, first_ns=5_000_000)
'''


def run(directory: Path, **params: float) -> list[tuple[float, float, float]]:
    """(time s, speed mm/s, current A) of each MotorStatus_MotorL1."""
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "rod_fw.py").write_text(ROD)
    spec = next(n for n in nodes() if n.name == "MotorL1")
    firmware = c_firmware(spec)
    assert firmware is not None
    table = ("{ c = [" + ", ".join(f'"{p}"' for p in firmware.sources) + "], include = [" +
             ", ".join(f'"{p}"' for p in firmware.include) + "], dbc = [" +
             ", ".join(f'"{p}"' for p in firmware.dbc) + "], defines = { " +
             ", ".join(f"{k} = {v!r}" if '"' not in v else f"{k} = '{v}'"
                       for k, v in firmware.defines) + " } }")
    extra = ", ".join(f'{k} = "{v}"' for k, v in params.items())
    path = directory / "system.toml"
    path.write_text(
        f'name = "driver"\nduration = 2.0\npythonpath = ["."]\n\n[[line]]\nname = "palexo.left"\n'
        f'bitrate = 1000000\ndbc = "{shipped_dbc("palexo_left.dbc")}"\n\n'
        '[[board]]\nname = "Rod"\nmodel = "f28335"\nfirmware = "rod_fw:rod"\n'
        f'can = {{ A = "palexo.left" }}\nparams = {{ {extra} }}\n\n'
        '[[board]]\nname = "MotorL1"\nmodel = "f28379d"\ncan = { A = "palexo.left" }\n'
        f"firmware = {table}\n")
    done = run_system(load_system(path), directory)
    status = load_dbc(shipped_dbc("palexo_left.dbc")).get_message_by_name("MotorStatus_MotorL1")
    out = []
    for m in can.LogReader(str(done.log_path)):
        if m.arbitration_id == status.frame_id and not m.is_error_frame:
            signals = status.decode(m.data)
            out.append((m.timestamp, float(signals["Speed"]), float(signals["Current"])))
    return out


def test_the_c_drivers_speed_loop_holds_a_speed_with_the_frictions_current(
        tmp_path: Path) -> None:
    late = [(v, i) for t, v, i in run(tmp_path) if t > 1.0]
    assert len(late) > 200
    assert all(abs(v - 100.0) <= 1.0 for v, _ in late)  # mm/s
    assert all(abs(i - 3.0) <= 0.06 for _, i in late)  # 60 N / 20 N/A


def test_the_c_drivers_integral_does_not_wind_up_against_a_stop(tmp_path: Path) -> None:
    """Held from 0.5 s, the command reversed at 1.5 s and the rod still held until 1.9 s: the
    speed error is -0.1 m/s from then on, the integral falls by 3000 x 0.1 x 0.004 = 1.2 A a
    cycle from the limit, and the current (integral - 8 x 0.1 A) turns negative in the 17th
    cycle, 68 ms after; an integral wound up for a second (300 A) would take a second."""
    status = run(tmp_path, hold_s=0.5, release_s=1.9, reverse_s=1.5)
    held = [i for t, _, i in status if 1.0 < t < 1.5]
    assert held and all(i == 20.0 for i in held)  # saturated at the current limit
    reversed_at = next(t for t, _, i in status if 1.5 <= t < 1.9 and i < 0)
    assert abs(reversed_at - 1.5 - 17 * 0.004) <= 0.004  # (within the cycle's phase)
