/* A PALExo information board (docs/palexo.md): its shoe's two series elastic modules, each
 * read through a slide rheostat on the ADC, and two switches (the wearer on the shoe, the shoe
 * on the ground). Every 4 ms, at the start of the cycle, its CPU-timer ISR starts the two
 * conversions (SOC0: ADCIN0, the front SEM; SOC1: ADCIN1, the rear); the end of the second
 * interrupts (ADCINT1), and that ISR turns each code into the SEM's force by the SEM's
 * calibration and sends Info with both switches; and a 100 ms heartbeat. The declared costs of
 * the two ISRs add up to the 8,000 cycles one ISR took when the board was Python firmware.
 *
 * The build gives the calibration (bench/systems/palexo/c_nodes.py, from the plant's
 * params): RHEOSTAT_RANGE, the rheostat's deflection either way over 0..3 V (m), and
 * SEM_LIMITS / SEM_STIFFNESS, the SEM's stages (up to m, N/m); SAMPLE_WINDOW, the SOCs' (its
 * timer ISR's declared cycles are the two conversions': it ends as they do). */
#include <math.h>

#include "hil/signals.h"
#include "node.h"

#define CYCLE_US 4000U
#define FULL_SCALE 4095.0
#define FORCE_LIMIT 1000.0 /* N, the DBC's range */

static const double limits[] = SEM_LIMITS, stiffness[] = SEM_STIFFNESS;
static uint16_t wearer_in, ground_in, counter;

/* the SEM's force (N, positive when compressed) at a compression (m): stage by stage */
static double sem_force(double compression)
{
    double sign = compression >= 0 ? 1.0 : -1.0;
    double left = fabs(compression), force = 0.0, start = 0.0;
    for (unsigned k = 0; k < sizeof limits / sizeof limits[0]; k++) {
        double room = limits[k] - start, span = room < left ? room : left;
        force += span * stiffness[k];
        left -= span;
        start = limits[k];
        if (left <= 0) break;
    }
    return sign * force;
}

static double force_of(uint16_t code)
{
    double compression = (code / FULL_SCALE - 0.5) * 2 * RHEOSTAT_RANGE;
    double force = sem_force(compression);
    return force > FORCE_LIMIT ? FORCE_LIMIT : force < -FORCE_LIMIT ? -FORCE_LIMIT : force;
}

__interrupt void startISR(void)
{
    ADC_forceMultipleSOC(ADCA_BASE, 0x3U); /* SOC0 and SOC1, one after the other */
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}

__interrupt void semISR(void)
{
    struct MSG(info, t) info = {
        .sem_force_front = MSG(info, sem_force_front_encode)(
            force_of(ADC_readResult(ADCARESULT_BASE, ADC_SOC_NUMBER0))),
        .sem_force_rear = MSG(info, sem_force_rear_encode)(
            force_of(ADC_readResult(ADCARESULT_BASE, ADC_SOC_NUMBER1))),
        .wearer_on_shoe = (uint8_t)nearbyint(HIL_readInput(wearer_in)),
        .shoe_on_ground = (uint8_t)nearbyint(HIL_readInput(ground_in)),
        .alive_counter = counter % 16U,
    };
    uint8_t payload[8];
    MSG(info, pack)(payload, &info, sizeof payload);
    if (node_send_protected(OBJ_CYCLIC, ID(INFO), payload, 8)) counter++;
    ADC_clearInterruptStatus(ADCA_BASE, ADC_INT_NUMBER1);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}

void main(void)
{
    Device_init();
    Interrupt_initModule();
    Interrupt_initVectorTable();
    wearer_in = HIL_openInput("wearer_on_shoe");
    ground_in = HIL_openInput("shoe_on_ground");
    NODE_SETUP_TWO_CONVERSIONS(semISR, SAMPLE_WINDOW);
    node_setup_can(ID(INFO), 8);
    CAN_startModule(CANA_BASE);
    node_start_heartbeat(OBJ_HEARTBEAT, CPUTIMER1_BASE);
    NODE_SETUP_CYCLE(startISR, CYCLE_US);
    CPUTimer_startTimer(CPUTIMER0_BASE);
    EINT;
    ERTM;
    for (;;) {
    }
}
