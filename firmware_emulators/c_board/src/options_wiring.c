/* A C board's wiring and injected faults, from its command line: the encoders on its SPI
 * masters, the signals its ADC inputs read and the serial links of its SCIs (--encoder,
 * --adc, --sci), the protected messages of
 * its lines (--protect) and the faults its board model injects (--fault), as the runner
 * derives them from the system (bench/systems/c_board_process.py). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "options.h"
#include "runtime.h"

/* a seed text's 64 bytes of SHA-512 and up to 448 of its own (a 200-character board name and
 * its run's seed) */
#define MAX_SEED_WORDS 128

static const char *protects[MAX_PROTECTED], *faults[MAX_PLANNED];
static int n_protects, n_faults;

static long long whole(const char *option, const char *text, char **end)
{
    long long value = strtoll(text, end, 0);
    if (*end == text) hil_stop("%s: %s is not a whole number", option, text);
    return value;
}

/* --protect A:0x110:7:52,53,54,55: a protected message of CAN-A (its checksum byte, -1 for
 * none; its AliveCounter's payload bits, LSB first, - for none) */
static void protect(const char *text)
{
    char *at;
    int m = text[0] - 'A';
    if ((m != 0 && m != 1) || text[1] != ':') hil_stop("--protect %s: give M:ID:BYTE:BITS", text);
    uint32_t id = (uint32_t)whole("--protect", text + 2, &at);
    if (*at != ':') hil_stop("--protect %s: give M:ID:BYTE:BITS", text);
    int checksum = (int)whole("--protect", at + 1, &at);
    if (*at != ':' || checksum < -1 || checksum > 7) hil_stop("--protect %s: a byte 0..7 or -1", text);
    int8_t bits[4] = {-1, -1, -1, -1};
    const char *list = at + 1;
    for (int i = 0; *list && *list != '-'; i++) {
        long bit = (long)whole("--protect", list, &at);
        if (i == 4 || bit < 0 || bit > 63) hil_stop("--protect %s: up to 4 bits 0..63", text);
        bits[i] = (int8_t)bit;
        list = *at == ',' ? at + 1 : at;
        if (*at && *at != ',') hil_stop("--protect %s: bits separated by commas", text);
    }
    hil_protect(HIL_B, m, id, checksum, bits);
}

/* --fault bad-counter:2000000000:2300000000:0: one of the model's faults, from START to END
 * (ns; -1: to the run's end), with its parameter (a delay's ns, a counter's step) */
static void fault(const char *text)
{
    const char *colon = strchr(text, ':');
    char kind_name[32], *at;
    if (!colon || colon - text >= (long)sizeof kind_name) hil_stop("--fault %s: give KIND:START:END:PARAM", text);
    snprintf(kind_name, sizeof kind_name, "%.*s", (int)(colon - text), text);
    int kind = hil_fault_kind(kind_name);
    if (kind < 0) hil_stop("--fault %s: the board model injects no %s faults", text, kind_name);
    long long start = whole("--fault", colon + 1, &at);
    long long end = *at == ':' ? whole("--fault", at + 1, &at) : -2;
    long long param = *at == ':' ? whole("--fault", at + 1, &at) : -2;
    if (start < 0 || end < -1 || param < 0 || *at) hil_stop("--fault %s: give KIND:START:END:PARAM", text);
    hil_fault_at(HIL_B, start, kind, 1, param);
    if (end >= 0) hil_fault_at(HIL_B, end, kind, 0, param);
}

#define MAX_HOLDS 32
static struct { char *name; double value; } holds[MAX_HOLDS];
static int n_holds;

int hil_held_value(const char *name, double *value)
{
    for (int i = 0; i < n_holds; i++)
        if (!strcmp(holds[i].name, name)) {
            *value = holds[i].value;
            return 1;
        }
    return 0;
}

int hil_wiring_option(const char *option, const char *value)
{
    if (!strcmp(option, "--encoder")) {
        /* --encoder A=SIGNAL[@ZERO_COUNTS] */
        int k = value[0] - 'A';
        char *end;
        if (k < 0 || k >= N_SPI || value[1] != '=' || !value[2])
            hil_stop("--encoder %s: give A=SIGNAL[@ZERO_COUNTS] (SPI-A..C)", value);
        const char *at = strchr(value + 2, '@');
        hil_options.encoders[k] = at ? strndup(value + 2, (size_t)(at - value - 2)) : value + 2;
        hil_options.encoder_zero[k] = at ? (int)strtol(at + 1, &end, 10) : 0;
        if (at && (*end || hil_options.encoder_zero[k] < 0 || hil_options.encoder_zero[k] > 4095))
            hil_stop("--encoder %s: ZERO_COUNTS 0..4095", value);
    } else if (!strcmp(option, "--adc")) {
        /* --adc A0=SIGNAL: channel 0 of ADC-A reads SIGNAL (volts) */
        char *end;
        int k = value[0] - 'A';
        long channel = strtol(value + 1, &end, 10);
        if (k < 0 || k >= N_ADC || end == value + 1 || channel < 0 || channel > 15 ||
            *end != '=' || !end[1])
            hil_stop("--adc %s: give A0=SIGNAL (ADC-A..D, channels 0..15)", value);
        hil_options.adc_inputs[k][channel] = end + 1;
    } else if (!strcmp(option, "--sci")) {
        /* --sci A=LINK: SCI-A sits on the kernel's serial link LINK */
        int k = value[0] - 'A';
        if (k < 0 || k >= N_SCI || value[1] != '=' || !value[2])
            hil_stop("--sci %s: give A=LINK (SCI-A..D)", value);
        hil_options.sci_links[k] = value + 2;
    } else if (!strcmp(option, "--seed-key")) {
        /* --seed-key HEX: the run's seed for this board, as random.seed(f"{seed}:{name}")
         * takes it (hal/noise.py's seed_key) */
        size_t n = strlen(value);
        if (!n || n % 8 || strspn(value, "0123456789abcdef") != n)
            hil_stop("--seed-key %s: give whole 32-bit words in lower-case hex", value);
        if (n / 8 > MAX_SEED_WORDS)
            hil_stop("--seed-key: a key of %zu words; the run's seed and the board's name make "
                     "at most %d", n / 8, MAX_SEED_WORDS);
        hil_options.seed_key = value;
    } else if (!strcmp(option, "--adc-noise")) {
        /* --adc-noise VOLTS: Gaussian noise on every ADC input, volts rms */
        char *end;
        double volts = strtod(value, &end);
        if (end == value || *end || !(volts >= 0.0 && volts < 1.0))
            hil_stop("--adc-noise %s: give volts rms, 0 <= V < 1", value);
        hil_options.adc_noise_v = volts;
    } else if (!strcmp(option, "--hold")) {
        /* --hold SIGNAL=VALUE: the input holds VALUE until the kernel publishes one (a board
         * off a plant: hil-bench emulate --param signal.NAME=VALUE) */
        const char *eq = strchr(value, '=');
        char *end;
        double held = eq ? strtod(eq + 1, &end) : 0.0;
        if (!eq || eq == value || end == eq + 1 || *end)
            hil_stop("--hold %s: give SIGNAL=VALUE, a number", value);
        if (n_holds == MAX_HOLDS) hil_stop("more than %d --hold", MAX_HOLDS);
        holds[n_holds].name = strndup(value, (size_t)(eq - value));
        holds[n_holds++].value = held;
    } else if (!strcmp(option, "--protect")) {
        if (n_protects == MAX_PROTECTED) hil_stop("more than %d --protect", MAX_PROTECTED);
        protects[n_protects++] = value;
    } else if (!strcmp(option, "--fault")) {
        if (n_faults == MAX_PLANNED / 2) hil_stop("more than %d --fault", MAX_PLANNED / 2);
        faults[n_faults++] = value;
    } else {
        return 0;
    }
    return 1;
}

static void seed(const char *hex)
{
    uint32_t words[MAX_SEED_WORDS];
    size_t n = strlen(hex) / 8;
    for (size_t i = 0; i < n; i++) {
        uint8_t bytes[4];
        for (int b = 0; b < 4; b++) {
            char pair[3] = {hex[8 * i + 2 * b], hex[8 * i + 2 * b + 1], 0};
            bytes[b] = (uint8_t)strtoul(pair, NULL, 16);
        }
        words[i] = (uint32_t)bytes[0] | (uint32_t)bytes[1] << 8 | (uint32_t)bytes[2] << 16 |
                   (uint32_t)bytes[3] << 24;
    }
    hil_random_seed(&HIL_B->rng, words, n);
}

void hil_apply_wiring(void)
{
    seed(hil_options.seed_key ? hil_options.seed_key : "00000000");
    HIL_B->adc_noise_v = hil_options.adc_noise_v;
    for (int i = 0; i < n_protects; i++) protect(protects[i]);
    for (int i = 0; i < n_faults; i++) fault(faults[i]);
}

void hil_attach_wiring(void)
{
    for (int k = 0; k < N_SCI; k++) {
        if (!hil_options.sci_links[k]) continue;
        uint32_t baud;
        int index = hil_link_open(hil_options.sci_links[k], &baud);
        hil_sci_attach(HIL_B, k, index, baud);
    }
    for (int k = 0; k < N_ADC; k++)
        for (int c = 0; c < 16; c++)
            if (hil_options.adc_inputs[k][c])
                HIL_B->adc[k].source[c] = hil_open_input(hil_options.adc_inputs[k][c]);
    for (int k = 0; k < N_SPI; k++)
        if (hil_options.encoders[k])
            hil_spi_attach(HIL_B, k, 0, DEVICE_ENCODER, hil_open_input(hil_options.encoders[k]),
                           hil_options.encoder_zero[k]);
}
