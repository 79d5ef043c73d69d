/* The pin configurations of driverlib's pin_map.h that the bench's boards use (the LaunchPad's
 * SCI, CAN and LED pins), as GPIO_setPinConfig takes them: the GPyMUX register's offset, the
 * pin's field in it and the mux value, computed from the F2837xD's register layout (nothing
 * of TI's file is copied). The board model does not route pins: the wiring of a system file
 * says which link a module is on, so a configuration is taken and has no effect. */
#ifndef HIL_PIN_MAP_H
#define HIL_PIN_MAP_H

/* GPAMUX1 is at 0x06, GPAMUX2 at 0x08, each port's 0x40 after the last's; two bits a pin */
#define HIL_PIN_CONFIG(pin, mux) \
    ((((0x06U + ((pin) / 32U) * 0x40U + ((pin) % 32U >= 16U ? 2U : 0U)) << 16) | \
      ((((pin) % 16U) * 2U) << 8) | (mux)))

#define GPIO_12_CANTXB HIL_PIN_CONFIG(12U, 2U)
#define GPIO_17_CANRXB HIL_PIN_CONFIG(17U, 2U)
#define GPIO_18_SCITXDB HIL_PIN_CONFIG(18U, 2U)
#define GPIO_19_SCIRXDB HIL_PIN_CONFIG(19U, 2U)
#define GPIO_28_SCIRXDA HIL_PIN_CONFIG(28U, 1U)
#define GPIO_29_SCITXDA HIL_PIN_CONFIG(29U, 1U)
#define GPIO_30_CANRXA HIL_PIN_CONFIG(30U, 1U)
#define GPIO_31_CANTXA HIL_PIN_CONFIG(31U, 1U)
#define GPIO_31_GPIO31 HIL_PIN_CONFIG(31U, 0U)
#define GPIO_34_GPIO34 HIL_PIN_CONFIG(34U, 0U)

#endif
