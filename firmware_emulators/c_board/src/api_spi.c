/* driverlib's SPI calls (hil/spi.h) on the board model's SPI masters (model_spi.c). */
#include "hil/spi.h"
#include "runtime.h"

static struct { int configured, enabled, width; } state[N_SPI];

static uint16_t take(const HilSite *site, int k, int block);
static void write_word(const HilSite *site, int k, uint16_t word, const char *buffer);

/* a word written left-justified, as it comes in: right-justified */
static uint16_t justified(uint16_t data, int width)
{
    return (uint16_t)(width < 16 ? (data >> (16 - width)) & ((1U << width) - 1) : data);
}

static int module_of(uint32_t base, const HilSite *site)
{
    if (base == SPIA_BASE) return 0;
    if (base == SPIB_BASE) return 1;
    if (base == SPIC_BASE) return 2;
    hil_site_stop(site, "base 0x%08X is not an SPI module (SPIA_BASE, SPIB_BASE, SPIC_BASE)",
                  (unsigned)base);
}

void hil_SPI_setConfig(HilSite site, uint32_t base, uint32_t lspclkHz,
                       SPI_TransferProtocol protocol, SPI_Mode mode, uint32_t bitRate,
                       uint16_t dataWidth)
{
    HIL_API;
    int k = module_of(base, &site);
    if (mode != SPI_MODE_MASTER && mode != SPI_MODE_MASTER_OD)
        hil_site_stop(&site, "SPI-%c as a slave: the bench's boards are SPI masters", 'A' + k);
    if (dataWidth < 1 || dataWidth > 16)
        hil_site_stop(&site, "a data width of %u bits (1..16)", (unsigned)dataWidth);
    if (bitRate == 0 || bitRate > lspclkHz / 4)
        hil_site_stop(&site, "a bit rate of %lu with LSPCLK at %lu Hz (at most LSPCLK / 4)",
                      (unsigned long)bitRate, (unsigned long)lspclkHz);
    (void)protocol; /* (the device answers in any mode: clock phase is not modelled) */
    hil_spi_config(HIL_B, k, bitRate, dataWidth);
    state[k].configured = 1;
    state[k].width = dataWidth;
}

void hil_SPI_enableModule(HilSite site, uint32_t base)
{
    HIL_API;
    int k = module_of(base, &site);
    if (!state[k].configured) hil_site_stop(&site, "SPI-%c before SPI_setConfig", 'A' + k);
    state[k].enabled = 1;
}

void hil_SPI_disableModule(HilSite site, uint32_t base)
{
    HIL_API;
    state[module_of(base, &site)].enabled = 0;
}

void hil_SPI_setEmulationMode(HilSite site, uint32_t base, SPI_EmulationMode mode)
{
    HIL_API;
    (void)module_of(base, &site);
    (void)mode;
}

void hil_SPI_disableFIFO(HilSite site, uint32_t base)
{
    HIL_API;
    hil_spi_fifo(HIL_B, module_of(base, &site), 0);
}

void hil_SPI_writeDataBlockingNonFIFO(HilSite site, uint32_t base, uint16_t data)
{
    HIL_API;
    int k = module_of(base, &site);
    if (!state[k].enabled)
        hil_site_stop(&site, "SPI-%c is not enabled (SPI_setConfig, then SPI_enableModule)",
                      'A' + k);
    if (HIL_B->spi[k].fifo)
        hil_site_stop(&site, "SPI-%c has its FIFOs on: SPI_writeDataBlockingFIFO or "
                      "SPI_writeDataNonBlocking", 'A' + k);
    int width = state[k].width;
    if (HIL_B->spi[k].int_enable & SPI_RX_DATA_TX_EMPTY) { /* (its end raises SPIINT) */
        write_word(&site, k, justified(data, width), "transmit buffer");
        return;
    }
    if (HIL_B->spi[k].loopback) { /* (what goes out comes back) */
        hil_spi_charge(HIL_B, k, width);
        HIL_B->spi[k].received = justified(data, width);
        return;
    }
    (void)data; /* (the encoder listens to nothing: its frame is its own) */
    hil_spi_word(HIL_B, k, 0, width); /* (the device on SPISTE answers) */
}

uint16_t hil_SPI_readDataBlockingNonFIFO(HilSite site, uint32_t base)
{
    HIL_API;
    int k = module_of(base, &site);
    if (!state[k].enabled) hil_site_stop(&site, "SPI-%c is not enabled", 'A' + k);
    SpiModule *s = &HIL_B->spi[k];
    if (s->fifo)
        hil_site_stop(&site, "SPI-%c has its FIFOs on: SPI_readDataBlockingFIFO or "
                      "SPI_readDataNonBlocking", 'A' + k);
    if (hil_spi_rx_level(HIL_B, k) || s->n_way) /* (a word written non-blocking: wait for it) */
        return take(&site, k, 1);
    return s->received; /* (the polled word of SPI_writeDataBlockingNonFIFO) */
}

/* --- the FIFOs and their interrupts (model_spi_fifo.c) --- */

static int enabled(uint32_t base, const HilSite *site)
{
    int k = module_of(base, site);
    if (!state[k].enabled)
        hil_site_stop(site, "SPI-%c is not enabled (SPI_setConfig, then SPI_enableModule)",
                      'A' + k);
    return k;
}

void hil_SPI_enableFIFO(HilSite site, uint32_t base)
{
    HIL_API;
    hil_spi_fifo(HIL_B, module_of(base, &site), 1);
}

void hil_SPI_resetFIFO(HilSite site, uint32_t base, int tx, int rx)
{
    HIL_API;
    hil_spi_fifo_reset(HIL_B, module_of(base, &site), tx, rx);
}

void hil_SPI_setFIFOInterruptLevel(HilSite site, uint32_t base, SPI_TxFIFOLevel txLevel,
                                   SPI_RxFIFOLevel rxLevel)
{
    HIL_API;
    int k = module_of(base, &site);
    if ((int)txLevel < 0 || txLevel > SPI_FIFO_TX16 || (int)rxLevel < 0 ||
        (rxLevel > SPI_FIFO_RX16 && rxLevel != SPI_FIFO_RXDEFAULT))
        hil_site_stop(&site, "FIFO interrupt levels %d / %d: SPI_FIFO_TX0..16, SPI_FIFO_RX0..16",
                      (int)txLevel, (int)rxLevel);
    hil_spi_int_levels(HIL_B, k, (int)txLevel, (int)rxLevel);
}

void hil_SPI_getFIFOInterruptLevel(HilSite site, uint32_t base, SPI_TxFIFOLevel *txLevel,
                                   SPI_RxFIFOLevel *rxLevel)
{
    HIL_API;
    SpiModule *s = &HIL_B->spi[module_of(base, &site)];
    *txLevel = (SPI_TxFIFOLevel)s->tx_int_level;
    *rxLevel = (SPI_RxFIFOLevel)s->rx_int_level;
}

int hil_SPI_query(HilSite site, uint32_t base, int what)
{
    HIL_API;
    int k = module_of(base, &site);
    int flags = hil_spi_status(HIL_B, k); /* (what ended by now: an interrupt it raises runs) */
    switch (what) {
    case 0: return hil_spi_tx_level(HIL_B, k);                      /* SPI_getTxFIFOStatus */
    case 1: return hil_spi_rx_level(HIL_B, k);                      /* SPI_getRxFIFOStatus */
    case 2: return flags;                                           /* SPI_getInterruptStatus */
    default: return HIL_B->spi[k].n_way > 0;                        /* SPI_isBusy */
    }
}

static void need_fifo(int k, const char *call, const HilSite *site)
{
    if (!HIL_B->spi[k].fifo)
        hil_site_stop(site, "%s with SPI-%c's FIFOs off: SPI_enableFIFO first, or the "
                      "...BlockingNonFIFO calls", call, 'A' + k);
}

void hil_SPI_write(HilSite site, uint32_t base, uint16_t data, int block)
{
    HIL_API;
    int k = enabled(base, &site);
    if (block) need_fifo(k, "SPI_writeDataBlockingFIFO", &site);
    uint16_t word = justified(data, state[k].width);
    if (block) write_word(&site, k, word, "transmit FIFO");
    else hil_spi_push(HIL_B, k, word); /* (into a full FIFO: lost, as on the chip) */
}

/* a blocking write: it waits for room in bus time (in main(); an ISR's words start at its
 * end, so there it cannot) */
static void write_word(const HilSite *site, int k, uint16_t word, const char *buffer)
{
    int depth = HIL_B->spi[k].fifo ? SPI_FIFO : 1;
    while (hil_spi_tx_level(HIL_B, k) >= depth) {
        int64_t room = hil_spi_tx_room_at(HIL_B, k);
        if (hil_on_runtime_thread() || room == NO_WAKE)
            hil_site_stop(site, "SPI-%c's %s is full in an ISR: bus time stands still there "
                          "(its words start at its end); write at most %d word%s an ISR, or "
                          "from main()", 'A' + k, buffer, depth, depth > 1 ? "s" : "");
        hil_background_wait(room);
    }
    hil_spi_push(HIL_B, k, word);
}

static uint16_t take(const HilSite *site, int k, int block)
{
    uint16_t word = 0;
    while (!hil_spi_pop(HIL_B, k, &word)) {
        if (!block) return HIL_B->spi[k].received; /* (nothing new: the last word again) */
        int64_t at = hil_spi_rx_word_at(HIL_B, k);
        if (hil_on_runtime_thread() || at == NO_WAKE)
            hil_site_stop(site, "SPI-%c's receive FIFO is empty %s", 'A' + k,
                          at == NO_WAKE && !hil_on_runtime_thread()
                          ? "and no word is on its way: write one first"
                          : "in an ISR: bus time stands still there, no word can come; read "
                            "what SPI_getRxFIFOStatus says is there");
        hil_background_wait(at);
    }
    HIL_B->spi[k].received = word;
    return word;
}

uint16_t hil_SPI_read(HilSite site, uint32_t base, int block)
{
    HIL_API;
    int k = enabled(base, &site);
    if (block) need_fifo(k, "SPI_readDataBlockingFIFO", &site);
    return take(&site, k, block);
}

void hil_SPI_interrupts(HilSite site, uint32_t base, uint32_t intFlags, int on)
{
    HIL_API;
    int k = module_of(base, &site);
    if (intFlags & ~(uint32_t)(SPI_INT_RX_OVERRUN | SPI_INT_RX_DATA_TX_EMPTY | SPI_INT_RXFF |
                               SPI_INT_RXFF_OVERFLOW | SPI_INT_TXFF))
        hil_site_stop(&site, "SPI interrupt flags 0x%04X: SPI_INT_RX_OVERRUN, "
                      "SPI_INT_RX_DATA_TX_EMPTY, SPI_INT_RXFF, SPI_INT_RXFF_OVERFLOW, "
                      "SPI_INT_TXFF", (unsigned)intFlags);
    SpiModule *s = &HIL_B->spi[k];
    hil_spi_interrupts(HIL_B, k, on ? s->int_enable | (int)intFlags
                                    : s->int_enable & ~(int)intFlags);
}

void hil_SPI_clearInterruptStatus(HilSite site, uint32_t base, uint32_t intFlags)
{
    HIL_API;
    hil_spi_clear(HIL_B, module_of(base, &site), (int)intFlags);
}

void hil_SPI_loopback(HilSite site, uint32_t base, int on)
{
    HIL_API;
    hil_spi_loopback(HIL_B, module_of(base, &site), on);
}
