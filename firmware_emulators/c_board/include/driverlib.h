/* The bench's driverlib: what C firmware for the F28379D (and, with the same calls, the
 * F28335) includes unchanged. It replaces C2000Ware's driverlib.h for a host build against the
 * emulated board; docs/c-firmware.md lists what is emulated. */
#ifndef HIL_DRIVERLIB_H
#define HIL_DRIVERLIB_H

#include "hil/base.h"
#include "hil/interrupt.h"
#include "hil/cputimer.h"
#include "hil/can.h"
#include "hil/gpio.h"
#include "hil/pin_map.h"
#include "hil/sysctl.h"
#include "hil/spi.h"
#include "hil/adc.h"
#include "hil/sci.h"
#include "hil/not_emulated.h"

#endif
