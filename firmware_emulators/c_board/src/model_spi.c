/* The board model's SPI masters and the absolute encoders on them (an AS5045-style 12-bit
 * encoder: firmware_emulators/hal/encoder.py says its frame and its faults).
 *
 * A word of ``width`` bits goes out and one comes in, MSB first, at the master's bit rate; the
 * time it takes is charged to the code that asked (an ISR lasts longer). An encoder latches a
 * new frame, the angle of that bus time, at the first word after its previous frame went out
 * whole (its chip select is released between frames: docs/c-firmware.md); its 18 bits are
 * followed by zeros. A device of the Python HAL's own (DEVICE_HOST) is the binding's. */
#include <math.h>

#include "model.h"

#define OCF 16
#define COF 8
#define MAG_INC 2
#define MAG_DEC 1

void hil_spi_config(Board *b, int k, int64_t bit_rate, int width)
{
    b->spi[k].bit_rate = bit_rate > 0 ? bit_rate : 1000000;
    b->spi[k].width = width;
}

void hil_spi_attach(Board *b, int k, int cs, int kind, int source, int zero_counts)
{
    SpiDevice *d = &b->spi[k].device[cs];
    d->kind = kind;
    d->source = source;
    d->zero_counts = zero_counts;
    d->fault = ENCODER_OK;
    d->pos = ENCODER_FRAME_BITS; /* the first word latches */
    if (!b->spi[k].bit_rate) b->spi[k].bit_rate = 1000000;
}

static uint32_t parity(uint32_t value) { return (uint32_t)__builtin_parity(value); }

static uint32_t encode(uint32_t counts, uint32_t status)
{
    uint32_t head = (counts & 0xFFFU) << 5 | (status & 0x1FU);
    return head << 1 | parity(head);
}

uint32_t hil_encoder_encode(uint32_t counts, uint32_t status) { return encode(counts, status); }

uint32_t hil_encoder_next(double angle, int zero_counts, int fault, uint32_t last)
{
    if (fault == ENCODER_STUCK) return last;
    long long counts = llrint(angle / 360.0 * 4096) + zero_counts; /* (half to even) */
    uint32_t frame = encode((uint32_t)(((counts % 4096) + 4096) % 4096), OCF);
    if (fault == ENCODER_PARITY) frame ^= 1U;
    else if (fault == ENCODER_MAGNET) frame = encode(frame >> 6, OCF | MAG_INC | MAG_DEC);
    else if (fault == ENCODER_CORDIC) frame = encode(frame >> 6, OCF | COF);
    return frame;
}

uint32_t hil_encoder_frame(Board *b, SpiDevice *d)
{
    double angle = d->fault == ENCODER_STUCK ? 0.0 : b->ops->value(b, d->source);
    d->last = hil_encoder_next(angle, d->zero_counts, d->fault, d->last);
    return d->last;
}

void hil_spi_charge(Board *b, int k, int bits)
{
    int64_t rate = b->spi[k].bit_rate ? b->spi[k].bit_rate : 1000000;
    b->charged += (uint64_t)((bits * b->clock_hz + rate - 1) / rate);
}

uint16_t hil_spi_word(Board *b, int k, int cs, int width)
{
    hil_spi_charge(b, k, width);
    return b->spi[k].received = hil_spi_clock(b, k, cs, width);
}

uint16_t hil_spi_clock(Board *b, int k, int cs, int width)
{
    SpiModule *spi = &b->spi[k];
    SpiDevice *d = &spi->device[cs];
    uint16_t word = 0;
    if (d->kind == DEVICE_ENCODER) {
        if (d->pos >= ENCODER_FRAME_BITS) {
            d->frame = hil_encoder_frame(b, d);
            d->pos = 0;
        }
        for (int i = 0; i < width; i++, d->pos++) {
            int bit = d->pos < ENCODER_FRAME_BITS
                      ? (int)(d->frame >> (ENCODER_FRAME_BITS - 1 - d->pos) & 1U) : 0;
            word = (uint16_t)(word << 1 | bit);
        }
    }
    return word;
}

/* A C board has one encoder an SPI module, on its SPISTE (select 0): the fault's ``cs`` names
 * the module (0: SPI-A), as a Python board's names the chip select of its one SPI master. */
void hil_encoder_fault(Board *b, int64_t param)
{
    int cs = (int)(param / 16) - 1, fault = (int)(param % 16);
    for (int k = 0; k < N_SPI; k++)
        for (int select = 0; select < SPI_SELECTS; select++) {
            SpiDevice *d = &b->spi[k].device[select];
            if (d->kind == DEVICE_ENCODER && (cs < 0 || cs == k))
                d->fault = fault;
        }
}
