/* GPIO as driverlib's gpio.h names it. Pin multiplexing, pads and qualification configure
 * nothing the bench models (a pin is a level); a write from an ISR takes effect at the ISR's
 * end, as every output does (docs/c-firmware.md). */
#ifndef HIL_GPIO_H
#define HIL_GPIO_H

#include "hil/base.h"

typedef enum { GPIO_DIR_MODE_IN, GPIO_DIR_MODE_OUT } GPIO_Direction;
typedef enum { GPIO_QUAL_SYNC, GPIO_QUAL_3SAMPLE, GPIO_QUAL_6SAMPLE, GPIO_QUAL_ASYNC } GPIO_QualificationMode;
typedef enum { GPIO_CORE_CPU1, GPIO_CORE_CPU1_CLA1, GPIO_CORE_CPU2, GPIO_CORE_CPU2_CLA1 } GPIO_CoreSelect;
#define GPIO_PIN_TYPE_STD 0x0000U
#define GPIO_PIN_TYPE_PULLUP 0x0001U
#define GPIO_PIN_TYPE_INVERT 0x0002U
#define GPIO_PIN_TYPE_OD 0x0004U

void hil_GPIO_writePin(HilSite site, uint32_t pin, uint32_t outVal);
#define GPIO_writePin(pin, value) hil_GPIO_writePin(HIL_SITE("GPIO_writePin"), (pin), (value))
uint32_t hil_GPIO_readPin(HilSite site, uint32_t pin);
#define GPIO_readPin(pin) hil_GPIO_readPin(HIL_SITE("GPIO_readPin"), (pin))
void hil_GPIO_togglePin(HilSite site, uint32_t pin);
#define GPIO_togglePin(pin) hil_GPIO_togglePin(HIL_SITE("GPIO_togglePin"), (pin))
void hil_GPIO_setDirectionMode(HilSite site, uint32_t pin, GPIO_Direction pinIO);
#define GPIO_setDirectionMode(pin, dir) \
    hil_GPIO_setDirectionMode(HIL_SITE("GPIO_setDirectionMode"), (pin), (dir))
void hil_GPIO_setPadConfig(HilSite site, uint32_t pin, uint32_t pinType);
#define GPIO_setPadConfig(pin, type) hil_GPIO_setPadConfig(HIL_SITE("GPIO_setPadConfig"), (pin), (type))
void hil_GPIO_setQualificationMode(HilSite site, uint32_t pin, GPIO_QualificationMode mode);
#define GPIO_setQualificationMode(pin, mode) \
    hil_GPIO_setQualificationMode(HIL_SITE("GPIO_setQualificationMode"), (pin), (mode))
void hil_GPIO_setMasterCore(HilSite site, uint32_t pin, GPIO_CoreSelect core);
#define GPIO_setMasterCore(pin, core) hil_GPIO_setMasterCore(HIL_SITE("GPIO_setMasterCore"), (pin), (core))
void GPIO_setPinConfig(uint32_t pinConfig); /* the pin mux: not modelled */

HIL_NOT_EMULATED(GPIO_setInterruptPin);
HIL_NOT_EMULATED(GPIO_setInterruptType);
HIL_NOT_EMULATED(GPIO_enableInterrupt);
HIL_NOT_EMULATED(GPIO_readPortData);
HIL_NOT_EMULATED(GPIO_writePortData);

#endif
