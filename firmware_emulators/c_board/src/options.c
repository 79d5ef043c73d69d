/* A C board's options, its lines, and its report: what the runner gives it and reads back
 * (the same report as a Python board's, firmware_emulators/boards/board.py). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "options.h"
#include "runtime.h"

Options hil_options = {.background_us = 100.0, .hang_s = 10.0, .gpio_pins = 256};

static const char *USAGE_TEXT =
    "usage: BOARD --socket PATH --name NAME --part PART --clock HZ --can-kind eCAN|DCAN\n"
    "             [--can A=LINE] [--can B=LINE] [--isr NAME=CYCLES] [--report FILE]\n"
    "             [--gpio N] [--background-us US] [--hang-s S] [--wait-debugger]\n"
    "             [--protect M:ID:CHECKSUM_BYTE:BIT,BIT,...] [--fault KIND:START:END:PARAM]\n"
    "             [--encoder A=SIGNAL[@ZERO_COUNTS]] [--adc A0=SIGNAL]\n";

static double number(const char *option, const char *text, double low)
{
    char *end;
    double value = strtod(text, &end);
    if (*text == '\0' || *end != '\0' || !(value >= low))
        hil_stop("%s %s: give a number of at least %g", option, text, low);
    return value;
}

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

void hil_parse_options(int argc, char **argv)
{
    Runtime *b = &hil_rt;
    const char *part = "?";
    int64_t clock_hz = 0;
    b->name = "?";
    HIL_B->part = part;
    for (int i = 1; i < argc; i++) {
        const char *option = argv[i];
        if (!strcmp(option, "--wait-debugger")) {
            hil_options.wait_debugger = 1;
            continue;
        }
        if (i + 1 >= argc) {
            fputs(USAGE_TEXT, stderr);
            hil_stop("%s needs a value", option);
        }
        const char *value = argv[++i];
        if (!strcmp(option, "--socket")) b->socket = value;
        else if (!strcmp(option, "--name")) b->name = value;
        else if (!strcmp(option, "--part")) HIL_B->part = part = value;
        else if (!strcmp(option, "--clock")) clock_hz = (int64_t)number(option, value, 1);
        else if (!strcmp(option, "--can-kind")) b->can_kind = value;
        else if (!strcmp(option, "--report")) hil_options.report = value;
        else if (!strcmp(option, "--background-us"))
            hil_options.background_us = number(option, value, 0);
        else if (!strcmp(option, "--gpio"))
            hil_options.gpio_pins = (int)number(option, value, 1);
        else if (!strcmp(option, "--hang-s")) hil_options.hang_s = number(option, value, 0.001);
        else if (!strcmp(option, "--can")) {
            if ((value[0] != 'A' && value[0] != 'B') || value[1] != '=' || !value[2])
                hil_stop("--can %s: give A=LINE or B=LINE", value);
            hil_options.can_lines[value[0] - 'A'] = value + 2;
        } else if (!strcmp(option, "--isr")) {
            const char *eq = strchr(value, '=');
            if (!eq || eq == value || hil_options.n_isr == MAX_ISR_OPTIONS)
                hil_stop("--isr %s: give NAME=CYCLES (at most %d)", value, MAX_ISR_OPTIONS);
            hil_options.isr_names[hil_options.n_isr] = strndup(value, (size_t)(eq - value));
            hil_options.isr_cycles[hil_options.n_isr++] = (uint32_t)number(option, eq + 1, 1);
        } else if (!strcmp(option, "--encoder")) {
            /* --encoder A=SIGNAL[@ZERO_COUNTS] */
            int k = value[0] - 'A';
            if (k < 0 || k >= N_SPI || value[1] != '=' || !value[2])
                hil_stop("--encoder %s: give A=SIGNAL[@ZERO_COUNTS] (SPI-A..C)", value);
            const char *at = strchr(value + 2, '@');
            hil_options.encoders[k] = at ? strndup(value + 2, (size_t)(at - value - 2)) : value + 2;
            hil_options.encoder_zero[k] = at ? (int)number(option, at + 1, 0) : 0;
        } else if (!strcmp(option, "--adc")) {
            /* --adc A0=SIGNAL: channel 0 of ADC-A reads SIGNAL (volts) */
            char *end;
            int k = value[0] - 'A';
            long channel = strtol(value + 1, &end, 10);
            if (k < 0 || k >= N_ADC || end == value + 1 || channel < 0 || channel > 15 ||
                *end != '=' || !end[1])
                hil_stop("--adc %s: give A0=SIGNAL (ADC-A..D, channels 0..15)", value);
            hil_options.adc_inputs[k][channel] = end + 1;
        } else if (!strcmp(option, "--protect") && n_protects < MAX_PROTECTED) {
            protects[n_protects++] = value;
        } else if (!strcmp(option, "--fault") && n_faults < MAX_PLANNED / 2) {
            faults[n_faults++] = value;
        } else {
            fputs(USAGE_TEXT, stderr);
            hil_stop("unknown option %s", option);
        }
    }
    if (!b->socket || !clock_hz || !b->can_kind) {
        fputs(USAGE_TEXT, stderr);
        hil_stop("--socket, --clock and --can-kind are required");
    }
    hil_board_init(HIL_B, &hil_runtime_ops, NULL, part, clock_hz, !strcmp(b->can_kind, "eCAN"));
    for (int i = 0; i < n_protects; i++) protect(protects[i]);
    for (int i = 0; i < n_faults; i++) fault(faults[i]);
}

void hil_attach_modules(void)
{
    for (int k = 0; k < N_ADC; k++)
        for (int c = 0; c < 16; c++)
            if (hil_options.adc_inputs[k][c])
                HIL_B->adc[k].source[c] = hil_open_input(hil_options.adc_inputs[k][c]);
    for (int k = 0; k < N_SPI; k++)
        if (hil_options.encoders[k])
            hil_spi_attach(HIL_B, k, 0, DEVICE_ENCODER, hil_open_input(hil_options.encoders[k]),
                           hil_options.encoder_zero[k]);
    for (int m = 0; m < N_MODULES; m++) {
        const char *line = hil_options.can_lines[m];
        if (!line) continue;
        hil_rt.line_names[m] = line;
        hil_can_attach(HIL_B, m, hil_link_open(line, &hil_rt.line_bitrates[m]));
        hil_link_filters(HIL_B->can[m].line, NULL, 0, 0, 1); /* nothing until objects are set up */
        HIL_B->can[m].filters_dirty = 0;
        HIL_B->can[m].wake_on_tx = 1;
    }
}

uint32_t hil_isr_cycles(const char *name)
{
    for (int i = 0; i < hil_options.n_isr; i++)
        if (!strcmp(hil_options.isr_names[i], name)) return hil_options.isr_cycles[i];
    return 1000;
}

void hil_check_isr_options(void)
{
    for (int i = 0; i < hil_options.n_isr; i++) {
        int found = 0;
        for (int k = 0; k < HIL_B->n_sources; k++)
            found |= HIL_B->sources[k].body && !strcmp(HIL_B->sources[k].name,
                                                       hil_options.isr_names[i]);
        if (!found) {
            char names[512] = "";
            for (int k = 0; k < HIL_B->n_sources; k++)
                if (HIL_B->sources[k].body) {
                    strncat(names, names[0] ? ", " : "", sizeof names - strlen(names) - 1);
                    strncat(names, HIL_B->sources[k].name, sizeof names - strlen(names) - 1);
                }
            hil_stop("isr_cycles names %s, which the firmware did not register with "
                     "Interrupt_register (registered: %s)", hil_options.isr_names[i],
                     names[0] ? names : "none");
        }
    }
}

uint64_t hil_isr_runs(void)
{
    uint64_t runs = 0;
    for (int k = 0; k < HIL_B->n_sources; k++) runs += HIL_B->sources[k].runs;
    return runs;
}

static void can_report(FILE *out)
{
    static const char *STATES[] = {"error-active", "error-passive", "bus-off"};
    int first = 1;
    fputs("\"can\": {", out);
    for (int m = 0; m < N_MODULES; m++) {
        CanModule *mod = &HIL_B->can[m];
        if (!mod->attached) continue;
        uint64_t overruns = 0, tx = 0, rx = 0;
        for (int n = 1; n <= N_OBJECTS; n++) {
            overruns += mod->obj[n].overruns;
            tx += mod->obj[n].transmitted;
            rx += mod->obj[n].received;
        }
        fprintf(out, "%s\"%c\": {\"state\": \"%s\", \"tec\": %d, \"rec\": %d, "
                "\"rx_overruns\": %llu, \"rx_dropped\": %llu, \"transmitted\": %llu, "
                "\"received\": %llu", first ? "" : ", ", 'A' + m, STATES[mod->state % 3],
                mod->tec, mod->rec, (unsigned long long)overruns,
                (unsigned long long)mod->dropped, (unsigned long long)tx,
                (unsigned long long)rx);
        if (mod->aborted) fprintf(out, ", \"aborted\": %llu", (unsigned long long)mod->aborted);
        if (mod->busy) fprintf(out, ", \"busy\": %llu", (unsigned long long)mod->busy);
        fputs("}", out);
        first = 0;
    }
    fputs("}", out);
}

void hil_report(FILE *out)
{
    Board *b = HIL_B;
    fprintf(out, "{\"board\": \"%s\", \"firmware\": \"c\", \"cpu\": {\"load\": %.17g, "
            "\"isrs\": {", b->part, hil_cpu_load(b));
    int first = 1;
    for (int k = 0; k < b->n_sources; k++) {
        Source *s = &b->sources[k];
        if (!s->body) continue;
        fprintf(out, "%s\"%s\": {\"runs\": %llu, \"overruns\": %llu, \"lost\": %llu, "
                "\"worst_us\": %.17g}", first ? "" : ", ", s->name, (unsigned long long)s->runs,
                (unsigned long long)s->overruns, (unsigned long long)s->lost, s->worst_ns / 1e3);
        first = 0;
    }
    fputs("}}, ", out);
    can_report(out);
    fputs(", \"sci\": {}, \"adc_conversions\": 0}\n", out);
}
