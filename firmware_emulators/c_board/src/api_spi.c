/* driverlib's SPI calls (hil/spi.h) on the board model's SPI masters (model_spi.c). */
#include "hil/spi.h"
#include "runtime.h"

static struct { int configured, enabled, width; } state[N_SPI];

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
    (void)module_of(base, &site);
}

void hil_SPI_writeDataBlockingNonFIFO(HilSite site, uint32_t base, uint16_t data)
{
    HIL_API;
    int k = module_of(base, &site);
    if (!state[k].enabled)
        hil_site_stop(&site, "SPI-%c is not enabled (SPI_setConfig, then SPI_enableModule)",
                      'A' + k);
    (void)data; /* (the encoder listens to nothing: its frame is its own) */
    hil_spi_word(HIL_B, k, 0, state[k].width); /* (the device on SPISTE answers) */
}

uint16_t hil_SPI_readDataBlockingNonFIFO(HilSite site, uint32_t base)
{
    HIL_API;
    int k = module_of(base, &site);
    if (!state[k].enabled) hil_site_stop(&site, "SPI-%c is not enabled", 'A' + k);
    return HIL_B->spi[k].received;
}
