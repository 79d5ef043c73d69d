/* A C board's options, its lines, and its report: what the runner gives it and reads back
 * (the same report as a Python board's, firmware_emulators/boards/board.py). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "background.h"
#include "device.h"
#include "options.h"
#include "runtime.h"

Options hil_options = {.background_blocks = 10000, .hang_s = 10.0, .gpio_pins = 256};

static const char *USAGE_TEXT =
    "usage: BOARD --name NAME --part PART --clock HZ --can-kind eCAN|DCAN\n"
    "             [--can A=LINE] [--can B=LINE] [--isr NAME=CYCLES] [--report FILE]\n"
    "             [--gpio N] [--background-blocks N] [--hang-s S] [--wait-debugger]\n"
    "             [--lock-step]\n"
    "             [--protect M:ID:CHECKSUM_BYTE:BIT,BIT,...] [--fault KIND:START:END:PARAM]\n"
    "             [--encoder A=SIGNAL[@ZERO_COUNTS]] [--adc A0=SIGNAL] [--sci A=LINK]\n"
    "             [--seed-key HEX] [--adc-noise VOLTS]\n";

static double number(const char *option, const char *text, double low)
{
    char *end;
    double value = strtod(text, &end);
    if (*text == '\0' || *end != '\0' || !(value >= low))
        hil_stop("%s %s: give a number of at least %g", option, text, low);
    return value;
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
        if (!strcmp(option, "--lock-step")) {
            hil_options.lock_step = 1;
            continue;
        }
        if (i + 1 >= argc) {
            fputs(USAGE_TEXT, stderr);
            hil_stop("%s needs a value", option);
        }
        const char *value = argv[++i];
        if (!strcmp(option, "--name")) b->name = value;
        else if (!strcmp(option, "--part")) HIL_B->part = part = value;
        else if (!strcmp(option, "--clock")) clock_hz = (int64_t)number(option, value, 1);
        else if (!strcmp(option, "--can-kind")) b->can_kind = value;
        else if (!strcmp(option, "--report")) hil_options.report = value;
        else if (!strcmp(option, "--background-blocks"))
            hil_options.background_blocks = (uint64_t)number(option, value, 0);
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
        } else if (!hil_wiring_option(option, value)) {
            fputs(USAGE_TEXT, stderr);
            hil_stop("unknown option %s", option);
        }
    }
    if (!clock_hz || !b->can_kind) {
        fputs(USAGE_TEXT, stderr);
        hil_stop("--clock and --can-kind are required");
    }
    hil_board_init(HIL_B, &hil_runtime_ops, NULL, part, clock_hz, !strcmp(b->can_kind, "eCAN"));
    hil_apply_wiring();
}

void hil_attach_modules(void)
{
    hil_attach_wiring();
    for (int m = 0; m < N_MODULES; m++) {
        const char *line = hil_options.can_lines[m];
        if (!line) continue;
        hil_rt.line_names[m] = line;
        int shared = -1; /* (an earlier module on the same line: one port, both on it) */
        for (int other = 0; other < m; other++)
            if (hil_options.can_lines[other] && !strcmp(hil_options.can_lines[other], line))
                shared = other;
        if (shared >= 0) {
            hil_rt.line_bitrates[m] = hil_rt.line_bitrates[shared];
            hil_can_attach(HIL_B, m, HIL_B->can[shared].line);
        } else {
            hil_can_attach(HIL_B, m, hil_link_open(line, &hil_rt.line_bitrates[m]));
            hil_link_filters(HIL_B->can[m].line, NULL, 0, 0, 1, 0); /* (none until set up) */
        }
        HIL_B->can[m].bitrate = hil_rt.line_bitrates[m];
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
        if (mod->ids_cut)
            fprintf(out, ", \"ids_cut\": %llu", (unsigned long long)mod->ids_cut);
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
    uint64_t conversions = 0;
    for (int k = 0; k < N_ADC; k++) conversions += HIL_B->adc[k].conversions;
    fputs(", \"sci\": {", out);
    for (int k = 0, first = 1; k < N_SCI; k++) {
        const SciModule *s = &HIL_B->sci[k];
        if (!s->attached && !s->loopback) continue;
        fprintf(out, "%s\"%c\": {\"received\": %llu, \"overruns\": %llu, "
                "\"framing_errors\": %llu}", first ? "" : ", ", 'A' + k,
                (unsigned long long)s->received, (unsigned long long)s->overruns,
                (unsigned long long)s->framing_errors);
        first = 0;
    }
    fprintf(out, "}, \"adc_conversions\": %llu, \"wakes\": %llu, \"events_ahead\": %llu, ",
            (unsigned long long)conversions, (unsigned long long)hil_rt.wakes,
            (unsigned long long)hil_rt.ahead);
    if (Example_PassCount || Example_Fail) /* (TI's examples count in them) */
        fprintf(out, "\"example\": {\"pass_count\": %lu, \"fail\": %lu}, ",
                (unsigned long)Example_PassCount, (unsigned long)Example_Fail);
    hil_background_report(out);
    fputs("}\n", out);
}
