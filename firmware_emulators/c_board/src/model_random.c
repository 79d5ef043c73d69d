/* A board's seeded noise: the Mersenne Twister as CPython's random module has it, so that a
 * board's stream is the one ``random.Random(f"{seed}:{name}")`` gives, value for value (the
 * Python HAL's Board.rng is this generator behind random.Random's methods: hal/noise.py), and
 * Python's Gaussian (Box-Muller, the second value of each pair kept for the next call). A C
 * board's ADC conversions add it (model_adc.c), as a Python board's do (hal/adc.py), so the
 * two kinds of firmware see the same noise. Compiled without fused multiply-adds: the doubles
 * are Python's to the bit. */
#include <math.h>
#include <string.h>

#include "model.h"

enum { MT_N = HIL_MT_N, MT_M = 397 };
#define MATRIX_A 0x9908b0dfU
#define UPPER_MASK 0x80000000U
#define LOWER_MASK 0x7fffffffU

static void init_genrand(HilRandom *r, uint32_t s)
{
    r->mt[0] = s;
    for (int i = 1; i < MT_N; i++)
        r->mt[i] = 1812433253U * (r->mt[i - 1] ^ (r->mt[i - 1] >> 30)) + (uint32_t)i;
    r->index = MT_N;
}

void hil_random_seed(HilRandom *r, const uint32_t *key, size_t n)
{
    uint32_t zero = 0;
    if (n == 0) { /* (CPython seeds with one word at least) */
        key = &zero;
        n = 1;
    }
    uint32_t *mt = r->mt;
    init_genrand(r, 19650218U);
    size_t i = 1, j = 0;
    for (size_t k = MT_N > n ? MT_N : n; k; k--) {
        mt[i] = (mt[i] ^ ((mt[i - 1] ^ (mt[i - 1] >> 30)) * 1664525U)) + key[j] + (uint32_t)j;
        i++;
        j++;
        if (i >= MT_N) {
            mt[0] = mt[MT_N - 1];
            i = 1;
        }
        if (j >= n) j = 0;
    }
    for (size_t k = MT_N - 1; k; k--) {
        mt[i] = (mt[i] ^ ((mt[i - 1] ^ (mt[i - 1] >> 30)) * 1566083941U)) - (uint32_t)i;
        i++;
        if (i >= MT_N) {
            mt[0] = mt[MT_N - 1];
            i = 1;
        }
    }
    mt[0] = 0x80000000U;
    r->has_next = 0;
}

uint32_t hil_random_u32(HilRandom *r)
{
    static const uint32_t mag01[2] = {0x0U, MATRIX_A};
    uint32_t *mt = r->mt, y;
    if (r->index >= MT_N) {
        int k;
        for (k = 0; k < MT_N - MT_M; k++) {
            y = (mt[k] & UPPER_MASK) | (mt[k + 1] & LOWER_MASK);
            mt[k] = mt[k + MT_M] ^ (y >> 1) ^ mag01[y & 0x1U];
        }
        for (; k < MT_N - 1; k++) {
            y = (mt[k] & UPPER_MASK) | (mt[k + 1] & LOWER_MASK);
            mt[k] = mt[k + (MT_M - MT_N)] ^ (y >> 1) ^ mag01[y & 0x1U];
        }
        y = (mt[MT_N - 1] & UPPER_MASK) | (mt[0] & LOWER_MASK);
        mt[MT_N - 1] = mt[MT_M - 1] ^ (y >> 1) ^ mag01[y & 0x1U];
        r->index = 0;
    }
    y = mt[r->index++];
    y ^= y >> 11;
    y ^= (y << 7) & 0x9d2c5680U;
    y ^= (y << 15) & 0xefc60000U;
    y ^= y >> 18;
    return y;
}

double hil_random_double(HilRandom *r)
{
    uint32_t a = hil_random_u32(r) >> 5, b = hil_random_u32(r) >> 6;
    return (a * 67108864.0 + b) * (1.0 / 9007199254740992.0);
}

double hil_random_gauss(HilRandom *r, double mu, double sigma)
{
    double z;
    if (r->has_next) {
        z = r->next;
        r->has_next = 0;
    } else {
        double x2pi = hil_random_double(r) * (2.0 * 3.141592653589793);
        double g2rad = sqrt(-2.0 * log(1.0 - hil_random_double(r)));
        z = cos(x2pi) * g2rad;
        r->next = sin(x2pi) * g2rad;
        r->has_next = 1;
    }
    return mu + z * sigma;
}
