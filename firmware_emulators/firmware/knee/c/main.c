/* The KNEE main controller (a TI F28379D, docs/knee.md): the fuzzy knee profile at 1 kHz.
 *
 * Every 1 ms CPU timer 1's expiry starts the six plantar load cells' conversions (SOC0..5:
 * ADCIN0..5, the left heel, metatarsal and toe, then the right's) and interrupts: the ISR reads
 * the left and right hip and the knee from three 12-bit absolute encoders (SPI-A, -B, -C, each
 * calibrated to 0 deg standing, CCW positive, by its zero count), and the cells' results. The
 * left (exoskeleton) shoe's summed cell voltage against the threshold gives the gait phase
 * (THRESHOLD_V and POLARITY_ABOVE: the paper uses 0.1 V and 0.3 V and says both "above is
 * stance" and "below is stance"); the phase picks the rule base; the fuzzy profile (fuzzy.c),
 * filtered by Eq. 7's moving average over k samples, is the stroke reference sent to the EHA
 * in EhaCommand. The host's KneeHostCommand sets the mode and k.
 *
 * Every 10th cycle it sends KneeStatus to the host and queues one telemetry frame (telemetry.c)
 * in its software transmit buffer, which each cycle tops up SCI-A's 16-byte FIFO (at 115200
 * baud a 1 ms cycle moves 11.5 bytes: a 39-byte frame leaves in under 4 ms, well inside the
 * 10 ms period). Supervision: no valid EhaStatus for 20 ms and KneeStatus and the telemetry
 * flag the EHA as lost. Its heartbeat is CPU timer 0's, every 100 ms.
 *
 * Declared cycles (at 200 MHz): the control ISR's base and fuzzy work (controlISR's),
 * COST_TELEMETRY for the telemetry frame every TELEMETRY_EVERY cycles and COST_SCI_BYTE per byte
 * still waiting for the FIFO (charged); the encoders' SPI transfers take their own time. The
 * build gives these (firmware_emulators/firmware/knee/main.py) and SUPERVISION_CYCLES, and
 * EXTRA_CYCLES a cycle (the board's param extra_cycles: a slower variant, 0 by default). */
#include <math.h>
#include <stdbool.h>

#include "knee.h"

#define SAMPLE_WINDOW 16U
#define FULL_SCALE 4095.0
#define VREF 3.0
#define OBJ_STATUS 2U
#define OBJ_MAIN_HEARTBEAT 3U
#define OBJ_EHA 17U
#define OBJ_HOST 18U
#define MODE_WALK 1U
#define MODE_SIT_TO_STAND 2U
#define MODES 4U
#define CONTROL_PRD (DEVICE_SYSCLK_FREQ / 1000U - 1U) /* 1 ms */
#define MAX_LATENCY_CYCLES 2500U /* the heartbeat ISR's 2,000 and the ISR's entry */

static const uint32_t spi_bases[3] = {SPIA_BASE, SPIB_BASE, SPIC_BASE};
static const int zero_counts[3] = {ZERO_HIP_LEFT, ZERO_HIP_RIGHT, ZERO_KNEE};

static KneeState knee = {.average = {.k = FILTER_K}};
static uint16_t command_counter, status_counter;

static double clamp(double x, double low, double high)
{
    return x < low ? low : x > high ? high : x;
}

/* an encoder's angle (deg, -180..180 around its zero); false if its frame must not be used */
static bool read_encoder(uint32_t base, int zero, double *angle)
{
    uint32_t bits = 0;
    for (int word = 0; word < 3; word++) {
        SPI_writeDataBlockingNonFIFO(base, 0);
        bits = bits << 8 | (SPI_readDataBlockingNonFIFO(base) & 0xFFU);
    }
    uint32_t frame = bits >> 6, head = frame >> 1, status = head & 0x1FU;
    if ((uint32_t)__builtin_parity(head) != (frame & 1U)) return false;
    if (!(status & 16U) || (status & 8U) || ((status & 2U) && (status & 1U))) return false;
    int delta = (((int)(head >> 5) - zero) % 4096 + 4096) % 4096;
    if (delta >= 2048) delta -= 4096;
    *angle = delta * 360.0 / 4096;
    return true;
}

/* a new frame in ``obj`` with a valid checksum: its payload */
static bool read_valid(uint32_t obj, uint32_t id, uint16_t length, uint8_t *payload)
{
    uint16_t words[8];
    if (!CAN_readMessage(CANA_BASE, obj, words)) return false;
    for (uint16_t i = 0; i < length; i++) payload[i] = (uint8_t)words[i];
    return node_checksum_ok(id, payload, length, length - 1U);
}

static void read_mailboxes(void)
{
    uint8_t payload[8];
    if (read_valid(OBJ_EHA, KNEE_EXO_EHA_STATUS_FRAME_ID, 8, payload)) {
        struct knee_exo_eha_status_t status;
        knee_exo_eha_status_unpack(&status, payload, 8);
        knee.eha_lvdt = knee_exo_eha_status_lvdt_position_decode(status.lvdt_position);
        knee.eha_rpm = knee_exo_eha_status_motor_speed_decode(status.motor_speed);
        knee.eha_bar = knee_exo_eha_status_pressure_decode(status.pressure);
        knee.eha_seen = true;
        knee.eha_stale = 0;
    } else {
        knee.eha_stale++;
    }
    if (read_valid(OBJ_HOST, KNEE_EXO_KNEE_HOST_COMMAND_FRAME_ID, 4, payload)) {
        struct knee_exo_knee_host_command_t command;
        knee_exo_knee_host_command_unpack(&command, payload, 4);
        if (command.mode < MODES) knee.mode = command.mode;
        if (command.filter_length >= 1 && command.filter_length != knee.average.k)
            average_reset(&knee.average, command.filter_length);
    }
}

static void send_command(void)
{
    bool active = knee.mode == MODE_WALK || knee.mode == MODE_SIT_TO_STAND;
    struct knee_exo_eha_command_t command = {
        .stroke_reference =
            knee_exo_eha_command_stroke_reference_encode(clamp(knee.reference, 0.0, 120.0)),
        .enable = active,
        .phase = knee.stance,
        .alive_counter = command_counter % 16U,
    };
    uint8_t payload[4];
    knee_exo_eha_command_pack(payload, &command, sizeof payload);
    if (node_send_protected(OBJ_CYCLIC, KNEE_EXO_EHA_COMMAND_FRAME_ID, payload, 4)) command_counter++;
}

static void send_status(void)
{
    double knee_deg = knee.angles[2] > 0.0 ? knee.angles[2] : 0.0;
    struct knee_exo_knee_status_t status = {
        .hip_left = knee_exo_knee_status_hip_left_encode(knee.angles[0]),
        .hip_right = knee_exo_knee_status_hip_right_encode(knee.angles[1]),
        .phase = knee.stance,
        .profile = knee_exo_knee_status_profile_encode(clamp(knee.profile.stroke_mm, 0.0, 120.0)),
        .knee_angle = knee_exo_knee_status_knee_angle_encode(knee_deg < 120.0 ? knee_deg : 120.0),
        .eha_lost = knee_eha_lost(&knee),
        .alive_counter = status_counter % 16U,
    };
    uint8_t payload[8];
    knee_exo_knee_status_pack(payload, &status, sizeof payload);
    if (node_send_protected(OBJ_STATUS, KNEE_EXO_KNEE_STATUS_FRAME_ID, payload, 8)) status_counter++;
}

__interrupt void controlISR(void)
{
    /* started later after the timer's expiry than the heartbeat's ISR can delay it: the last
     * cycle overran */
    uint32_t late = CONTROL_PRD - CPUTimer_getTimerCount(CPUTIMER1_BASE);
    if (late > MAX_LATENCY_CYCLES) knee.flags |= TELEMETRY_FLAG_OVERRUN;
    knee.cycles++;
    for (int k = 0; k < 3; k++) read_encoder(spi_bases[k], zero_counts[k], &knee.angles[k]);
    knee.plantar = 0.0;
    for (int cell = 0; cell < 3; cell++)
        knee.plantar += ADC_readResult(ADCARESULT_BASE, (ADC_SOCNumber)cell) * VREF / FULL_SCALE;
    knee.stance = (knee.plantar > THRESHOLD_V) == POLARITY_ABOVE;
    read_mailboxes();
    knee.profile = profile_infer(knee.angles[0], knee.angles[1], knee.stance);
    knee.reference = average_update(&knee.average, knee.profile.stroke_mm);
    send_command();
    bool report = knee.cycles % TELEMETRY_EVERY == 0;
    if (report) {
        send_status();
        telemetry_queue(&knee, HIL_getBusTimeNs() / 1000000U);
    }
    HIL_chargeCycles(EXTRA_CYCLES + (report ? COST_TELEMETRY : 0U) +
                     COST_SCI_BYTE * telemetry_top_up(SCIA_BASE));
}

void main(void)
{
    Device_init();
    Interrupt_initModule();
    Interrupt_initVectorTable();
    for (int k = 0; k < 3; k++) {
        SPI_setConfig(spi_bases[k], DEVICE_LSPCLK_FREQ, SPI_PROT_POL0PHA1, SPI_MODE_MASTER,
                      1000000, 8);
        SPI_enableModule(spi_bases[k]);
    }
    ADC_setMode(ADCA_BASE, ADC_RESOLUTION_12BIT, ADC_MODE_SINGLE_ENDED);
    ADC_enableConverter(ADCA_BASE);
    for (int cell = 0; cell < 6; cell++)
        ADC_setupSOC(ADCA_BASE, (ADC_SOCNumber)cell, ADC_TRIGGER_CPU1_TINT1, (ADC_Channel)cell,
                     SAMPLE_WINDOW);
    SCI_setConfig(SCIA_BASE, DEVICE_LSPCLK_FREQ, 115200,
                  SCI_CONFIG_WLEN_8 | SCI_CONFIG_STOP_ONE | SCI_CONFIG_PAR_NONE);
    SCI_enableFIFO(SCIA_BASE);
    SCI_enableModule(SCIA_BASE);
    node_setup_can(KNEE_EXO_EHA_COMMAND_FRAME_ID, 4);
    CAN_setupMessageObject(CANA_BASE, OBJ_STATUS, KNEE_EXO_KNEE_STATUS_FRAME_ID,
                           CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_TX, 0, CAN_MSG_OBJ_NO_FLAGS, 8);
    node_start_heartbeat(OBJ_MAIN_HEARTBEAT, CPUTIMER0_BASE);
    CAN_setupMessageObject(CANA_BASE, OBJ_EHA, KNEE_EXO_EHA_STATUS_FRAME_ID, CAN_MSG_FRAME_STD,
                           CAN_MSG_OBJ_TYPE_RX, 0, CAN_MSG_OBJ_NO_FLAGS, 8);
    CAN_setupMessageObject(CANA_BASE, OBJ_HOST, KNEE_EXO_KNEE_HOST_COMMAND_FRAME_ID,
                           CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_RX, 0, CAN_MSG_OBJ_NO_FLAGS, 4);
    CAN_startModule(CANA_BASE);
    Interrupt_register(INT_TIMER1, &controlISR);
    CPUTimer_setPeriod(CPUTIMER1_BASE, CONTROL_PRD);
    CPUTimer_setPreScaler(CPUTIMER1_BASE, 0);
    CPUTimer_enableInterrupt(CPUTIMER1_BASE);
    Interrupt_enable(INT_TIMER1);
    CPUTimer_startTimer(CPUTIMER1_BASE);
    EINT;
    ERTM;
    for (;;) {
    }
}
