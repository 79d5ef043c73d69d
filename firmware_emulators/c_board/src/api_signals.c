/* The bench's plant I/O calls (hil/signals.h): the kernel's I/O signals a C board reads and
 * writes, as a Python board's Inputs and Outputs do (firmware_emulators/hal/pins.py). */
#include <string.h>

#include "hil/signals.h"
#include "options.h"
#include "runtime.h"

#define MAX_SIGNALS 64
#define SUBSCRIBE 1
#define PUBLISH 2

typedef struct {
    char *name;    /* the kernel's signal name */
    uint16_t index; /* the kernel's number for it */
    int known;     /* an input: a value came; an output: one was written */
    double value;
} Signal;

static Signal inputs[MAX_SIGNALS], outputs[MAX_SIGNALS];
static int n_inputs, n_outputs;

static uint16_t open_signal(const HilSite *site, const char *pin, int mode, Signal *table,
                            int *n)
{
    if (!pin || !*pin) hil_site_stop(site, "an empty signal name");
    if (hil_rt.running)
        hil_site_stop(site, "signal '%s': open inputs and outputs at set-up, before the first "
                      "EINT", pin);
    if (*n == MAX_SIGNALS)
        hil_site_stop(site, "signal '%s': a board has at most %d inputs and %d outputs", pin,
                      MAX_SIGNALS, MAX_SIGNALS);
    char name[256];
    int length = strchr(pin, '.') ? snprintf(name, sizeof name, "%s", pin)
                                  : snprintf(name, sizeof name, "%s.%s", hil_rt.name, pin);
    if (length >= (int)sizeof name) hil_site_stop(site, "signal '%s': name too long", pin);
    Signal *s = &table[*n];
    s->name = strdup(name);
    s->index = hil_link_open_signal(name, mode);
    s->known = mode == SUBSCRIBE && hil_held_value(name, &s->value); /* (--hold) */
    return (uint16_t)(*n)++;
}

uint16_t hil_HIL_openInput(HilSite site, const char *name)
{
    HIL_API;
    return open_signal(&site, name, SUBSCRIBE, inputs, &n_inputs);
}

uint16_t hil_HIL_openOutput(HilSite site, const char *name)
{
    HIL_API;
    return open_signal(&site, name, PUBLISH, outputs, &n_outputs);
}

double hil_HIL_readInput(HilSite site, uint16_t input)
{
    HIL_API;
    if (input >= n_inputs) hil_site_stop(&site, "input %u was not opened", (unsigned)input);
    Signal *s = &inputs[input];
    if (!s->known) hil_site_stop(&site, "input %u (signal %s) has no value yet",
                                 (unsigned)input, s->name);
    return s->value;
}

void hil_HIL_writeOutput(HilSite site, uint16_t output, double value)
{
    HIL_API;
    if (output >= n_outputs) hil_site_stop(&site, "output %u was not opened", (unsigned)output);
    Signal *s = &outputs[output];
    if (s->known && s->value == value) return;
    s->known = 1;
    s->value = value;
    uint8_t data[8];
    memcpy(data, &value, 8);
    hil_emit(HIL_B, SIGNAL_LINE, 0, s->index, 0, 8, data);
}

int hil_open_input(const char *name)
{
    static const HilSite wiring = {"the board's wiring", 0, "an input"};
    return open_signal(&wiring, name, SUBSCRIBE, inputs, &n_inputs);
}

double hil_input_value(int input, const char *what)
{
    Signal *s = &inputs[input];
    if (!s->known) hil_stop("%s: signal %s has no value yet", what, s->name);
    return s->value;
}

void hil_signal_update(uint16_t index, const uint8_t *data)
{
    for (int i = 0; i < n_inputs; i++)
        if (inputs[i].index == index) {
            memcpy(&inputs[i].value, data, 8);
            inputs[i].known = 1;
        }
}
