/* The KNEE main controller's pieces (main.c): its state, the fuzzy profile (fuzzy.c) and the
 * telemetry on its GUI link (telemetry.c).
 *
 * The build gives the numbers (bench/systems/knee/c_nodes.py): the rule tables, the output sets
 * on their stroke grid and Eq. 6's weights (firmware_emulators/firmware/knee/design.py derives
 * them from the normative gait), Eq. 1's geometry, the encoders' zero counts and the board's
 * params (THRESHOLD_V, POLARITY_ABOVE, FILTER_K). */
#ifndef KNEE_H
#define KNEE_H

#include <stdbool.h>
#include <stdint.h>

#include "node.h"

#define FIRINGS 4        /* at most 2 x 2 rules fire */
#define AVERAGE_MAX 256U /* Eq. 7's k: FilterLength is 8 bits */
#define TELEMETRY_FLAG_EHA_LOST 1U
#define TELEMETRY_FLAG_OVERRUN 2U
#define TELEMETRY_FLAG_TX_DROPPED 4U

typedef struct {
    double stroke_mm;          /* Eq. 6, before the moving average */
    double strength[FIRINGS];  /* the reached rules' strengths, in order (0 past the last) */
} Profile;

/* Eq. 7: x_hat = x_bar_prev + (x_new - x_oldest) / k over the last k samples (fewer at the
 * start: the mean of what there is) */
typedef struct {
    uint16_t k, count, oldest;
    double total, window[AVERAGE_MAX];
} MovingAverage;

typedef struct {
    uint32_t cycles, eha_stale;
    bool eha_seen, stance;
    uint16_t mode; /* idle, walk, sit_to_stand, safe */
    double angles[3]; /* hip left, hip right, knee (deg) */
    double plantar, reference, eha_lvdt, eha_rpm, eha_bar;
    Profile profile;
    MovingAverage average;
    uint16_t seq, flags;
} KneeState;

Profile profile_infer(double left_hip_deg, double right_hip_deg, bool stance);
void average_reset(MovingAverage *average, uint16_t k);
double average_update(MovingAverage *average, double x);

static inline bool knee_eha_lost(const KneeState *s) { return s->eha_seen && s->eha_stale >= SUPERVISION_CYCLES; }

/* One telemetry frame of the state at ``time_ms`` into the software transmit buffer (or the
 * TX_DROPPED flag for the next one, if it does not fit). */
void telemetry_queue(KneeState *s, uint32_t time_ms);
/* As much of the buffer as the SCI's FIFO takes; the bytes still waiting. */
uint16_t telemetry_top_up(uint32_t sci_base);

#endif
