/* The background loop (background.c): the firmware's main() on its own stack, run by the
 * runtime between wakes and preempted by it (docs/c-firmware.md). */
#ifndef HIL_BACKGROUND_H
#define HIL_BACKGROUND_H

#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>

void hil_background_start(void); /* main()'s context, not yet run */
void hil_background_setup(void); /* main() from reset until its first EINT or wait */
void hil_background_turn(int isrs_ran); /* its turn after a wake's ISRs, or its delay */
void hil_background_due(void);   /* its wait for bus time is over */
int hil_in_firmware(void);       /* main() is running (not the runtime, not an ISR) */
void hil_background_report(FILE *out); /* its turns, and what it does at the end */
void hil_background_probe(int sig, siginfo_t *info, void *context); /* the idle probe */
int hil_background_live(void);   /* main() may poll: it neither waits nor idles nor ended */
extern atomic_llong hil_firmware_since; /* wall us main() was entered; 0 while it is out */

#endif
