"""The 15 PALExo nodes: motor drivers, angle sensors and information boards. Each samples its
inputs once per 4 ms cycle in a CPU-timer ISR and sends its DBC frame (AliveCounter and
checksum included), plus a 100 ms heartbeat. The motor driver's ISR runs 2.5 ms into the cycle,
after the master's commands have arrived, so a command reaches the cylinder in the cycle it
was computed in.

The motor drivers, the angle sensors and the information boards are C firmware (``palexo/c/``,
built with the numbers here: bench/systems/palexo/c_nodes.py); below is what the master, the
one Python node, shares with every node (its frames and its heartbeat).
"""

from __future__ import annotations

from bench.units import NS_PER_S
from firmware_emulators.boards.board import Board
from firmware_emulators.boards.spec import board_spec
from firmware_emulators.firmware.palexo.network import message
from firmware_emulators.firmware.sender import Sender, heartbeat

TX_HEARTBEAT = 1
MOTOR_PHASE_NS = 2_500_000
MOTOR_ISR_CYCLES = 12_000
# When the drivers' currents change: the end of their ISR (the plant's window starts there).
MOTOR_OUTPUT_NS = MOTOR_PHASE_NS + -(-MOTOR_ISR_CYCLES * NS_PER_S
                                     // board_spec("f28379d").clock_hz)
SENSOR_PHASE_NS = 0
SENSOR_ISR_CYCLES = 6_000
INFO_ISR_CYCLES = 8_000  # an information board's, from its timer to its frame
# The slide rheostat and the F28335's ADC: about 2 LSB of noise (bench's choice).
SEM_ADC_NOISE_V = 0.0015


def line_sender(board: Board, line: str, name: str, mailbox: int, module: str = "A") -> Sender:
    """The sender of the message ``name`` of ``line``'s DBC."""
    return Sender(board, message(line, name), mailbox, module)


def common(board: Board, line: str, name: str | None = None, module: str = "A",
           mailbox: int = TX_HEARTBEAT) -> None:
    """The heartbeat every node sends: NMT-style, operational."""
    heartbeat(board, message(line, f"Heartbeat_{name or board.name}"), module, mailbox)
