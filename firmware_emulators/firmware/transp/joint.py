"""A TRANSP joint node (a TMS320F28335, the bench's choice: the paper names no board): one
joint's sensors and its motor driver, on the network's one line.

Every cycle (a CPU-timer ISR, 2 ms by default; ``period_us``) it converts the potentiometer
(ADC 0), the strain-gauge bridge (ADC 1) and, on an ankle node, the insole's heel and toe FSRs
(ADC 4, 5), and sends ``Joint_<node>``. It then applies the newest valid command of its leg's
``CurrentCommand_<leg>`` frame: the current set-point and the enable line to the motor driver
(``<node>.current_set`` in A, ``<node>.enable`` 0/1). Every 10 ms it sends the driver's current
and speed monitors (ADC 2, 3) in ``Drive_<node>``, and every 100 ms its heartbeat.

The node closes no loop: the host does (TRANSP §II.D). Supervision is the node's one
decision: no valid command for 20 ms and it unpowers its motor until commands come back, so a
host that stops (a crash, a cable pulled) leaves the exoskeleton free rather than stiff.
"""

from __future__ import annotations

from typing import Any

from bench.contract.codec import codec
from bench.contract.e2e import valid_checksum
from firmware_emulators.boards.board import Board
from firmware_emulators.firmware.sender import Sender, heartbeat
from firmware_emulators.firmware.transp.network import (
    DEFAULT_PERIOD_NS,
    DRIVE_PERIOD_NS,
    SUPERVISION_NS,
    leg_and_joint,
    message,
)
from firmware_emulators.plant.transp import params as P

TX_JOINT, TX_HEARTBEAT, TX_DRIVE, RX_COMMAND = 0, 1, 2, 16
ISR_CYCLES = 9_000  # 60 us at 150 MHz: up to six conversions, one command, one frame
DRIVE_CYCLES = 2_500
INPUTS = ("pot", "torque", "current_monitor", "speed_monitor", "fsr_heel", "fsr_toe")


def setup(board: Board) -> None:
    leg, joint = leg_and_joint(board.name)
    ankle = joint == "Ankle"
    period_ns = round(board.param("period_us", DEFAULT_PERIOD_NS / 1000) * 1000)
    for channel, pin in enumerate(INPUTS if ankle else INPUTS[:4]):
        board.inputs.bind(pin, f"{board.name}.{pin}")
        board.adc.connect(channel, pin)
    for pin in ("current_set", "enable"):
        board.outputs.bind(pin, f"{board.name}.{pin}")
    command = message(f"CurrentCommand_{leg}")
    can = board.can_module("A")
    can.configure_rx(RX_COMMAND, command.frame_id)
    sensors = Sender(board, message(f"Joint_{board.name}"), TX_JOINT)
    drive = Sender(board, message(f"Drive_{board.name}"), TX_DRIVE)
    state: dict[str, Any] = {"current": 0.0, "enable": False, "valid_ns": None}
    volts = board.adc.volts

    def cycle() -> None:
        now = board.node.now
        codes = board.adc.sample(now)
        signals = {"Angle": P.from_bipolar(volts(codes[0]), P.POT_RANGE_DEG / 2),
                   "SensorTorque": P.from_bipolar(volts(codes[1]), P.TORQUE_RANGE_NM)}
        if ankle:
            scale = P.FSR_FULL_SCALE_KGF / P.ADC_FULL_SCALE_V
            signals.update(FsrHeel=volts(codes[4]) * scale, FsrToe=volts(codes[5]) * scale)
        sensors.send(signals)
        frame = can.read(RX_COMMAND)
        if frame is not None and valid_checksum(command, frame.data):
            decoded = codec(command).decode(frame.data)
            state.update(current=float(decoded[f"{joint}Current"]),
                         enable=bool(decoded["Enable"]), valid_ns=now)
        if state["valid_ns"] is None or now - state["valid_ns"] >= SUPERVISION_NS:
            state.update(current=0.0, enable=False)
        current, enable = state["current"], float(state["enable"])

        def drive_outputs(t: int) -> None:
            board.outputs.write(t, "current_set", current)
            board.outputs.write(t, "enable", enable)

        board.cpu.emit(drive_outputs)

    def monitors() -> None:
        codes = board.adc.results
        drive.send({"MotorCurrent": P.from_bipolar(volts(codes[2]), P.CURRENT_MONITOR_A),
                    "MotorSpeed": round(P.from_bipolar(volts(codes[3]),
                                                       P.SPEED_MONITOR_RPM))})

    board.timer("control", period_ns, cycle, ISR_CYCLES, first_ns=period_ns)
    board.timer("drive", DRIVE_PERIOD_NS, monitors, DRIVE_CYCLES,
                first_ns=DRIVE_PERIOD_NS + period_ns // 2)
    heartbeat(board, message(f"Heartbeat_{board.name}"), mailbox=TX_HEARTBEAT)
