/* The two-board example's controller (examples/two_boards/firmware.py), in C against the
 * bench's driverlib: every 10 ms, half a period after the sensor, it reads the latest
 * SensorValue (0x100) from message object 1 and sends ControllerCommand (0x200) from object
 * 2: gain * (setpoint - code), and the counter it acted on. A Setpoint frame (0x080, object 3)
 * changes the setpoint from the next ISR on. Its timer ISR costs 5,000 CPU cycles (the system
 * file's isr_cycles). CPU timer 1 fires once, at 5 ms, to start the 10 ms timer 0 in phase. */
#include <math.h>

#include "driverlib.h"
#include "device.h"

#ifndef SETPOINT
#define SETPOINT 2048
#endif
#ifndef GAIN
#define GAIN 0.5
#endif

#define SENSOR_OBJ 1
#define COMMAND_OBJ 2
#define SETPOINT_OBJ 3

static int32_t setpoint = SETPOINT;
static uint16_t latest[8];
static bool have_sample;

__interrupt void controlISR(void)
{
    uint16_t data[8];
    if (CAN_readMessage(CANA_BASE, SETPOINT_OBJ, data)) setpoint = data[0] | (data[1] << 8);
    if (CAN_readMessage(CANA_BASE, SENSOR_OBJ, data)) {
        for (int i = 0; i < 8; i++) latest[i] = data[i];
        have_sample = true;
    }
    if (have_sample) {
        int32_t code = latest[0] | (latest[1] << 8);
        double command = nearbyint(GAIN * (double)(setpoint - code)); /* half to even */
        if (command > 32767) command = 32767;
        if (command < -32768) command = -32768;
        uint16_t value = (uint16_t)(int16_t)command;
        uint16_t out[3] = {value & 0xFF, value >> 8, latest[2]};
        CAN_sendMessage(CANA_BASE, COMMAND_OBJ, 3, out);
    }
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}

__interrupt void phaseISR(void) /* once, 5 ms after start: timer 0 from here on */
{
    CPUTimer_stopTimer(CPUTIMER1_BASE);
    CPUTimer_startTimer(CPUTIMER0_BASE);
}

void main(void)
{
    Device_init();
    Device_initGPIO();
    Interrupt_initModule();
    Interrupt_initVectorTable();

    CAN_initModule(CANA_BASE);
    CAN_setBitRate(CANA_BASE, DEVICE_SYSCLK_FREQ, 500000, 20);
    CAN_setupMessageObject(CANA_BASE, SENSOR_OBJ, 0x100, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_RX,
                           0, CAN_MSG_OBJ_NO_FLAGS, 8);
    CAN_setupMessageObject(CANA_BASE, COMMAND_OBJ, 0x200, CAN_MSG_FRAME_STD,
                           CAN_MSG_OBJ_TYPE_TX, 0, CAN_MSG_OBJ_NO_FLAGS, 3);
    CAN_setupMessageObject(CANA_BASE, SETPOINT_OBJ, 0x080, CAN_MSG_FRAME_STD,
                           CAN_MSG_OBJ_TYPE_RX, 0, CAN_MSG_OBJ_NO_FLAGS, 8);
    CAN_startModule(CANA_BASE);

    Interrupt_register(INT_TIMER0, &controlISR);
    Interrupt_register(INT_TIMER1, &phaseISR);
    CPUTimer_setPeriod(CPUTIMER0_BASE, DEVICE_SYSCLK_FREQ / 100U - 1U); /* 10 ms */
    CPUTimer_setPeriod(CPUTIMER1_BASE, DEVICE_SYSCLK_FREQ / 200U - 1U); /* 5 ms */
    CPUTimer_setPreScaler(CPUTIMER0_BASE, 0);
    CPUTimer_setPreScaler(CPUTIMER1_BASE, 0);
    CPUTimer_enableInterrupt(CPUTIMER0_BASE);
    CPUTimer_enableInterrupt(CPUTIMER1_BASE);
    Interrupt_enable(INT_TIMER0);
    Interrupt_enable(INT_TIMER1);
    CPUTimer_startTimer(CPUTIMER1_BASE);

    EINT;
    ERTM;
    for (;;) {
    }
}
