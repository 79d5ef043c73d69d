/* The KNEE paper's fuzzy inference (KNEE §2.2) and Eq. 6-7, as the main controller runs them:
 * two hip angles and a phase in, the rules they fire and the centre of area of the clipped
 * output sets out, scaled by the left hip's section weight; Eq. 7's moving average after it.
 *
 * - Six terms per hip, centres TERM_CENTRES 10 deg apart, each triangle 20 deg wide, the outer
 *   two open to the outside: a crisp angle activates one or two adjacent terms.
 * - Rules RULES_SWING and RULES_STANCE: 6 x 6 cells (rows the left hip's term), each the
 *   output set's index, -1 for an NA cell. AND is min.
 * - Five output sets on the 1 mm stroke grid (OUTPUT_GRID, OUTPUT_TABLE), clipped at their
 *   rule's strength and aggregated by max (Mamdani); the centre of area of the union.
 * - Above the tables (the left hip beyond the last term, in stance) each degree of hip adds one
 *   of knee, through Eq. 1 (the design's reasoning: firmware_emulators/firmware/knee/design.py).
 *
 * The arithmetic is the design's (firmware_emulators/firmware/knee/fuzzy.py) step for step:
 * the grid's sums in numpy's order, so that the profile is the one the design was made with
 * (hil_tests/c_firmware/test_knee_profile.py compares them). */
#include <math.h>

#include "knee.h"

#define TERMS 6
#define HALF_WIDTH_DEG 10.0
#define OUTPUTS 5
#define DEG_TO_RAD (M_PI / 180.0)

static const double centres[TERMS] = TERM_CENTRES;
static const int rules[2][TERMS * TERMS] = {RULES_SWING, RULES_STANCE};
static const double grid[] = OUTPUT_GRID;
static const double table[OUTPUTS][sizeof grid / sizeof grid[0]] = OUTPUT_TABLE;
static const double weights[] = SECTION_WEIGHTS, edges[] = SECTION_EDGES;
#define POINTS (sizeof grid / sizeof grid[0])

/* Python's float floor division (CPython's float_floor_div), for a, b > 0 */
static double floor_div(double a, double b)
{
    double mod = fmod(a, b), div = (a - mod) / b;
    if (!div) return 0.0;
    double floored = floor(div);
    return div - floored > 0.5 ? floored + 1.0 : floored;
}

/* the terms an angle activates: their indices and degrees; how many (1 or 2) */
static int memberships(double angle, int term[2], double degree[2])
{
    if (angle <= centres[0]) {
        term[0] = 0, degree[0] = 1.0;
        return 1;
    }
    if (angle >= centres[TERMS - 1]) {
        term[0] = TERMS - 1, degree[0] = 1.0;
        return 1;
    }
    int k = (int)floor_div(angle - centres[0], HALF_WIDTH_DEG);
    double upper = (angle - centres[k]) / HALF_WIDTH_DEG;
    term[0] = k, degree[0] = 1.0 - upper;
    if (!(upper > 0.0)) return 1;
    term[1] = k + 1, degree[1] = upper;
    return 2;
}

/* numpy's sum of a float64 array of 8 to 128 values: eight running sums, then pairwise */
static double grid_sum(const double *f)
{
    double r[8];
    unsigned i;
    for (i = 0; i < 8; i++) r[i] = f[i];
    for (i = 8; i < POINTS - POINTS % 8; i += 8)
        for (unsigned j = 0; j < 8; j++) r[j] += f[i + j];
    double sum = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < POINTS; i++) sum += f[i];
    return sum;
}

_Static_assert(POINTS >= 8 && POINTS <= 128, "grid_sum is numpy's order for 8..128 points");

static double mount_length_mm(double knee_deg)
{
    double theta2 = (180.0 - knee_deg) * DEG_TO_RAD;
    return sqrt(pow(L1_MM, 2) + pow(L4_MM, 2) -
                2 * L1_MM * L4_MM * cos(theta2 - ALPHA_DEG * DEG_TO_RAD));
}

static double stroke_mm(double knee_deg) { return mount_length_mm(knee_deg) - RETRACTED_MM; }

static double knee_deg(double stroke)
{
    double length = stroke + RETRACTED_MM, low = fabs(L1_MM - L4_MM), high = L1_MM + L4_MM;
    length = length > low ? length : low;
    length = high < length ? high : length;
    double cosine = (pow(L1_MM, 2) + pow(L4_MM, 2) - pow(length, 2)) / (2 * L1_MM * L4_MM);
    cosine = cosine < 1.0 ? cosine : 1.0;
    cosine = cosine > -1.0 ? cosine : -1.0;
    return 180.0 - (acos(cosine) + ALPHA_DEG * DEG_TO_RAD) * (180.0 / M_PI);
}

Profile profile_infer(double left_hip_deg, double right_hip_deg, bool stance)
{
    Profile out = {0};
    int lt[2], rt[2];
    double mu_l[2], mu_r[2], f[POINTS] = {0};
    int n_l = memberships(left_hip_deg, lt, mu_l), n_r = memberships(right_hip_deg, rt, mu_r);
    int n = 0;
    for (int i = 0; i < n_l; i++)
        for (int j = 0; j < n_r; j++, n++) {
            double strength = mu_r[j] < mu_l[i] ? mu_r[j] : mu_l[i];
            int output = rules[stance][lt[i] * TERMS + rt[j]];
            out.strength[n] = strength;
            if (output < 0 || !(strength > 0.0)) continue;
            for (unsigned p = 0; p < POINTS; p++) {
                double clipped = table[output][p] < strength ? table[output][p] : strength;
                if (clipped > f[p]) f[p] = clipped;
            }
        }
    int section = 0;
    for (unsigned e = 0; e < sizeof edges / sizeof edges[0]; e++) section += left_hip_deg >= edges[e];
    double area = grid_sum(f), moment = 0.0;
    for (unsigned p = 0; p < POINTS; p++) moment += f[p] * grid[p];
    double stroke = weights[section] * (area > 0 ? moment / area : MIDDLE_MM);
    double above = stance && left_hip_deg - TABLE_TOP_DEG > 0.0 ? left_hip_deg - TABLE_TOP_DEG : 0.0;
    if (above) stroke = stroke_mm(knee_deg(stroke) + above);
    out.stroke_mm = stroke;
    return out;
}

void average_reset(MovingAverage *average, uint16_t k)
{
    average->k = k;
    average->count = average->oldest = 0;
    average->total = 0.0;
}

double average_update(MovingAverage *average, double x)
{
    unsigned slot = (average->oldest + average->count) % AVERAGE_MAX;
    average->window[slot] = x;
    average->count++;
    average->total += x;
    if (average->count > average->k) {
        average->total -= average->window[average->oldest];
        average->oldest = (uint16_t)((average->oldest + 1U) % AVERAGE_MAX);
        average->count--;
    }
    return average->total / average->count;
}
