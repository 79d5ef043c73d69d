/* What every header of the bench's driverlib needs: the C28x compiler's keywords defined away
 * for the host compiler, the base addresses firmware passes back to the API, and the marks the
 * API uses for calls the bench does not emulate (a build error naming the call) and for the
 * source line a refused argument came from.
 *
 * The bench writes its own implementation of driverlib's API; nothing here is TI's source.
 * The names, signatures and argument types are driverlib's, so that a node's sources build
 * unchanged; the numeric values of the constants are the bench's own (firmware only passes
 * them back). */
#ifndef HIL_BASE_H
#define HIL_BASE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* TI C2000 compiler keywords: nothing on the host */
#define __interrupt
#define interrupt
#define __cregister
#define cregister
#define __far
#define far
#define __near

/* C28x has no 8-bit type; its uint8_t does not exist either, but many sources use their own
 * typedefs: the host's stdint types stand in (the 16-bit char of the C28x is not modelled,
 * see docs/c-firmware.md) */

#ifndef HIL_NOT_EMULATED
/* A driverlib call the bench does not emulate: calling it is a build error with its name. */
#define HIL_NOT_EMULATED(name) \
    extern int name() __attribute__((error(#name " is not emulated by hil-bench")))
#endif

/* The source line of an API call, for the one line that stops a board on a bad argument. */
typedef struct { const char *file; int line; const char *call; } HilSite;
#define HIL_SITE(call) ((HilSite){__FILE__, __LINE__, call})

/* base addresses (the bench's values: firmware passes them back only) */
#define CPUTIMER0_BASE 0x0C00U
#define CPUTIMER1_BASE 0x0C08U
#define CPUTIMER2_BASE 0x0C10U
#define CANA_BASE 0x00048000U
#define CANB_BASE 0x0004A000U
#define SCIA_BASE 0x00007200U
#define SCIB_BASE 0x00007750U
#define SCIC_BASE 0x00007770U
#define SCID_BASE 0x00007790U
#define SPIA_BASE 0x00006100U
#define SPIB_BASE 0x00006110U
#define SPIC_BASE 0x00006120U
#define ADCA_BASE 0x00007400U
#define ADCB_BASE 0x00007480U
#define ADCC_BASE 0x00007500U
#define ADCD_BASE 0x00007580U
#define ADCARESULT_BASE 0x00000B00U
#define ADCBRESULT_BASE 0x00000B20U
#define ADCCRESULT_BASE 0x00000B40U
#define ADCDRESULT_BASE 0x00000B60U
#define GPIODATA_BASE 0x00007F00U

/* the bench's own calls, for what a host build adds to the chip */
void HIL_chargeCycles(uint32_t cycles); /* the running ISR takes this many more CPU cycles */
uint64_t HIL_getBusTimeNs(void);        /* the bus time the running code sees */
void HIL_fail(HilSite site, const char *what); /* stop the board: one line naming the call */

#ifdef __cplusplus
}
#endif
#endif
