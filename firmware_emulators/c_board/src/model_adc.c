/* The board model's ADCs: 12-bit converters over 0..3.0 V (code = round(V / 3.0 * 4095),
 * clipped), each with 16 start-of-conversion slots (SOCs) that a software force or a CPU
 * timer's expiry starts, and end-of-conversion interrupt flags (ADCINT1..4; ADCINT1 reaches
 * the CPU through the PIE).
 *
 * A SOC samples its channel's input at its start (the input's value then: sample-and-hold)
 * and its result and flag are there at its end: its sample window plus 11 cycles of the ADC
 * clock (SYSCLK / 4) later. (Its end is an event only if an ADCINT is sourced from that SOC when
 * it starts: the end of one that nothing flags changes nothing, and would cost a wake.) SOCs started together convert one after the other, lowest first;
 * a converter busy with earlier ones starts the next when it is free. The inputs' faults
 * (open: the reference; short: 0 V; stuck: the last code; drift: rate V/s from the fault's
 * first conversion on) are the Python HAL's too (firmware_emulators/hal/adc.py), and so is the
 * noise each conversion adds: Gaussian, of the board's ``adc_noise_v`` volts rms, from its seeded
 * generator (model_random.c), in the order the conversions sample. */
#include <math.h>
#include <string.h>

#include "model.h"


void hil_adc_init(Board *b)
{
    for (int k = 0; k < N_ADC; k++) {
        for (int c = 0; c < ADC_CHANNELS; c++) b->adc[k].source[c] = -1;
        for (int i = 0; i < 4; i++) b->adc[k].int_soc[i] = -1;
    }
}

int hil_adc_code(double volts)
{
    double code = nearbyint(volts / ADC_VREF * ADC_FULL_SCALE); /* (half to even) */
    return code < 0 ? 0 : code > ADC_FULL_SCALE ? ADC_FULL_SCALE : (int)code;
}

int hil_adc_noisy_code(HilRandom *r, double volts, double noise_v)
{
    if (noise_v != 0.0) volts += hil_random_gauss(r, 0.0, noise_v);
    return hil_adc_code(volts);
}

void hil_adc_set_fault(Board *b, int k, int channel, int mode, double rate)
{
    AdcModule *adc = &b->adc[k];
    adc->fault[channel] = mode;
    adc->fault_rate[channel] = rate;
    adc->fault_since[channel] = -1;
}

double hil_adc_fault_volts(int mode, double rate, int64_t since, int64_t now, double volts)
{
    switch (mode) {
    case ADC_FAULT_OPEN: return ADC_VREF;
    case ADC_FAULT_SHORT: return 0.0;
    case ADC_FAULT_STUCK: return NAN;
    case ADC_FAULT_DRIFT: return volts + rate * (double)(now - since) / NS_PER_S;
    default: return volts;
    }
}

double hil_adc_faulty(Board *b, int k, int channel, double volts)
{
    AdcModule *adc = &b->adc[k];
    if (adc->fault[channel] == ADC_FAULT_DRIFT && adc->fault_since[channel] < 0)
        adc->fault_since[channel] = b->now; /* (from its first conversion on) */
    return hil_adc_fault_volts(adc->fault[channel], adc->fault_rate[channel],
                               adc->fault_since[channel], b->now, volts);
}

void hil_adc_setup_soc(Board *b, int k, int soc, int trigger, int channel, uint32_t window)
{
    AdcSoc *s = &b->adc[k].soc[soc];
    s->channel = channel;
    s->trigger = trigger;
    s->window = window;
}

static void convert(Board *b, int k, int soc)
{
    AdcModule *adc = &b->adc[k];
    AdcSoc *s = &adc->soc[soc];
    int channel = s->channel, source = adc->source[channel];
    double volts = source >= 0 && b->ops->value ? b->ops->value(b, source) : 0.0;
    volts = hil_adc_faulty(b, k, channel, volts);
    if (!isnan(volts))
        adc->last[channel] = (uint16_t)hil_adc_noisy_code(&b->rng, volts, b->adc_noise_v);
    int64_t start = adc->busy_until > b->now ? adc->busy_until : b->now;
    adc->busy_until = start + hil_cycles_to_ns(b, s->window + ADC_CONVERSION_CYCLES);
    adc->conversions++;
    s->result = adc->last[channel]; /* (read before its end, it is the last one's: close) */
    for (int i = 0; i < 4; i++)
        if (adc->int_soc[i] == soc) { /* (an end nothing sets a flag for wakes nobody) */
            hil_schedule(b, adc->busy_until, EV_ADC, k * ADC_SOCS + soc, 0);
            break;
        }
}

void hil_adc_force(Board *b, int k, uint16_t socs)
{
    for (int soc = 0; soc < ADC_SOCS; soc++)
        if (socs >> soc & 1) convert(b, k, soc);
}

void hil_adc_timer(Board *b, int timer)
{
    for (int k = 0; k < N_ADC; k++)
        for (int soc = 0; soc < ADC_SOCS; soc++)
            if (b->adc[k].soc[soc].trigger == ADC_TRIGGER_TIMER0 + timer) convert(b, k, soc);
}

void hil_adc_done(Board *b, int arg)
{
    int k = arg / ADC_SOCS, soc = arg % ADC_SOCS;
    AdcModule *adc = &b->adc[k];
    for (int i = 0; i < 4; i++) {
        if (adc->int_soc[i] != soc || !adc->int_enabled[i]) continue;
        int was = adc->int_flag[i];
        adc->int_flag[i] = 1;
        if (was) { /* not cleared since its last: no new pulse, as on the chip */
            adc->int_overflow[i] = 1;
            continue;
        }
        /* ADCINT1: INT_ADCA1 .. INT_ADCD1 (PIE group 1); ADCINT2-4: group 10, four
         * channels an ADC (INT_ADCA_EVT, then INT_ADCA2 .. INT_ADCA4) */
        static const uint32_t ADCINT1[N_ADC] = {0x0101, 0x0102, 0x0103, 0x0106};
        Source *s = hil_source(b, i == 0 ? ADCINT1[k] : (uint32_t)(0x0A00 + k * 4 + 1 + i));
        if (s) hil_raise(b, s);
    }
}
