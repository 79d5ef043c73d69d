/* The three 32-bit CPU timers as driverlib's cputimer.h names them. A timer counts SYSCLK
 * through its prescaler: it interrupts every (PRD + 1) * (TDDR + 1) cycles of the board's
 * clock, as on the chip, from the moment it is started (CPUTimer_startTimer) or reloaded. A new
 * period or prescaler takes effect at the next reload, as the chip's counter reloads. */
#ifndef HIL_CPUTIMER_H
#define HIL_CPUTIMER_H

#include "hil/base.h"

typedef enum {
    CPUTIMER_EMULATIONMODE_STOPAFTERNEXTDECREMENT = 0x0000,
    CPUTIMER_EMULATIONMODE_STOPATZERO = 0x0400,
    CPUTIMER_EMULATIONMODE_RUNFREE = 0x0800
} CPUTimer_EmulationMode;

void hil_CPUTimer_setPeriod(HilSite site, uint32_t base, uint32_t periodCount);
#define CPUTimer_setPeriod(base, count) \
    hil_CPUTimer_setPeriod(HIL_SITE("CPUTimer_setPeriod"), (base), (count))
void hil_CPUTimer_setPreScaler(HilSite site, uint32_t base, uint16_t prescaler);
#define CPUTimer_setPreScaler(base, prescaler) \
    hil_CPUTimer_setPreScaler(HIL_SITE("CPUTimer_setPreScaler"), (base), (prescaler))
void hil_CPUTimer_op(HilSite site, uint32_t base, int op);
#define CPUTimer_enableInterrupt(base) hil_CPUTimer_op(HIL_SITE("CPUTimer_enableInterrupt"), (base), 0)
#define CPUTimer_disableInterrupt(base) hil_CPUTimer_op(HIL_SITE("CPUTimer_disableInterrupt"), (base), 1)
#define CPUTimer_startTimer(base) hil_CPUTimer_op(HIL_SITE("CPUTimer_startTimer"), (base), 2)
#define CPUTimer_stopTimer(base) hil_CPUTimer_op(HIL_SITE("CPUTimer_stopTimer"), (base), 3)
#define CPUTimer_reloadTimerCounter(base) \
    hil_CPUTimer_op(HIL_SITE("CPUTimer_reloadTimerCounter"), (base), 4)
#define CPUTimer_clearOverflowFlag(base) \
    hil_CPUTimer_op(HIL_SITE("CPUTimer_clearOverflowFlag"), (base), 5)
#define CPUTimer_resumeTimer(base) hil_CPUTimer_op(HIL_SITE("CPUTimer_resumeTimer"), (base), 6)
bool hil_CPUTimer_getTimerOverflowStatus(HilSite site, uint32_t base);
#define CPUTimer_getTimerOverflowStatus(base) \
    hil_CPUTimer_getTimerOverflowStatus(HIL_SITE("CPUTimer_getTimerOverflowStatus"), (base))
uint32_t hil_CPUTimer_getTimerCount(HilSite site, uint32_t base);
#define CPUTimer_getTimerCount(base) \
    hil_CPUTimer_getTimerCount(HIL_SITE("CPUTimer_getTimerCount"), (base))
void hil_CPUTimer_setEmulationMode(HilSite site, uint32_t base, CPUTimer_EmulationMode mode);
#define CPUTimer_setEmulationMode(base, mode) \
    hil_CPUTimer_setEmulationMode(HIL_SITE("CPUTimer_setEmulationMode"), (base), (mode))

HIL_NOT_EMULATED(CPUTimer_selectClockSource);

#endif
