"""C firmware for the tests, written as driverlib examples are: set-up in main(), then
EINT and a background loop; ISRs on CPU timers and CAN. ``timer_board(isr_body)`` is a board
whose CPU timer 0 interrupts every ``period_us`` and runs ``isr_body``, then acknowledges
the PIE group (unless told not to)."""

from __future__ import annotations

from hil_tests.c_firmware.c_systems import HEAD

TX_SETUP = ("    CAN_initModule(CANA_BASE);\n"
            "    CAN_setBitRate(CANA_BASE, DEVICE_SYSCLK_FREQ, 500000, 20);\n"
            "    CAN_setupMessageObject(CANA_BASE, 1, 0x{tx_id:X}, CAN_MSG_FRAME_STD,\n"
            "                           CAN_MSG_OBJ_TYPE_TX, 0, CAN_MSG_OBJ_NO_FLAGS, {length});\n")


def timer_board(isr_body: str, period_us: int = 1000, tx_id: int = 0x100, ack: bool = True,
                background: str = "", globals_: str = "", setup: str = "") -> str:
    ack_line = "    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);\n" if ack else ""
    return (HEAD + "#include <stddef.h>\n" + globals_ +
            "static uint16_t n;\n__interrupt void tickISR(void)\n{\n" + isr_body + ack_line +
            "}\n\nvoid main(void)\n{\n    Device_init();\n    Interrupt_initModule();\n"
            "    Interrupt_initVectorTable();\n" + TX_SETUP.format(tx_id=tx_id, length=2) +
            "    CAN_startModule(CANA_BASE);\n" + setup +
            "    Interrupt_register(INT_TIMER0, &tickISR);\n"
            f"    CPUTimer_setPeriod(CPUTIMER0_BASE, DEVICE_SYSCLK_FREQ / 1000000U * {period_us}U"
            " - 1U);\n"
            "    CPUTimer_setPreScaler(CPUTIMER0_BASE, 0);\n"
            "    CPUTimer_enableInterrupt(CPUTIMER0_BASE);\n"
            "    Interrupt_enable(INT_TIMER0);\n    CPUTimer_startTimer(CPUTIMER0_BASE);\n"
            "    EINT;\n    ERTM;\n    for (;;) {\n" + background + "    }\n}\n")


SEND_N = ("    uint16_t data[2] = {n & 0xFF, n >> 8};\n"
          "    CAN_sendMessage(CANA_BASE, 1, 2, data);\n    n++;\n")

# a board that acknowledges every frame (a lone sender gets no ACK and retransmits)
LISTENER = (HEAD + "void main(void)\n{\n    CAN_initModule(CANA_BASE);\n"
            "    CAN_setupMessageObject(CANA_BASE, 1, 0x7FF, CAN_MSG_FRAME_STD,\n"
            "                           CAN_MSG_OBJ_TYPE_RX, 0, CAN_MSG_OBJ_NO_FLAGS, 8);\n"
            "    CAN_startModule(CANA_BASE);\n    EINT;\n    for (;;) {\n    }\n}\n")


def level_plant(phase_ns: int = 500_000) -> str:
    """A Python board, ``Plant``, publishing the signal Plant.level: 0.1 k V from k ms +
    ``phase_ns`` on (k = 0, 1, ...); a C board's ADC reads it (``adc = { A0 = "Plant.level" }``)."""
    return ('''
def plant(board):
    board.outputs.bind("level", "Plant.level")
    k = [0]

    def publish():
        board.outputs.write(board.node.now, "level", 0.1 * k[0])
        k[0] += 1

    board.timer("publish", 1_000_000, publish, 100, first_ns=PHASE)
'''.replace("PHASE", str(phase_ns)))


def echo_isr(module: str = "A", name: str = "canISR") -> str:
    """CAN-``module``'s line-0 ISR: the data of object 1 (0x100) sent back on object 2
    (0x200)."""
    base = f"CAN{module}_BASE"
    return f"""
__interrupt void {name}(void)
{{
    uint32_t cause = CAN_getInterruptCause({base});
    if (cause == 1) {{
        uint16_t data[8];
        CAN_readMessage({base}, 1, data);
        CAN_sendMessage({base}, 2, 2, data);
        CAN_clearInterruptStatus({base}, 1);
    }}
    CAN_clearGlobalInterruptStatus({base}, CAN_GLOBAL_INT_CANINT0);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP9);
}}
"""


def echo_setup(module: str = "A", name: str = "canISR") -> str:
    """CAN-``module`` set up for :func:`echo_isr`: object 1 receives 0x100 with its interrupt,
    object 2 sends 0x200, the ISR on line 0."""
    base = f"CAN{module}_BASE"
    return f"""    CAN_initModule({base});
    CAN_setupMessageObject({base}, 1, 0x100, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_RX, 0,
                           CAN_MSG_OBJ_RX_INT_ENABLE, 8);
    CAN_setupMessageObject({base}, 2, 0x200, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_TX, 0,
                           CAN_MSG_OBJ_NO_FLAGS, 2);
    CAN_enableInterrupt({base}, CAN_INT_IE0);
    CAN_enableGlobalInterrupt({base}, CAN_GLOBAL_INT_CANINT0);
    CAN_startModule({base});
    Interrupt_register(INT_CAN{module}0, &{name});
    Interrupt_enable(INT_CAN{module}0);
"""
