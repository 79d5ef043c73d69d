/* The ADC as driverlib's adc.h names it: 12-bit single-ended conversions over 0..3.0 V of
 * the inputs the board's wiring gives (a system file's adc = { A0 = "SIGNAL" }: channel 0 of
 * ADC-A reads that I/O signal, in volts), started by software or a CPU timer, with
 * end-of-conversion flags; ADCINT1-4 interrupt the CPU (INT_ADCA1, INT_ADCA2 ...). The
 * F28335 has one ADC, ADC-A here, with 16 channels; the F28379D ADC-A..D. ePWM triggers are
 * not modelled (ePWM is not emulated): a SOC set up for one stops the board. 16-bit and
 * differential modes are not modelled either. */
#ifndef HIL_ADC_H
#define HIL_ADC_H

#include "hil/base.h"

typedef enum {
    ADC_CLK_DIV_1_0 = 0, ADC_CLK_DIV_2_0 = 2, ADC_CLK_DIV_2_5 = 3, ADC_CLK_DIV_3_0 = 4,
    ADC_CLK_DIV_3_5 = 5, ADC_CLK_DIV_4_0 = 6, ADC_CLK_DIV_4_5 = 7, ADC_CLK_DIV_5_0 = 8,
    ADC_CLK_DIV_5_5 = 9, ADC_CLK_DIV_6_0 = 10, ADC_CLK_DIV_6_5 = 11, ADC_CLK_DIV_7_0 = 12,
    ADC_CLK_DIV_7_5 = 13, ADC_CLK_DIV_8_0 = 14, ADC_CLK_DIV_8_5 = 15
} ADC_ClkPrescale;
typedef enum { ADC_RESOLUTION_12BIT = 0, ADC_RESOLUTION_16BIT = 1 } ADC_Resolution;
typedef enum { ADC_MODE_SINGLE_ENDED = 0, ADC_MODE_DIFFERENTIAL = 1 } ADC_SignalMode;
typedef enum { ADC_REFERENCE_INTERNAL = 0, ADC_REFERENCE_EXTERNAL = 1 } ADC_ReferenceMode;
typedef enum { ADC_REFERENCE_3_3V = 0, ADC_REFERENCE_2_5V = 1 } ADC_ReferenceVoltage;
typedef enum {
    ADC_TRIGGER_SW_ONLY = 0, ADC_TRIGGER_CPU1_TINT0 = 1, ADC_TRIGGER_CPU1_TINT1 = 2,
    ADC_TRIGGER_CPU1_TINT2 = 3, ADC_TRIGGER_GPIO = 4, ADC_TRIGGER_EPWM1_SOCA = 5,
    ADC_TRIGGER_EPWM1_SOCB = 6, ADC_TRIGGER_EPWM2_SOCA = 7, ADC_TRIGGER_EPWM2_SOCB = 8,
    ADC_TRIGGER_EPWM12_SOCB = 28
} ADC_Trigger;
typedef enum {
    ADC_CH_ADCIN0, ADC_CH_ADCIN1, ADC_CH_ADCIN2, ADC_CH_ADCIN3, ADC_CH_ADCIN4, ADC_CH_ADCIN5,
    ADC_CH_ADCIN6, ADC_CH_ADCIN7, ADC_CH_ADCIN8, ADC_CH_ADCIN9, ADC_CH_ADCIN10, ADC_CH_ADCIN11,
    ADC_CH_ADCIN12, ADC_CH_ADCIN13, ADC_CH_ADCIN14, ADC_CH_ADCIN15
} ADC_Channel;
typedef enum {
    ADC_SOC_NUMBER0, ADC_SOC_NUMBER1, ADC_SOC_NUMBER2, ADC_SOC_NUMBER3, ADC_SOC_NUMBER4,
    ADC_SOC_NUMBER5, ADC_SOC_NUMBER6, ADC_SOC_NUMBER7, ADC_SOC_NUMBER8, ADC_SOC_NUMBER9,
    ADC_SOC_NUMBER10, ADC_SOC_NUMBER11, ADC_SOC_NUMBER12, ADC_SOC_NUMBER13, ADC_SOC_NUMBER14,
    ADC_SOC_NUMBER15
} ADC_SOCNumber;
typedef enum { ADC_INT_NUMBER1, ADC_INT_NUMBER2, ADC_INT_NUMBER3, ADC_INT_NUMBER4 } ADC_IntNumber;
/* ADC_forceMultipleSOC's mask */
#define ADC_FORCE_SOC0 0x0001U
#define ADC_FORCE_SOC1 0x0002U
#define ADC_FORCE_SOC2 0x0004U
#define ADC_FORCE_SOC3 0x0008U
#define ADC_FORCE_SOC4 0x0010U
#define ADC_FORCE_SOC5 0x0020U
#define ADC_FORCE_SOC6 0x0040U
#define ADC_FORCE_SOC7 0x0080U
#define ADC_FORCE_SOC8 0x0100U
#define ADC_FORCE_SOC9 0x0200U
#define ADC_FORCE_SOC10 0x0400U
#define ADC_FORCE_SOC11 0x0800U
#define ADC_FORCE_SOC12 0x1000U
#define ADC_FORCE_SOC13 0x2000U
#define ADC_FORCE_SOC14 0x4000U
#define ADC_FORCE_SOC15 0x8000U
typedef enum { ADC_PULSE_END_OF_ACQ_WIN = 0, ADC_PULSE_END_OF_CONV = 4 } ADC_PulseMode;

#define HIL_ADC(name, ...) hil_##name(HIL_SITE(#name), __VA_ARGS__)
void hil_ADC_setPrescaler(HilSite site, uint32_t base, ADC_ClkPrescale clkPrescale);
#define ADC_setPrescaler(base, prescale) HIL_ADC(ADC_setPrescaler, base, prescale)
void hil_ADC_setMode(HilSite site, uint32_t base, ADC_Resolution resolution,
                     ADC_SignalMode signalMode);
#define ADC_setMode(base, resolution, mode) HIL_ADC(ADC_setMode, base, resolution, mode)
void hil_ADC_setVREF(HilSite site, uint32_t base, ADC_ReferenceMode refMode,
                     ADC_ReferenceVoltage refVoltage);
#define ADC_setVREF(base, mode, voltage) HIL_ADC(ADC_setVREF, base, mode, voltage)
void hil_ADC_setInterruptPulseMode(HilSite site, uint32_t base, ADC_PulseMode pulseMode);
#define ADC_setInterruptPulseMode(base, mode) HIL_ADC(ADC_setInterruptPulseMode, base, mode)
void hil_ADC_enableConverter(HilSite site, uint32_t base);
#define ADC_enableConverter(base) HIL_ADC(ADC_enableConverter, base)
void hil_ADC_disableConverter(HilSite site, uint32_t base);
#define ADC_disableConverter(base) HIL_ADC(ADC_disableConverter, base)
void hil_ADC_setupSOC(HilSite site, uint32_t base, ADC_SOCNumber socNumber, ADC_Trigger trigger,
                      ADC_Channel channel, uint32_t sampleWindow);
#define ADC_setupSOC(base, soc, trigger, channel, window) \
    HIL_ADC(ADC_setupSOC, base, soc, trigger, channel, window)
void hil_ADC_forceSOC(HilSite site, uint32_t base, ADC_SOCNumber socNumber);
#define ADC_forceSOC(base, soc) HIL_ADC(ADC_forceSOC, base, soc)
void hil_ADC_forceMultipleSOC(HilSite site, uint32_t base, uint16_t socMask);
#define ADC_forceMultipleSOC(base, mask) HIL_ADC(ADC_forceMultipleSOC, base, mask)
uint16_t hil_ADC_readResult(HilSite site, uint32_t resultBase, ADC_SOCNumber socNumber);
#define ADC_readResult(base, soc) HIL_ADC(ADC_readResult, base, soc)
void hil_ADC_setInterruptSource(HilSite site, uint32_t base, ADC_IntNumber adcIntNum,
                                ADC_SOCNumber socNumber);
#define ADC_setInterruptSource(base, n, soc) HIL_ADC(ADC_setInterruptSource, base, n, soc)
void hil_ADC_enableInterrupt(HilSite site, uint32_t base, ADC_IntNumber adcIntNum);
#define ADC_enableInterrupt(base, n) HIL_ADC(ADC_enableInterrupt, base, n)
void hil_ADC_disableInterrupt(HilSite site, uint32_t base, ADC_IntNumber adcIntNum);
#define ADC_disableInterrupt(base, n) HIL_ADC(ADC_disableInterrupt, base, n)
void hil_ADC_clearInterruptStatus(HilSite site, uint32_t base, ADC_IntNumber adcIntNum);
#define ADC_clearInterruptStatus(base, n) HIL_ADC(ADC_clearInterruptStatus, base, n)
bool hil_ADC_getInterruptStatus(HilSite site, uint32_t base, ADC_IntNumber adcIntNum);
#define ADC_getInterruptStatus(base, n) HIL_ADC(ADC_getInterruptStatus, base, n)
bool hil_ADC_getInterruptOverflowStatus(HilSite site, uint32_t base, ADC_IntNumber adcIntNum);
#define ADC_getInterruptOverflowStatus(base, n) HIL_ADC(ADC_getInterruptOverflowStatus, base, n)
void hil_ADC_clearInterruptOverflowStatus(HilSite site, uint32_t base, ADC_IntNumber adcIntNum);
#define ADC_clearInterruptOverflowStatus(base, n) \
    HIL_ADC(ADC_clearInterruptOverflowStatus, base, n)
bool hil_ADC_isBusy(HilSite site, uint32_t base);
#define ADC_isBusy(base) HIL_ADC(ADC_isBusy, base)

HIL_NOT_EMULATED(ADC_setPPBReferenceOffset);
HIL_NOT_EMULATED(ADC_enablePPBEvent);
HIL_NOT_EMULATED(ADC_setBurstModeConfig);
HIL_NOT_EMULATED(ADC_enableBurstMode);

#endif
