"""The PALExo master: a TMS320F28335 at 250 Hz on both lines (eCAN-A left, eCAN-B right).

Each 4 ms cycle (a CPU-timer ISR 1 ms into the cycle, after the sensor frames of the cycle
have arrived) it reads the latest angle, information-board and motor-status frames, decides
stance or swing per leg from the shoe-on-ground switch, computes each chain's target force
(0 in swing; in stance the upper body's weight and the host's load, shared by the stance
chains and divided by each chain's inclination from the angle sensors), runs the selected
force-following law per chain and sends the four motor commands. The host selects the mode,
the law (PID, SMC, SMC with the disturbance observer) and the friction compensation with
``HostCommand``.

Supervision: every node's cyclic frame must be new and valid in each cycle (its checksum, and
an angle sensor's ``Status`` clear: a frame that flags an encoder fault carries no angle); a
node without one for 3 consecutive cycles puts the master in its safe state (currents zero,
enable off) and ``MasterStatus`` names it; until then its last valid values are used. The
ISR's cost is declared per task, so the CPU load is visible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from bench.contract.codec import codec
from bench.contract.e2e import valid_checksum
from bench.errors import ConfigError
from firmware_emulators.boards.board import Board
from firmware_emulators.firmware.palexo.force_control import (
    CONTROLLERS,
    ChainForceControl,
    Command,
)
from firmware_emulators.firmware.palexo.identify import SpeedSchedule
from firmware_emulators.firmware.palexo.network import CYCLE_NS, LINES, message, nodes
from firmware_emulators.firmware.palexo.nodes import common, line_sender
from firmware_emulators.plant.palexo import params as P
from firmware_emulators.plant.palexo import physics
from firmware_emulators.stribeck import PAPER_FRICTION, Stribeck

PHASE_NS = 1_000_000
TX_FIRST = 24
STATUS_EVERY = 5  # cycles: MasterStatus at 20 ms
SILENT_CYCLES = 3
ARM_CYCLES = 25  # supervision starts 100 ms after boot
MODES = ("idle", "swing_following", "friction_test", "squat", "walk", "safe", "identify")
# Declared cycle costs (C28x cycles at 150 MHz)
COST_BASE = 9_000  # entry, mailbox scan, host command
COST_PER_FRAME = 600  # one received frame: checksum and unpacking
COST_PER_CHAIN = 21_000  # kinematics, target force, the control law with its observer
COST_SUPERVISION = 400  # per node
COST_TX = 1_500  # per frame sent


@dataclass
class Leg:
    side: str
    module: str
    chains: list[ChainForceControl] = field(default_factory=list)


class Master:
    def __init__(self, board: Board) -> None:
        self.board = board
        self.mode, self.load = "idle", 0.0
        self.controller = board.param("controller", "smc-dob")
        self.compensation = board.param("compensation", "identified")
        self.safe, self.fault_node = False, 0
        self.extra_cycles = board.param("extra_cycles", 0)  # a slower firmware variant
        self.cycles, self.frames = 0, 0
        self.rx: dict[str, tuple[str, int, Any]] = {}  # message -> module, mailbox, spec
        self.latest: dict[str, dict[str, Any]] = {}
        self.silent = {spec.name: 0 for spec in nodes()}
        self.node_ids = {spec.name: spec.node_id for spec in nodes()}
        self.legs = [Leg(side, module) for side, module in (("L", "A"), ("R", "B"))]
        friction = friction_parameters(board.param("friction", ""))
        bound = board.param("switching_bound", "")  # a variant: the SMC's switching bound, N
        for leg in self.legs:
            leg.chains = [ChainForceControl(self.controller, self.compensation, friction,
                                            switching_bound=float(bound) if bound else None)
                          for _ in (1, 2)]
        self.identification = SpeedSchedule()
        boxes = {"A": 0, "B": 0}  # receive mailboxes from 0 up, transmit from TX_FIRST up
        for spec in nodes():
            module = "A" if spec.line == LINES["L"] else "B"
            self._receive(module, spec.line, spec.cyclic_message, boxes[module])
            boxes[module] += 1
        self._receive("A", LINES["L"], "HostCommand", boxes["A"])
        self.commands = {f"Motor{leg.side}{k}": line_sender(
            board, LINES[leg.side], f"MotorCommand_Motor{leg.side}{k}", TX_FIRST + k, leg.module)
            for leg in self.legs for k in (1, 2)}
        self.status = line_sender(board, LINES["L"], "MasterStatus", TX_FIRST + 3, "A")
        common(board, LINES["L"], "Master", "A", TX_FIRST + 4)
        common(board, LINES["R"], "Master", "B", TX_FIRST + 4)
        self.isr = board.timer("control", CYCLE_NS, self.cycle, self.cost,
                               first_ns=CYCLE_NS + PHASE_NS)

    def _receive(self, module: str, line: str, name: str, box: int) -> None:
        spec = message(line, name)
        self.board.can_module(module).configure_rx(box, spec.frame_id)
        self.rx[name] = (module, box, spec)

    def cost(self) -> int:
        return (self.extra_cycles + COST_BASE + COST_PER_FRAME * self.frames + COST_PER_CHAIN * 4
                + COST_SUPERVISION * len(self.silent) + COST_TX * 5)

    def read_frames(self) -> None:
        self.frames = 0
        for name, (module, box, spec) in self.rx.items():
            frame = self.board.can_module(module).read(box)
            decoded = (codec(spec).decode(frame.data) if frame is not None
                       and valid_checksum(spec, frame.data) else None)
            if decoded is None or decoded.get("Status", 0):  # an angle sensor's own fault flag
                if name != "HostCommand":
                    node = name.split("_", 1)[1]
                    self.silent[node] += 1  # its last valid values are kept meanwhile
                continue
            self.frames += 1
            self.latest[name] = decoded
            if name != "HostCommand":
                self.silent[name.split("_", 1)[1]] = 0

    def host_command(self) -> None:
        command = self.latest.pop("HostCommand", None)
        if command is None:
            return
        self.mode = MODES[int(command["Mode"])]
        controller = CONTROLLERS[int(command["Controller"])]
        compensation = ("none", "constant", "identified")[int(command["FrictionCompensation"])]
        self.load = float(command["LoadMass"])
        if (controller, compensation) != (self.controller, self.compensation):
            self.controller, self.compensation = controller, compensation
            for leg in self.legs:
                for chain in leg.chains:
                    chain.select(controller, compensation)

    def supervise(self) -> None:
        if self.safe or self.cycles < ARM_CYCLES:
            return
        for node, silent in self.silent.items():
            if silent >= SILENT_CYCLES:
                self.safe, self.fault_node = True, self.node_ids[node]
                for sender in self.commands.values():
                    sender.abort()  # a command still waiting (a starved line) must not go out
                return

    def value(self, name: str, signal: str, default: float = 0.0) -> float:
        return float(self.latest.get(name, {}).get(signal, default))

    def motor_commands(self) -> dict[str, Command]:
        out: dict[str, Command] = {}
        active = self.mode in ("swing_following", "squat", "walk")
        stance_legs = [leg for leg in self.legs
                       if self.value(f"Info_Info{leg.side}", "ShoeOnGround") >= 1]
        weight = (P.NOMINAL.upper_mass + self.load) * P.G
        for leg in self.legs:
            stance = leg in stance_legs and self.mode in ("squat", "walk")
            angles = [self.value(f"Angle_Angle{leg.side}{k}", "Angle") for k in (1, 3, 4)]
            geometry_now = physics.chains(*angles)
            for k, chain in enumerate(leg.chains, start=1):
                motor = f"Motor{leg.side}{k}"
                force = self.value(f"Info_Info{leg.side}",
                                   "SemForceFront" if k == 1 else "SemForceRear")
                speed = self.value(f"MotorStatus_{motor}", "Speed") / 1000
                if self.mode in ("friction_test", "identify"):
                    if motor == "MotorL1":  # the rig: the left front cylinder alone
                        out[motor] = (chain.torque_only(speed, force)
                                      if self.mode == "friction_test"
                                      else self.identification.command(self.cycles))
                    continue
                if not active:
                    continue
                target = 0.0
                if stance:
                    share = weight / (2 * len(stance_legs))
                    target = share / max(0.2, math.cos(geometry_now[k - 1][1]))
                out[motor] = chain.step(force, speed, target)
        return out

    def cycle(self) -> None:
        self.cycles += 1
        self.read_frames()
        self.host_command()
        self.supervise()
        commands = {} if self.safe else self.motor_commands()
        enable = not self.safe and self.mode not in ("idle", "safe")
        for motor, sender in self.commands.items():
            command = commands.get(motor, IDLE) if enable else IDLE
            if command.mode == "speed":
                sender.send({"ControlMode": 1, "Enable": 1,
                             "SpeedCommand": max(-1000.0, min(1000.0, command.value * 1000))})
            else:
                sender.send({"ControlMode": 0, "Enable": int(enable and motor in commands),
                             "CurrentCommand": max(-20.0, min(20.0, command.value))})
        if self.cycles % STATUS_EVERY == 0:
            cpu = self.board.cpu
            overruns = self.isr.overruns
            self.status.send({
                "Mode": MODES.index("safe") if self.safe else MODES.index(self.mode),
                "Controller": CONTROLLERS.index(self.controller),
                "SafeState": int(self.safe), "FaultNode": self.fault_node,
                "LoopOverruns": min(overruns, 65535),
                "CpuLoad": min(100.0, round(cpu.load * 200) / 2)})


def friction_parameters(text: str) -> Stribeck:
    """The friction model the master compensates with: the eight parameters of Eq. 36 as the
    host identified them (comma-separated), or the paper's Eq. 42 when none were given."""
    if not text:
        return PAPER_FRICTION
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 8:
        raise ConfigError(f"friction={text!r}: give the 8 numbers of Eq. 36, comma-separated "
                          "(Fc+, Fs+, alpha+, Vs+, Fc-, Fs-, alpha-, Vs-)")
    return Stribeck(*values)


IDLE = Command("current", 0.0)


def setup(board: Board) -> None:
    Master(board)
