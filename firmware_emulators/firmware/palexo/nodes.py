"""The 15 PALExo nodes: motor drivers, angle sensors and information boards. Each samples its
inputs once per 4 ms cycle in a CPU-timer ISR and sends its DBC frame (AliveCounter and
checksum included), plus a 100 ms heartbeat. The motor driver's ISR runs 2.5 ms into the cycle,
after the master's commands have arrived, so a command reaches the cylinder in the cycle it
was computed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from bench.contract.e2e import valid_checksum
from bench.units import NS_PER_S
from firmware_emulators.boards.board import Board
from firmware_emulators.boards.spec import board_spec
from firmware_emulators.firmware.palexo.control import SpeedLoop
from firmware_emulators.firmware.palexo.network import CYCLE_NS, message
from firmware_emulators.firmware.sender import Sender, heartbeat
from firmware_emulators.hal.encoder import AbsoluteEncoder, EncoderFault, decode_frame
from firmware_emulators.plant.palexo import params as P
from firmware_emulators.plant.palexo import physics

TX_CYCLIC, TX_HEARTBEAT, RX_COMMAND = 0, 1, 16
MOTOR_PHASE_NS = 2_500_000
MOTOR_ISR_CYCLES = 12_000
# When the drivers' currents change: the end of their ISR (the plant's window starts there).
MOTOR_OUTPUT_NS = MOTOR_PHASE_NS + -(-MOTOR_ISR_CYCLES * NS_PER_S
                                     // board_spec("f28379d").clock_hz)
SENSOR_PHASE_NS = 0
SENSOR_ISR_CYCLES = 6_000
# The drivers' velocity loop, run in their 4 ms ISR (a real servo drive runs it at kHz; at
# 250 Hz it is slower than the drive the paper had: docs/palexo.md). Gains: the bench's choice
# for the 1.5 kg rod at 20 N/A: bandwidth kp x 20 N/A / 1.5 kg = 107 rad/s (twice it rings at
# 3000 r/min), and an integral that builds the 3 A of static friction within about 50 ms at
# 20 mm/s of speed error.
SPEED_KP = 8.0  # A per m/s
SPEED_KI = 3000.0  # A per m
# The slide rheostat and the F28335's ADC: about 2 LSB of noise (bench's choice).
SEM_ADC_NOISE_V = 0.0015


def line_sender(board: Board, line: str, name: str, mailbox: int, module: str = "A") -> Sender:
    """The sender of the message ``name`` of ``line``'s DBC."""
    return Sender(board, message(line, name), mailbox, module)


def common(board: Board, line: str, name: str | None = None, module: str = "A",
           mailbox: int = TX_HEARTBEAT) -> None:
    """The heartbeat every node sends: NMT-style, operational."""
    heartbeat(board, message(line, f"Heartbeat_{name or board.name}"), module, mailbox)


def angle_sensor(board: Board) -> None:
    line = board.param("line", "palexo.left")
    board.inputs.bind("angle0", f"{board.name}.angle0")
    encoder = AbsoluteEncoder(lambda t: board.inputs.get("angle0"))
    board.spi("A").attach(0, encoder)
    sender = line_sender(board, line, f"Angle_{board.name}", TX_CYCLIC)

    def isr() -> None:
        frame = int.from_bytes(board.spi("A").transfer(0), "big") >> 6
        try:
            counts, status = decode_frame(frame), 0
        except EncoderFault:
            counts, status = 0, 1
        degrees = counts * 360.0 / 4096
        sender.send({"Angle": degrees - 360.0 if degrees >= 180.0 else degrees,
                     "Status": status})

    board.timer("sample", CYCLE_NS, isr, SENSOR_ISR_CYCLES, first_ns=CYCLE_NS + SENSOR_PHASE_NS)
    common(board, line)


def info_board(board: Board) -> None:
    line = board.param("line", "palexo.left")
    board.adc.noise_v = SEM_ADC_NOISE_V
    for k in (1, 2):
        board.inputs.bind(f"sem{k}", f"{board.name}.sem{k}")
        board.adc.connect(k - 1, f"sem{k}")
    for switch in ("wearer_on_shoe", "shoe_on_ground"):
        board.inputs.bind(switch, f"{board.name}.{switch}")
    sender = line_sender(board, line, f"Info_{board.name}", TX_CYCLIC)
    full = (1 << 12) - 1

    def force(code: int) -> float:
        compression = (code / full - 0.5) * 2 * P.RHEOSTAT_RANGE
        return max(-1000.0, min(1000.0, physics.sem_force(compression)))

    def isr() -> None:
        codes = board.adc.sample(board.node.now)
        sender.send({"SemForceFront": force(codes[0]), "SemForceRear": force(codes[1]),
                     "WearerOnShoe": round(board.inputs.get("wearer_on_shoe")),
                     "ShoeOnGround": round(board.inputs.get("shoe_on_ground"))})

    board.timer("sample", CYCLE_NS, isr, 8_000, first_ns=CYCLE_NS + SENSOR_PHASE_NS)
    common(board, line)


@dataclass
class DriverCommand:
    """The last valid command: a current (A), or a speed (m/s) for the velocity loop."""

    current: float = 0.0
    speed: float | None = None
    stale: int = 99  # cycles since the last valid command

    def take(self, signals: dict[str, Any], stale: int = 0) -> None:
        on = signals["Enable"] in ("on", 1)
        speed_mode = on and signals["ControlMode"] in ("speed", 1)
        self.current = float(signals.get("CurrentCommand", 0.0)) if on else 0.0
        self.speed = float(signals["SpeedCommand"]) / 1000 if speed_mode else None
        self.stale = stale


def motor_driver(board: Board) -> None:
    """Current (torque) mode: the commanded current, limited, to the cylinder's motor (the
    loop's dynamics are the plant's first-order current response). Speed mode: the velocity
    loop's current for the commanded speed. Zero when disabled or when no valid command came
    for 3 cycles. Reports position, speed, current and faults."""
    line = board.param("line", "palexo.left")
    for pin in ("position", "speed", "current"):
        board.inputs.bind(pin, f"{board.name}.{pin}")
    board.outputs.bind("current_cmd", f"{board.name}.current_cmd")
    command = message(line, f"MotorCommand_{board.name}")
    can = board.can_module("A")
    can.configure_rx(RX_COMMAND, command.frame_id)
    sender = line_sender(board, line, f"MotorStatus_{board.name}", TX_CYCLIC)
    held = DriverCommand()
    loop = SpeedLoop(SPEED_KP, SPEED_KI, P.CURRENT_LIMIT)

    def isr() -> None:
        frame = can.read(RX_COMMAND)
        if frame is not None and valid_checksum(command, frame.data):
            held.take(command.decode(frame.data))
        else:
            held.stale += 1
        if held.stale >= 3:
            held.take({"Enable": 0, "ControlMode": 0, "CurrentCommand": 0.0}, stale=held.stale)
        if held.speed is None:
            loop.integral = 0.0
            current = held.current
        else:
            current = loop.step(CYCLE_NS / NS_PER_S, held.speed, board.inputs.get("speed"))
        current = max(-P.CURRENT_LIMIT, min(P.CURRENT_LIMIT, current))
        board.cpu.emit(lambda t: board.outputs.write(t, "current_cmd", current))
        position = board.inputs.get("position")
        low, high = P.STROKE
        at_limit = position <= low + 1e-4 or position >= high - 1e-4
        measured = board.inputs.get("current")
        speed = max(-1000.0, min(1000.0, board.inputs.get("speed") * 1000))
        sender.send({"Position": position * 1000, "Speed": speed,
                     "Current": max(-20.0, min(20.0, measured)),
                     "Fault": 5 if at_limit else 1 if math.fabs(measured) > 19.9 else 0})

    board.timer("control", CYCLE_NS, isr, MOTOR_ISR_CYCLES, first_ns=CYCLE_NS + MOTOR_PHASE_NS)
    common(board, line)
