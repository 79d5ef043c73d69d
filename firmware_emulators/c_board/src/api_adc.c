/* driverlib's ADC calls (hil/adc.h) on the board model's converters (model_adc.c). */
#include "hil/adc.h"
#include <string.h>

#include "runtime.h"

static int modules(void) { return strcmp(HIL_B->part, "TMS320F28335") ? N_ADC : 1; }

static int module_of(uint32_t base, const HilSite *site)
{
    static const uint32_t BASES[N_ADC] = {ADCA_BASE, ADCB_BASE, ADCC_BASE, ADCD_BASE};
    static const uint32_t RESULTS[N_ADC] = {ADCARESULT_BASE, ADCBRESULT_BASE, ADCCRESULT_BASE,
                                            ADCDRESULT_BASE};
    for (int k = 0; k < modules(); k++)
        if (base == BASES[k] || base == RESULTS[k]) return k;
    hil_site_stop(site, "base 0x%08X is not one of the %s's ADC modules (%s)", (unsigned)base,
                  HIL_B->part, modules() == 1 ? "ADCA_BASE" : "ADCA_BASE .. ADCD_BASE");
}

static int soc_of(int soc, const HilSite *site)
{
    if (soc < 0 || soc >= ADC_SOCS) hil_site_stop(site, "SOC %d: there are 16 (0..15)", soc);
    return soc;
}

static int int_of(int n, const HilSite *site)
{
    if (n < 0 || n > 3) hil_site_stop(site, "ADC interrupt %d: ADC_INT_NUMBER1..4", n + 1);
    return n;
}

static int enabled[N_ADC];

void hil_ADC_setPrescaler(HilSite site, uint32_t base, ADC_ClkPrescale clkPrescale)
{
    HIL_API;
    (void)module_of(base, &site);
    (void)clkPrescale; /* (conversions take 11 ADC clocks at SYSCLK / 4: docs/c-firmware.md) */
}

void hil_ADC_setMode(HilSite site, uint32_t base, ADC_Resolution resolution,
                     ADC_SignalMode signalMode)
{
    HIL_API;
    (void)module_of(base, &site);
    if (resolution != ADC_RESOLUTION_12BIT || signalMode != ADC_MODE_SINGLE_ENDED)
        hil_site_stop(&site, "the bench's ADCs convert 12-bit single-ended only");
}

void hil_ADC_setVREF(HilSite site, uint32_t base, ADC_ReferenceMode refMode,
                     ADC_ReferenceVoltage refVoltage)
{
    HIL_API;
    (void)module_of(base, &site);
    (void)refMode;
    (void)refVoltage; /* (the model's range is 0..3.0 V) */
}

void hil_ADC_setInterruptPulseMode(HilSite site, uint32_t base, ADC_PulseMode pulseMode)
{
    HIL_API;
    (void)module_of(base, &site);
    (void)pulseMode; /* (flags are set at the end of conversion) */
}

void hil_ADC_enableConverter(HilSite site, uint32_t base)
{
    HIL_API;
    enabled[module_of(base, &site)] = 1;
}

void hil_ADC_disableConverter(HilSite site, uint32_t base)
{
    HIL_API;
    enabled[module_of(base, &site)] = 0;
}

void hil_ADC_setupSOC(HilSite site, uint32_t base, ADC_SOCNumber socNumber, ADC_Trigger trigger,
                      ADC_Channel channel, uint32_t sampleWindow)
{
    HIL_API;
    int k = module_of(base, &site), soc = soc_of((int)socNumber, &site);
    if ((int)channel < 0 || channel > ADC_CH_ADCIN15)
        hil_site_stop(&site, "channel %d: ADCIN0..15", (int)channel);
    if (trigger > ADC_TRIGGER_CPU1_TINT2)
        hil_site_stop(&site, "trigger %d: the bench starts conversions by software and CPU "
                      "timers only (ePWM and GPIO triggers are not modelled)", (int)trigger);
    if (sampleWindow < 1 || sampleWindow > 512)
        hil_site_stop(&site, "a sample window of %lu cycles (1..512)",
                      (unsigned long)sampleWindow);
    hil_adc_setup_soc(HIL_B, k, soc, (int)trigger, (int)channel, sampleWindow);
}

static void start(int k, uint16_t socs, const HilSite *site)
{
    if (!enabled[k])
        hil_site_stop(site, "ADC-%c is powered down (ADC_enableConverter first)", 'A' + k);
    hil_adc_force(HIL_B, k, socs);
}

void hil_ADC_forceSOC(HilSite site, uint32_t base, ADC_SOCNumber socNumber)
{
    HIL_API;
    start(module_of(base, &site), (uint16_t)(1U << soc_of((int)socNumber, &site)), &site);
}

void hil_ADC_forceMultipleSOC(HilSite site, uint32_t base, uint16_t socMask)
{
    HIL_API;
    start(module_of(base, &site), socMask, &site);
}

uint16_t hil_ADC_readResult(HilSite site, uint32_t resultBase, ADC_SOCNumber socNumber)
{
    HIL_API;
    return HIL_B->adc[module_of(resultBase, &site)].soc[soc_of((int)socNumber, &site)].result;
}

void hil_ADC_setInterruptSource(HilSite site, uint32_t base, ADC_IntNumber adcIntNum,
                                ADC_SOCNumber socNumber)
{
    HIL_API;
    HIL_B->adc[module_of(base, &site)].int_soc[int_of((int)adcIntNum, &site)] =
        soc_of((int)socNumber, &site);
}

void hil_ADC_enableInterrupt(HilSite site, uint32_t base, ADC_IntNumber adcIntNum)
{
    HIL_API;
    HIL_B->adc[module_of(base, &site)].int_enabled[int_of((int)adcIntNum, &site)] = 1;
}

void hil_ADC_disableInterrupt(HilSite site, uint32_t base, ADC_IntNumber adcIntNum)
{
    HIL_API;
    HIL_B->adc[module_of(base, &site)].int_enabled[int_of((int)adcIntNum, &site)] = 0;
}

void hil_ADC_clearInterruptStatus(HilSite site, uint32_t base, ADC_IntNumber adcIntNum)
{
    HIL_API;
    HIL_B->adc[module_of(base, &site)].int_flag[int_of((int)adcIntNum, &site)] = 0;
}

bool hil_ADC_getInterruptStatus(HilSite site, uint32_t base, ADC_IntNumber adcIntNum)
{
    HIL_API;
    return HIL_B->adc[module_of(base, &site)].int_flag[int_of((int)adcIntNum, &site)];
}

bool hil_ADC_getInterruptOverflowStatus(HilSite site, uint32_t base, ADC_IntNumber adcIntNum)
{
    HIL_API;
    return HIL_B->adc[module_of(base, &site)].int_overflow[int_of((int)adcIntNum, &site)];
}

void hil_ADC_clearInterruptOverflowStatus(HilSite site, uint32_t base, ADC_IntNumber adcIntNum)
{
    HIL_API;
    HIL_B->adc[module_of(base, &site)].int_overflow[int_of((int)adcIntNum, &site)] = 0;
}

bool hil_ADC_isBusy(HilSite site, uint32_t base)
{
    HIL_API;
    return HIL_B->adc[module_of(base, &site)].busy_until > HIL_B->now;
}
