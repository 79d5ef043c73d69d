/* A C board's command line, as the bench's runner writes it (firmware_emulators/c_build.py
 * names the executable; bench/systems/board_processes.py gives the options). */
#ifndef HIL_OPTIONS_H
#define HIL_OPTIONS_H

#include <stdint.h>

#include "model.h"

#define MAX_ISR_OPTIONS 16

typedef struct {
    const char *can_lines[2]; /* CAN-A, CAN-B: the kernel lines they sit on */
    const char *report;
    const char *isr_names[MAX_ISR_OPTIONS];
    uint32_t isr_cycles[MAX_ISR_OPTIONS];
    int n_isr;
    uint64_t background_blocks; /* the background loop's turn, in basic blocks */
    double hang_s;
    int gpio_pins;
    int wait_debugger; /* stop after joining, for gdb -p (hil-bench up --debug) */
    int lock_step;     /* no running ahead: each event a wake of its own (a log to compare) */
    const char *encoders[N_SPI]; /* SPI-A..C: the angle signal of an encoder on SPISTE */
    int encoder_zero[N_SPI];
    const char *adc_inputs[N_ADC][16]; /* ADC-A..D channel 0..15: the signal it reads (V) */
    const char *seed_key; /* its noise's seed: hex of the key's bytes (hal/noise.py) */
    double adc_noise_v;   /* its ADC inputs' noise, volts rms */
    const char *sci_links[N_SCI];      /* SCI-A..D: the serial link it sits on */
} Options;
extern Options hil_options;

void hil_parse_options(int argc, char **argv);
void hil_attach_modules(void);       /* open the lines of the attached CAN modules */
uint32_t hil_isr_cycles(const char *name); /* the cycles declared for an ISR (default 1000) */
void hil_check_isr_options(void);    /* every declared ISR exists */
uint64_t hil_isr_runs(void);

/* the board's wiring and faults (options_wiring.c) */
int hil_wiring_option(const char *option, const char *value); /* 1: it was one */
void hil_apply_wiring(void);  /* after the model's set-up: protected messages, faults */
void hil_attach_wiring(void); /* once connected: the inputs its wiring reads */
int hil_held_value(const char *name, double *value); /* --hold: 1 and its value, else 0 */

#endif
