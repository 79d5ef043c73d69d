/* The PALExo nodes' common firmware: E2E protection, transmission, the heartbeat (node.h). */
#include "node.h"

static uint8_t crc_table[256];

static void make_table(void)
{
    for (int byte = 0; byte < 256; byte++) {
        uint8_t crc = (uint8_t)byte;
        for (int bit = 0; bit < 8; bit++) crc = (uint8_t)(crc & 0x80U ? (crc << 1) ^ 0x1DU : crc << 1);
        crc_table[byte] = crc;
    }
}

uint8_t node_checksum(uint32_t id, const uint8_t *payload, uint16_t length, uint16_t index)
{
    if (!crc_table[1]) make_table();
    uint8_t crc = crc_table[0xFFU ^ (id & 0xFFU)];
    for (uint16_t i = 0; i < length; i++)
        if (i != index) crc = crc_table[crc ^ payload[i]];
    return crc ^ 0xFFU;
}

bool node_checksum_ok(uint32_t id, const uint8_t *payload, uint16_t length, uint16_t index)
{
    return length > index && payload[index] == node_checksum(id, payload, length, index);
}

bool node_send(uint32_t obj, const uint8_t *payload, uint16_t length)
{
    if (CAN_getTxRequests(CANA_BASE) & (1UL << (obj - 1U))) return false;
    uint16_t words[8];
    for (uint16_t i = 0; i < length; i++) words[i] = payload[i];
    CAN_sendMessage(CANA_BASE, obj, length, words);
    return true;
}

__interrupt void heartbeatISR(void)
{
    struct MSG(heartbeat, t) beat = {.node_state = OPERATIONAL};
    uint8_t payload[8];
    int length = MSG(heartbeat, pack)(payload, &beat, sizeof payload);
    node_send(OBJ_HEARTBEAT, payload, (uint16_t)length);
}

void node_setup_can(uint32_t cyclic_id, uint16_t cyclic_length)
{
    CAN_initModule(CANA_BASE);
    CAN_setBitRate(CANA_BASE, DEVICE_SYSCLK_FREQ, 1000000, 20);
    CAN_setupMessageObject(CANA_BASE, OBJ_CYCLIC, cyclic_id, CAN_MSG_FRAME_STD,
                           CAN_MSG_OBJ_TYPE_TX, 0, CAN_MSG_OBJ_NO_FLAGS, cyclic_length);
}

void node_start_heartbeat(void)
{
    CAN_setupMessageObject(CANA_BASE, OBJ_HEARTBEAT, ID(HEARTBEAT), CAN_MSG_FRAME_STD,
                           CAN_MSG_OBJ_TYPE_TX, 0, CAN_MSG_OBJ_NO_FLAGS, 1);
    Interrupt_register(INT_TIMER1, &heartbeatISR);
    CPUTimer_setPeriod(CPUTIMER1_BASE, DEVICE_SYSCLK_FREQ / 10U - 1U); /* 100 ms */
    CPUTimer_setPreScaler(CPUTIMER1_BASE, 0);
    CPUTimer_enableInterrupt(CPUTIMER1_BASE);
    Interrupt_enable(INT_TIMER1);
    CPUTimer_startTimer(CPUTIMER1_BASE);
}

void node_setup_cycle_timer(uint32_t period_us)
{
    CPUTimer_setPeriod(CPUTIMER0_BASE, DEVICE_SYSCLK_FREQ / 1000000U * period_us - 1U);
    CPUTimer_setPreScaler(CPUTIMER0_BASE, 0);
    CPUTimer_enableInterrupt(CPUTIMER0_BASE);
    Interrupt_enable(INT_TIMER0);
}
