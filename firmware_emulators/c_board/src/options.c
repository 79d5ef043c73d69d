/* A C board's options, its lines, and its report: what the runner gives it and reads back
 * (the same report as a Python board's, firmware_emulators/boards/board.py). */
#include <stdlib.h>
#include <string.h>

#include "board.h"
#include "options.h"

Options hil_options = {.background_us = 20.0, .hang_s = 10.0, .gpio_pins = 256};

static const char *USAGE_TEXT =
    "usage: BOARD --socket PATH --name NAME --part PART --clock HZ --can-kind eCAN|DCAN\n"
    "             [--can A=LINE] [--can B=LINE] [--isr NAME=CYCLES] [--report FILE]\n"
    "             [--gpio N] [--background-us US] [--hang-s S]\n";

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
    Board *b = &hil_board;
    b->name = "?";
    b->part = "?";
    for (int i = 1; i < argc; i++) {
        const char *option = argv[i];
        if (i + 1 >= argc) {
            fputs(USAGE_TEXT, stderr);
            hil_stop("%s needs a value", option);
        }
        const char *value = argv[++i];
        if (!strcmp(option, "--socket")) b->socket = value;
        else if (!strcmp(option, "--name")) b->name = value;
        else if (!strcmp(option, "--part")) b->part = value;
        else if (!strcmp(option, "--clock")) b->clock_hz = (int64_t)number(option, value, 1);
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
        } else {
            fputs(USAGE_TEXT, stderr);
            hil_stop("unknown option %s", option);
        }
    }
    if (!b->socket || !b->clock_hz || !b->can_kind) {
        fputs(USAGE_TEXT, stderr);
        hil_stop("--socket, --clock and --can-kind are required");
    }
    b->search_high_first = !strcmp(b->can_kind, "eCAN");
}

void hil_attach_modules(void)
{
    for (int m = 0; m < N_MODULES; m++) {
        const char *line = hil_options.can_lines[m];
        if (!line) continue;
        CanModule *mod = &hil_board.can[m];
        mod->attached = 1;
        mod->line_name = line;
        mod->line = hil_link_open(line, &mod->bitrate_line);
        hil_link_filters(mod->line, NULL, 0, 0); /* nothing until objects are set up */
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
        for (int k = 0; k < hil_board.n_sources; k++)
            found |= hil_board.sources[k].handler && !strcmp(hil_board.sources[k].name,
                                                             hil_options.isr_names[i]);
        if (!found) {
            char names[512] = "";
            for (int k = 0; k < hil_board.n_sources; k++)
                if (hil_board.sources[k].handler) {
                    strncat(names, names[0] ? ", " : "", sizeof names - strlen(names) - 1);
                    strncat(names, hil_board.sources[k].name, sizeof names - strlen(names) - 1);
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
    for (int k = 0; k < hil_board.n_sources; k++) runs += hil_board.sources[k].runs;
    return runs;
}

void hil_cpu_report(FILE *out)
{
    Board *b = &hil_board;
    double load = 0.0;
    if (b->now > 0) {
        int64_t ahead = b->busy_until > b->now ? b->busy_until - b->now : 0;
        load = (double)(b->busy_ns - ahead) / (double)b->now;
        if (load > 1.0) load = 1.0;
    }
    fprintf(out, "{\"board\": \"%s\", \"firmware\": \"c\", \"cpu\": {\"load\": %.17g, \"isrs\": {",
            b->part, load);
    int first = 1;
    for (int k = 0; k < b->n_sources; k++) {
        Source *s = &b->sources[k];
        if (!s->handler) continue;
        fprintf(out, "%s\"%s\": {\"runs\": %llu, \"overruns\": %llu, \"lost\": %llu, "
                "\"worst_us\": %.17g}", first ? "" : ", ", s->name, (unsigned long long)s->runs,
                (unsigned long long)s->overruns, (unsigned long long)s->lost, s->worst_ns / 1e3);
        first = 0;
    }
    fputs("}}, ", out);
    hil_can_report(out);
    fputs(", \"sci\": {}, \"adc_conversions\": 0}\n", out);
}
