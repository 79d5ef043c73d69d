/* A PALExo angle sensor (docs/palexo.md): every 4 ms, at the start of the cycle, its CPU-timer
 * ISR reads its joint's absolute encoder over SPI-A (an AS5045-style 18-bit frame in three
 * 8-bit words) and sends the angle in -180..180 deg in Angle, with Status 1 when the frame's
 * parity or status says the position must not be used; and a 100 ms heartbeat. */
#include "node.h"

#define CYCLE_US 4000U
#define FRAME_BITS 18
#define OCF 16U
#define COF 8U
#define MAG_INC 2U
#define MAG_DEC 1U

static uint16_t counter;

/* the position counts of a frame, or -1 if it must not be used */
static int32_t counts_of(uint32_t frame)
{
    uint32_t head = frame >> 1, status = head & 0x1FU;
    if ((uint32_t)__builtin_parity(head) != (frame & 1U)) return -1;
    if (!(status & OCF) || (status & COF) || ((status & MAG_INC) && (status & MAG_DEC)))
        return -1;
    return (int32_t)(head >> 5);
}

static uint32_t read_encoder(void)
{
    uint32_t bits = 0;
    for (int word = 0; word < 3; word++) {
        SPI_writeDataBlockingNonFIFO(SPIA_BASE, 0);
        bits = bits << 8 | (SPI_readDataBlockingNonFIFO(SPIA_BASE) & 0xFFU);
    }
    return bits >> (24 - FRAME_BITS);
}

__interrupt void sampleISR(void)
{
    int32_t counts = counts_of(read_encoder());
    double degrees = (counts < 0 ? 0 : counts) * 360.0 / 4096;
    struct MSG(angle, t) angle = {
        .angle = MSG(angle, angle_encode)(degrees >= 180.0 ? degrees - 360.0 : degrees),
        .status = counts < 0 ? 1 : 0,
        .alive_counter = counter % 16U,
    };
    uint8_t payload[4];
    MSG(angle, pack)(payload, &angle, sizeof payload);
    if (node_send_protected(OBJ_CYCLIC, ID(ANGLE), payload, 4)) counter++;
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}

void main(void)
{
    Device_init();
    Interrupt_initModule();
    Interrupt_initVectorTable();
    SPI_setConfig(SPIA_BASE, DEVICE_LSPCLK_FREQ, SPI_PROT_POL0PHA1, SPI_MODE_MASTER, 1000000, 8);
    SPI_enableModule(SPIA_BASE);
    node_setup_can(ID(ANGLE), 4);
    CAN_startModule(CANA_BASE);
    node_start_heartbeat(OBJ_HEARTBEAT, CPUTIMER1_BASE);
    NODE_SETUP_CYCLE(sampleISR, CYCLE_US);
    CPUTimer_startTimer(CPUTIMER0_BASE);
    EINT;
    ERTM;
    for (;;) {
    }
}
