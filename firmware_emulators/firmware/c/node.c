/* The C nodes' common firmware: E2E protection, transmission, the heartbeat (node.h). */
#include "node.h"

static uint8_t crc_table[256];
static uint32_t heartbeat_obj = OBJ_HEARTBEAT;
static bool heartbeat_on_timer0;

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

bool node_send_protected(uint32_t obj, uint32_t id, uint8_t *payload, uint16_t length)
{
    payload[length - 1] = node_checksum(id, payload, length, (uint16_t)(length - 1));
    return node_send(obj, payload, length);
}

__interrupt void heartbeatISR(void)
{
    struct HEARTBEAT_MSG(t) beat = {.node_state = OPERATIONAL};
    uint8_t payload[8];
    int length = HEARTBEAT_MSG(pack)(payload, &beat, sizeof payload);
    node_send(heartbeat_obj, payload, (uint16_t)length);
    if (heartbeat_on_timer0) Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1); /* (INT_TIMER0: PIE 1.7) */
}

void node_setup_can(uint32_t cyclic_id, uint16_t cyclic_length)
{
    CAN_initModule(CANA_BASE);
    CAN_setBitRate(CANA_BASE, DEVICE_SYSCLK_FREQ, 1000000, 20);
    CAN_setupMessageObject(CANA_BASE, OBJ_CYCLIC, cyclic_id, CAN_MSG_FRAME_STD,
                           CAN_MSG_OBJ_TYPE_TX, 0, CAN_MSG_OBJ_NO_FLAGS, cyclic_length);
}

void node_start_heartbeat(uint32_t obj, uint32_t timer_base)
{
    uint32_t vector = timer_base == CPUTIMER0_BASE   ? INT_TIMER0
                      : timer_base == CPUTIMER1_BASE ? INT_TIMER1
                                                     : INT_TIMER2;
    heartbeat_obj = obj;
    heartbeat_on_timer0 = timer_base == CPUTIMER0_BASE;
    CAN_setupMessageObject(CANA_BASE, obj, HEARTBEAT_ID, CAN_MSG_FRAME_STD,
                           CAN_MSG_OBJ_TYPE_TX, 0, CAN_MSG_OBJ_NO_FLAGS, 1);
    Interrupt_register(vector, &heartbeatISR);
    CPUTimer_setPeriod(timer_base, DEVICE_SYSCLK_FREQ / 10U - 1U); /* 100 ms */
    CPUTimer_setPreScaler(timer_base, 0);
    CPUTimer_enableInterrupt(timer_base);
    Interrupt_enable(vector);
    CPUTimer_startTimer(timer_base);
}

void node_setup_cycle_timer(uint32_t period_us)
{
    CPUTimer_setPeriod(CPUTIMER0_BASE, DEVICE_SYSCLK_FREQ / 1000000U * period_us - 1U);
    CPUTimer_setPreScaler(CPUTIMER0_BASE, 0);
    CPUTimer_enableInterrupt(CPUTIMER0_BASE);
    Interrupt_enable(INT_TIMER0);
}

void node_setup_two_conversions(uint32_t window)
{
    ADC_setMode(ADCA_BASE, ADC_RESOLUTION_12BIT, ADC_MODE_SINGLE_ENDED);
    ADC_enableConverter(ADCA_BASE);
    ADC_setupSOC(ADCA_BASE, ADC_SOC_NUMBER0, ADC_TRIGGER_SW_ONLY, ADC_CH_ADCIN0, window);
    ADC_setupSOC(ADCA_BASE, ADC_SOC_NUMBER1, ADC_TRIGGER_SW_ONLY, ADC_CH_ADCIN1, window);
    ADC_setInterruptSource(ADCA_BASE, ADC_INT_NUMBER1, ADC_SOC_NUMBER1);
    ADC_enableInterrupt(ADCA_BASE, ADC_INT_NUMBER1);
    ADC_clearInterruptStatus(ADCA_BASE, ADC_INT_NUMBER1);
}
