/* sysctl.h: clocks and peripheral clocks configure nothing the bench models; the delay loop
 * takes its cycles (in an ISR, the ISR's; in the background loop, bus time). */
#ifndef HIL_SYSCTL_H
#define HIL_SYSCTL_H

#include "hil/base.h"

typedef uint32_t SysCtl_PeripheralPCLOCKCR;
#define SYSCTL_PERIPH_CLK_TIMER0 0x0300U
#define SYSCTL_PERIPH_CLK_TIMER1 0x0400U
#define SYSCTL_PERIPH_CLK_TIMER2 0x0500U
#define SYSCTL_PERIPH_CLK_CANA 0x000AU
#define SYSCTL_PERIPH_CLK_CANB 0x010AU
#define SYSCTL_PERIPH_CLK_SCIA 0x0007U
#define SYSCTL_PERIPH_CLK_SCIB 0x0107U
#define SYSCTL_PERIPH_CLK_SPIA 0x0008U
#define SYSCTL_PERIPH_CLK_ADCA 0x000DU

void SysCtl_enablePeripheral(SysCtl_PeripheralPCLOCKCR peripheral);
void SysCtl_disablePeripheral(SysCtl_PeripheralPCLOCKCR peripheral);
void SysCtl_delay(uint32_t count); /* 5 cycles per count, as the chip's loop */
void SysCtl_disableWatchdog(void);
void SysCtl_enableWatchdog(void);
void SysCtl_serviceWatchdog(void);

HIL_NOT_EMULATED(SysCtl_setClock);
HIL_NOT_EMULATED(SysCtl_resetDevice);
HIL_NOT_EMULATED(SysCtl_setLowSpeedClock);

#endif
