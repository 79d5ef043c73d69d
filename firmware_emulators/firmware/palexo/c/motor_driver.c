/* A PALExo motor driver (docs/palexo.md): every 4 ms, PHASE_US into the cycle (after the
 * master's commands have arrived), its CPU-timer ISR takes the last valid MotorCommand and
 * drives its cylinder's current: the commanded current in current mode, its velocity loop's
 * in speed mode, zero when disabled or after 3 cycles without a valid command. It reports
 * position, speed, current and faults in MotorStatus, and sends a 100 ms heartbeat.
 *
 * The drive's position (m), speed (m/s) and current (A) are the plant's signals at its
 * pins; its current command goes back the same way (hil/signals.h). */
#include <math.h>

#include "hil/signals.h"
#include "node.h"

#define OBJ_COMMAND 17U
#define CYCLE_US 4000U
#define CURRENT_LIMIT 20.0 /* A, the DBC's range */
#define STROKE_LOW 0.0     /* m */
#define STROKE_HIGH 0.20

/* The velocity loop (Fig. 17's inner loop), a PI from the speed error to the current command
 * with its integral held within the current limit (no wind-up), run in the 4 ms ISR: a real
 * servo drive runs it at kHz; at 250 Hz it is slower than the drive the paper had
 * (docs/palexo.md). Gains, the bench's choice for the 1.5 kg rod at 20 N/A: bandwidth
 * kp x 20 N/A / 1.5 kg = 107 rad/s (twice it rings at 3000 r/min), and an integral that
 * builds the 3 A of static friction within about 50 ms at 20 mm/s of speed error. */
#ifndef SPEED_KP
#define SPEED_KP 8.0
#endif
#ifndef SPEED_KI
#define SPEED_KI 3000.0
#endif

static uint16_t position_in, speed_in, current_in, command_out;

/* the last valid command: a current (A), or a speed (m/s) for the velocity loop */
static double held_current, held_speed, integral;
static bool speed_mode;
static int stale = 99; /* cycles since the last valid command */
static uint16_t counter;

static double clamp(double value, double limit)
{
    return value < -limit ? -limit : value > limit ? limit : value;
}

static void take(const uint8_t *payload)
{
    struct MSG(motor_command, t) command;
    MSG(motor_command, unpack)(&command, payload, 4);
    bool on = command.enable == 1;
    speed_mode = on && command.control_mode == 1;
    held_current = on && !speed_mode ? MSG(motor_command, current_command_decode)(
                                           command.current_command) : 0.0;
    held_speed = speed_mode ? MSG(motor_command, speed_command_decode)(command.speed_command)
                                  / 1000 : 0.0;
    stale = 0;
}

static void disable(void)
{
    held_current = held_speed = 0.0;
    speed_mode = false;
}

static double speed_loop(double target, double speed)
{
    double error = target - speed;
    double dt = CYCLE_US / 1e6;
    integral = clamp(integral + SPEED_KI * error * dt, CURRENT_LIMIT);
    return clamp(SPEED_KP * error + integral, CURRENT_LIMIT);
}

static void report(void)
{
    double position = HIL_readInput(position_in), measured = HIL_readInput(current_in);
    bool at_limit = position <= STROKE_LOW + 1e-4 || position >= STROKE_HIGH - 1e-4;
    struct MSG(motor_status, t) status = {
        .position = MSG(motor_status, position_encode)(position * 1000),
        .speed = MSG(motor_status, speed_encode)(clamp(HIL_readInput(speed_in) * 1000, 1000.0)),
        .current = MSG(motor_status, current_encode)(clamp(measured, 20.0)),
        .fault = at_limit ? 5 : fabs(measured) > 19.9 ? 1 : 0,
        .alive_counter = counter % 16U,
    };
    uint8_t payload[8];
    MSG(motor_status, pack)(payload, &status, sizeof payload);
    if (node_send_protected(OBJ_CYCLIC, ID(MOTOR_STATUS), payload, 8)) counter++;
}

__interrupt void controlISR(void)
{
    uint16_t words[4];
    uint8_t payload[4];
    bool fresh = CAN_readMessage(CANA_BASE, OBJ_COMMAND, words);
    for (int i = 0; i < 4; i++) payload[i] = (uint8_t)words[i];
    if (fresh && node_checksum_ok(ID(MOTOR_COMMAND), payload, 4, 3))
        take(payload);
    else
        stale++;
    if (stale >= 3) disable();
    double current;
    if (!speed_mode) {
        integral = 0.0;
        current = held_current;
    } else {
        current = speed_loop(held_speed, HIL_readInput(speed_in));
    }
    HIL_writeOutput(command_out, clamp(current, CURRENT_LIMIT));
    report();
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}

void main(void)
{
    Device_init();
    Interrupt_initModule();
    Interrupt_initVectorTable();
    position_in = HIL_openInput("position");
    speed_in = HIL_openInput("speed");
    current_in = HIL_openInput("current");
    command_out = HIL_openOutput("current_cmd");
    node_setup_can(ID(MOTOR_STATUS), 8);
    CAN_setupMessageObject(CANA_BASE, OBJ_COMMAND, ID(MOTOR_COMMAND), CAN_MSG_FRAME_STD,
                           CAN_MSG_OBJ_TYPE_RX, 0, CAN_MSG_OBJ_NO_FLAGS, 4);
    CAN_startModule(CANA_BASE);
    node_start_heartbeat(OBJ_HEARTBEAT, CPUTIMER1_BASE);
    NODE_SETUP_CYCLE(controlISR, CYCLE_US);
    /* the control ISR's phase in the 4 ms cycle, waited for before interrupts are enabled:
     * set-up runs whole, where a background loop's turn may be cut short (docs/c-firmware.md) */
    DEVICE_DELAY_US(PHASE_US);
    CPUTimer_startTimer(CPUTIMER0_BASE);
    EINT;
    ERTM;
    for (;;) {
    }
}
