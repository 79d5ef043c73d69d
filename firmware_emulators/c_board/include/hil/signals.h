/* The plant's values at a board's pins that no driverlib peripheral of the bench reads: a
 * servo drive's position, speed and current reported over its own interface, a switch's
 * state, a current command to the drive. They are the kernel's I/O signals (sample-and-hold:
 * bench/bus/server/signals.py), the same ones a Python board's inputs and outputs bind.
 *
 * Open each at set-up, before the first EINT. A name without a dot is the board's own pin:
 * HIL_openInput("position") on board MotorL1 reads the signal "MotorL1.position"; a name with
 * a dot is the signal of that name. */
#ifndef HIL_SIGNALS_H
#define HIL_SIGNALS_H

#include "hil/base.h"

#ifdef __cplusplus
extern "C" {
#endif

uint16_t hil_HIL_openInput(HilSite site, const char *name);
uint16_t hil_HIL_openOutput(HilSite site, const char *name);
/* The input's last value published for a bus time up to now; stops the board if none was. */
double hil_HIL_readInput(HilSite site, uint16_t input);
/* The output's value from the end of the running ISR on (from now, outside an ISR). A value
 * equal to the last one written is not sent again: its subscribers hold it. */
void hil_HIL_writeOutput(HilSite site, uint16_t output, double value);

#define HIL_openInput(name) hil_HIL_openInput(HIL_SITE("HIL_openInput"), name)
#define HIL_openOutput(name) hil_HIL_openOutput(HIL_SITE("HIL_openOutput"), name)
#define HIL_readInput(input) hil_HIL_readInput(HIL_SITE("HIL_readInput"), input)
#define HIL_writeOutput(output, value) \
    hil_HIL_writeOutput(HIL_SITE("HIL_writeOutput"), output, value)

#ifdef __cplusplus
}
#endif
#endif
