/* The device-support header driverlib examples include: the board's clock, its set-up calls
 * and the delay. DEVICE_SYSCLK_FREQ is the emulated part's clock (the build defines
 * HIL_SYSCLK_HZ from the board model: 200 MHz on the F28379D, 150 MHz on the F28335).
 * Replaces C2000Ware's device.h/device.c; nothing of them is copied. */
#ifndef HIL_DEVICE_H
#define HIL_DEVICE_H

#include "driverlib.h"

#ifndef HIL_SYSCLK_HZ
#error "HIL_SYSCLK_HZ is not defined: build C firmware with hil-bench build (docs/c-firmware.md)"
#endif

#define DEVICE_SYSCLK_FREQ ((uint32_t)HIL_SYSCLK_HZ)
#define DEVICE_LSPCLK_FREQ (DEVICE_SYSCLK_FREQ / 4U)
#define DEVICE_OSCSRC_FREQ 10000000U

/* the LaunchPad's LEDs, CAN and SCI pins, as TI's device.h for the F28379D LaunchPad names them */
#define DEVICE_GPIO_PIN_LED1 31U
#define DEVICE_GPIO_PIN_LED2 34U
#define DEVICE_GPIO_CFG_LED1 GPIO_31_GPIO31
#define DEVICE_GPIO_CFG_LED2 GPIO_34_GPIO34
#define DEVICE_GPIO_PIN_CANTXA 31U
#define DEVICE_GPIO_PIN_CANRXA 30U
#define DEVICE_GPIO_CFG_CANTXA GPIO_31_CANTXA
#define DEVICE_GPIO_CFG_CANRXA GPIO_30_CANRXA
#define DEVICE_GPIO_PIN_CANTXB 12U
#define DEVICE_GPIO_PIN_CANRXB 17U
#define DEVICE_GPIO_CFG_CANTXB GPIO_12_CANTXB
#define DEVICE_GPIO_CFG_CANRXB GPIO_17_CANRXB
#define DEVICE_GPIO_PIN_SCIRXDA 28U
#define DEVICE_GPIO_PIN_SCITXDA 29U
#define DEVICE_GPIO_CFG_SCIRXDA GPIO_28_SCIRXDA
#define DEVICE_GPIO_CFG_SCITXDA GPIO_29_SCITXDA

/* the watch variables TI's examples count passes and failures in (device.c's) */
extern uint32_t Example_PassCount;
extern uint32_t Example_Fail;

void Device_init(void);
void Device_initGPIO(void);
void Device_enableAllPeripherals(void);
void hil_delay_us(double us);
#define DEVICE_DELAY_US(x) hil_delay_us((double)(x))

#endif
