/* SPI as driverlib's spi.h names it, for a master whose devices the board's wiring gives: an
 * absolute encoder on a module's SPISTE (a system file's spi = { A = "SIGNAL" }: the
 * encoder's angle in degrees is that I/O signal). A word of the configured width goes out and
 * one comes in at the configured bit rate; the wait is charged to the running ISR (in the
 * background loop, to nothing: docs/c-firmware.md). The FIFOs are not modelled. */
#ifndef HIL_SPI_H
#define HIL_SPI_H

#include "hil/base.h"

typedef enum {
    SPI_PROT_POL0PHA0, SPI_PROT_POL0PHA1, SPI_PROT_POL1PHA0, SPI_PROT_POL1PHA1
} SPI_TransferProtocol;
typedef enum { SPI_MODE_SLAVE, SPI_MODE_MASTER, SPI_MODE_SLAVE_OD, SPI_MODE_MASTER_OD } SPI_Mode;
typedef enum {
    SPI_EMULATION_STOP_MIDWAY, SPI_EMULATION_FREE_RUN, SPI_EMULATION_STOP_AFTER_TRANSMIT
} SPI_EmulationMode;

#define HIL_SPI(name, ...) hil_##name(HIL_SITE(#name), __VA_ARGS__)
void hil_SPI_setConfig(HilSite site, uint32_t base, uint32_t lspclkHz,
                       SPI_TransferProtocol protocol, SPI_Mode mode, uint32_t bitRate,
                       uint16_t dataWidth);
#define SPI_setConfig(base, lspclk, protocol, mode, rate, width) \
    HIL_SPI(SPI_setConfig, base, lspclk, protocol, mode, rate, width)
void hil_SPI_enableModule(HilSite site, uint32_t base);
#define SPI_enableModule(base) HIL_SPI(SPI_enableModule, base)
void hil_SPI_disableModule(HilSite site, uint32_t base);
#define SPI_disableModule(base) HIL_SPI(SPI_disableModule, base)
void hil_SPI_setEmulationMode(HilSite site, uint32_t base, SPI_EmulationMode mode);
#define SPI_setEmulationMode(base, mode) HIL_SPI(SPI_setEmulationMode, base, mode)
void hil_SPI_disableFIFO(HilSite site, uint32_t base);
#define SPI_disableFIFO(base) HIL_SPI(SPI_disableFIFO, base)
/* (data left-justified for words narrower than 16 bits, as driverlib has it) */
void hil_SPI_writeDataBlockingNonFIFO(HilSite site, uint32_t base, uint16_t data);
#define SPI_writeDataBlockingNonFIFO(base, data) HIL_SPI(SPI_writeDataBlockingNonFIFO, base, data)
/* (the word received, right-justified) */
uint16_t hil_SPI_readDataBlockingNonFIFO(HilSite site, uint32_t base);
#define SPI_readDataBlockingNonFIFO(base) HIL_SPI(SPI_readDataBlockingNonFIFO, base)

HIL_NOT_EMULATED(SPI_enableFIFO);
HIL_NOT_EMULATED(SPI_writeDataBlockingFIFO);
HIL_NOT_EMULATED(SPI_readDataBlockingFIFO);
HIL_NOT_EMULATED(SPI_enableInterrupt);
HIL_NOT_EMULATED(SPI_enableLoopback);

#endif
