/* What every C node of the bench's networks does the same way (docs/palexo.md, docs/knee.md,
 * docs/dbc-conventions.md):
 * its frames from its line's DBC, through the C that cantools generates from it; each cyclic
 * frame protected by a 4-bit AliveCounter and a CRC-8/SAE-J1850 checksum; an NMT-style
 * heartbeat every 100 ms.
 *
 * The build defines the node: DBC and DBC_UC (its line's generated code, palexo_left and
 * PALEXO_LEFT), NODE and NODE_UC (motor_l1 and MOTOR_L1); the runner derives them from the node's
 * name (bench/systems/palexo/c_nodes.py), and DBC_HEADER, the generated header to include. */
#ifndef PALEXO_NODE_H
#define PALEXO_NODE_H

#include <stdbool.h>
#include <stdint.h>

#include "device.h"
#include "driverlib.h"

#include DBC_HEADER

#define PASTE4(a, b, c, d) a##_##b##_##c##_##d
#define EXPAND4(a, b, c, d) PASTE4(a, b, c, d)
/* this node's message's generated names: MSG(motor_status, pack) is
 * palexo_left_motor_status_motor_l1_pack, ID(MOTOR_STATUS) its frame ID */
#define MSG(message, what) EXPAND4(DBC, message, NODE, what)
#define ID(message) EXPAND4(DBC_UC, message, NODE_UC, FRAME_ID)
/* its heartbeat's generated names (a build may name them whole: a node called Main, whose
 * name the runtime's -Dmain would rename) */
#ifndef HEARTBEAT_MSG
#define HEARTBEAT_MSG(what) MSG(heartbeat, what)
#define HEARTBEAT_ID ID(HEARTBEAT)
#endif

#define OBJ_CYCLIC 1U    /* the node's cyclic frame (the first object: it goes first) */
#define OBJ_HEARTBEAT 2U /* its heartbeat, on a node with one cyclic frame */
#define OPERATIONAL 2U

/* CRC-8/SAE-J1850 over the ID's low byte and every payload byte but the checksum's */
uint8_t node_checksum(uint32_t id, const uint8_t *payload, uint16_t length, uint16_t index);
bool node_checksum_ok(uint32_t id, const uint8_t *payload, uint16_t length, uint16_t index);

/* Hand a packed frame to its object unless the last one is still waiting (as a node that
 * checks its transmit request first); true if handed over. */
bool node_send(uint32_t obj, const uint8_t *payload, uint16_t length);

/* A packed cyclic frame with its checksum put in its last byte, handed to ``obj`` as
 * node_send does; true if handed over (its AliveCounter then counts one). */
bool node_send_protected(uint32_t obj, uint32_t id, uint8_t *payload, uint16_t length);

/* The heartbeat from message object ``obj`` every 100 ms of CPU timer ``timer_base``
 * (CPUTIMER0_BASE, 1 or 2: INT_TIMER0, 1 or 2), from bus time 0 on. */
void node_start_heartbeat(uint32_t obj, uint32_t timer_base);

/* CPU timer 0 interrupting every ``period_us`` with ``isr`` (INT_TIMER0); started by the
 * caller. (A macro: the ISR is registered under its own name, which isr_cycles names.) */
#define NODE_SETUP_CYCLE(isr, period_us)              \
    do {                                              \
        Interrupt_register(INT_TIMER0, &isr);         \
        node_setup_cycle_timer(period_us);            \
    } while (0)
void node_setup_cycle_timer(uint32_t period_us);

/* ADC-A's SOC0 and SOC1 (ADCIN0, ADCIN1, sample window ``window``), forced by software, the
 * end of SOC1 interrupting (ADCINT1: INT_ADCA1) with ``isr``: the information boards' and the
 * EHA's pattern, a timer ISR that forces both and an end-of-conversion ISR that uses them. (A
 * macro: the ISR is registered under its own name, which isr_cycles names.) */
#define NODE_SETUP_TWO_CONVERSIONS(isr, window)    \
    do {                                            \
        node_setup_two_conversions(window);         \
        Interrupt_register(INT_ADCA1, &isr);        \
        Interrupt_enable(INT_ADCA1);                \
    } while (0)
void node_setup_two_conversions(uint32_t window);

/* CAN-A at 1 Mbit/s, with the cyclic frame's object (the heartbeat's is the heartbeat's). */
void node_setup_can(uint32_t cyclic_id, uint16_t cyclic_length);

#endif
