/* The KNEE EHA low-level node (a TMS320F28335, docs/knee.md): the knee cylinder's position
 * loop at 1 kHz.
 *
 * Every 1 ms CPU timer 0's ISR starts two conversions (SOC0: ADCIN0, the LVDT, 0..3 V over the
 * 120 mm stroke; SOC1: ADCIN1, the pressure transducer, 0..3 V over 0..400 bar); the end of the
 * second interrupts (ADCINT1), and that ISR reads the stroke reference from EhaCommand, runs the
 * sliding-mode position loop and writes the pump motor's speed command (limited to +-3500 rpm),
 * and reports position, speed, pressure and faults in EhaStatus; and a 100 ms heartbeat.
 *
 * The law: KNEE Eq. 9 is garbled in the paper's text (an adaptive, model-based law with a
 * k sat(s / phi) term); this is a faithful stand-in. With e = r - x and s = de/dt + lambda e,
 * the speed command is the reference's own speed as feed-forward plus k sat(s / phi); both
 * derivatives are first-order filtered (5 ms). Supervision: no valid command for 20 ms and the
 * node holds the rod where it is (the reference is the position then) and reports
 * reference_lost until commands come back.
 *
 * The build gives the numbers (bench/systems/knee/c_nodes.py, from the plant's params):
 * K_RPM, LAMBDA, PHI (the law), RPM_PER_MM_S (the pump's rpm for 1 mm/s of rod), SPEED_LIMIT_RPM,
 * LVDT_V_PER_MM, STROKE_MM, PRESSURE_FULL_SCALE_BAR, CYCLE_S, SUPERVISION_CYCLES and the
 * fault codes FAULT_STROKE_LIMIT and FAULT_REFERENCE_LOST (the fault reactions' too),
 * SAMPLE_WINDOW (the timer ISR's declared cycles are the two conversions': it ends as they do,
 * one wake for both); the two ISRs' declared cycles add
 * up to one 120 us ISR at 150 MHz (two conversions, the law, one frame). */
#include <math.h>
#include <stdbool.h>

#include "hil/signals.h"
#include "node.h"

#define CYCLE_US 1000U
#define FULL_SCALE 4095.0
#define VREF 3.0
#define SPEED_FILTER_S 0.005
#define FAULT_NONE 0U
#define OBJ_COMMAND 17U

static uint16_t motor_rpm_in, speed_cmd_out, counter;

/* the loop's state: no reference yet, none held */
static bool have_reference, enabled, holding, law_started;
static double reference, held, x_prev, r_prev, v, r_dot;
static uint32_t stale;

static double clamp(double x, double low, double high)
{
    return x < low ? low : x > high ? high : x;
}

static double law_step(double r, double x)
{
    if (!law_started) {
        x_prev = x;
        r_prev = r;
        law_started = true;
    }
    double a = CYCLE_S / (SPEED_FILTER_S + CYCLE_S);
    v += a * ((x - x_prev) / CYCLE_S - v);
    r_dot += a * ((r - r_prev) / CYCLE_S - r_dot);
    x_prev = x;
    r_prev = r;
    double e = r - x, s = (r_dot - v) + LAMBDA * e;
    double command = r_dot * RPM_PER_MM_S + K_RPM * clamp(s / PHI, -1.0, 1.0);
    return clamp(command, -SPEED_LIMIT_RPM, SPEED_LIMIT_RPM);
}

/* a new, valid EhaCommand: its reference and enable */
static bool read_command(void)
{
    uint16_t words[8];
    uint8_t payload[8];
    if (!CAN_readMessage(CANA_BASE, OBJ_COMMAND, words)) return false;
    for (int i = 0; i < 4; i++) payload[i] = (uint8_t)words[i];
    if (!node_checksum_ok(KNEE_EXO_EHA_COMMAND_FRAME_ID, payload, 4, 3)) return false;
    struct knee_exo_eha_command_t command;
    knee_exo_eha_command_unpack(&command, payload, 4);
    reference = knee_exo_eha_command_stroke_reference_decode(command.stroke_reference);
    enabled = command.enable != 0;
    have_reference = true;
    return true;
}

__interrupt void startISR(void)
{
    ADC_forceMultipleSOC(ADCA_BASE, ADC_FORCE_SOC0 | ADC_FORCE_SOC1);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}

__interrupt void controlISR(void)
{
    double position = ADC_readResult(ADCARESULT_BASE, ADC_SOC_NUMBER0) * VREF / FULL_SCALE /
                      LVDT_V_PER_MM;
    double pressure = ADC_readResult(ADCARESULT_BASE, ADC_SOC_NUMBER1) * VREF / FULL_SCALE /
                      VREF * PRESSURE_FULL_SCALE_BAR;
    if (read_command()) {
        stale = 0;
        holding = false;
    } else {
        stale++;
    }
    bool lost = have_reference && stale >= SUPERVISION_CYCLES;
    if (lost && !holding) {
        held = position;
        holding = true;
    }
    double speed = 0.0;
    if (have_reference && (enabled || lost)) speed = law_step(lost ? held : reference, position);
    HIL_writeOutput(speed_cmd_out, speed);
    bool at_limit = position <= 0.2 || position >= STROKE_MM - 0.2;
    struct knee_exo_eha_status_t status = {
        .lvdt_position = knee_exo_eha_status_lvdt_position_encode(clamp(position, 0.0, STROKE_MM)),
        .motor_speed = knee_exo_eha_status_motor_speed_encode(nearbyint(HIL_readInput(motor_rpm_in))),
        .pressure = knee_exo_eha_status_pressure_encode(pressure < 400.0 ? pressure : 400.0),
        .fault = lost ? FAULT_REFERENCE_LOST : at_limit ? FAULT_STROKE_LIMIT : FAULT_NONE,
        .alive_counter = counter % 16U,
    };
    uint8_t payload[8];
    knee_exo_eha_status_pack(payload, &status, sizeof payload);
    if (node_send_protected(OBJ_CYCLIC, KNEE_EXO_EHA_STATUS_FRAME_ID, payload, 8)) counter++;
    ADC_clearInterruptStatus(ADCA_BASE, ADC_INT_NUMBER1);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}

void main(void)
{
    Device_init();
    Interrupt_initModule();
    Interrupt_initVectorTable();
    motor_rpm_in = HIL_openInput("motor_rpm");
    speed_cmd_out = HIL_openOutput("speed_cmd");
    NODE_SETUP_TWO_CONVERSIONS(controlISR, SAMPLE_WINDOW);
    node_setup_can(KNEE_EXO_EHA_STATUS_FRAME_ID, 8);
    CAN_setupMessageObject(CANA_BASE, OBJ_COMMAND, KNEE_EXO_EHA_COMMAND_FRAME_ID,
                           CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_RX, 0, CAN_MSG_OBJ_NO_FLAGS, 4);
    CAN_startModule(CANA_BASE);
    node_start_heartbeat(OBJ_HEARTBEAT, CPUTIMER1_BASE);
    NODE_SETUP_CYCLE(startISR, CYCLE_US);
    CPUTimer_startTimer(CPUTIMER0_BASE);
    EINT;
    ERTM;
    for (;;) {
    }
}
