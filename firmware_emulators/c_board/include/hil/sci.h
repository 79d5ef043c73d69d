/* SCI as driverlib's sci.h names it: a UART (8N1) with 16-level FIFOs on the serial link the
 * board's wiring gives (a system file's sci = { A = "LINK" }). Bytes written leave at the end
 * of the ISR that wrote them (now, from main()) at the link's baud rate; received bytes wait
 * in the receive FIFO and wake the board as they arrive. A blocking call in main() waits in
 * bus time; in an ISR it cannot be met (bus time stands still in an ISR) and stops the board.
 * The FIFO interrupts (TXFF, RXFF at their levels), TXRDY / RXRDY without the FIFOs and RXERR
 * reach the CPU as INT_SCIx_TX / INT_SCIx_RX; SCI_enableLoopback wires the transmitter to the
 * receiver (its bytes then reach no link, and the SCI needs none). */
#ifndef HIL_SCI_H
#define HIL_SCI_H

#include "hil/base.h"

#define SCI_CONFIG_WLEN_MASK 0x0007U
#define SCI_CONFIG_WLEN_8 0x0007U
#define SCI_CONFIG_WLEN_7 0x0006U
#define SCI_CONFIG_WLEN_6 0x0005U
#define SCI_CONFIG_WLEN_5 0x0004U
#define SCI_CONFIG_WLEN_4 0x0003U
#define SCI_CONFIG_WLEN_3 0x0002U
#define SCI_CONFIG_WLEN_2 0x0001U
#define SCI_CONFIG_WLEN_1 0x0000U
#define SCI_CONFIG_STOP_MASK 0x0080U
#define SCI_CONFIG_STOP_ONE 0x0000U
#define SCI_CONFIG_STOP_TWO 0x0080U
#define SCI_CONFIG_PAR_MASK 0x0060U
#define SCI_CONFIG_PAR_NONE 0x0000U
#define SCI_CONFIG_PAR_EVEN 0x0060U
#define SCI_CONFIG_PAR_ODD 0x0020U

#define SCI_RXSTATUS_WAKE 0x0002U
#define SCI_RXSTATUS_PARITY 0x0004U
#define SCI_RXSTATUS_OVERRUN 0x0008U
#define SCI_RXSTATUS_FRAMING 0x0010U
#define SCI_RXSTATUS_BREAK 0x0020U
#define SCI_RXSTATUS_READY 0x0040U
#define SCI_RXSTATUS_ERROR 0x0080U

#define SCI_INT_RXERR 0x01U
#define SCI_INT_RXRDY_BRKDT 0x02U
#define SCI_INT_TXRDY 0x04U
#define SCI_INT_TXFF 0x08U
#define SCI_INT_RXFF 0x10U
#define SCI_INT_FE 0x20U
#define SCI_INT_OE 0x40U
#define SCI_INT_PE 0x80U

typedef enum {
    SCI_FIFO_TX0, SCI_FIFO_TX1, SCI_FIFO_TX2, SCI_FIFO_TX3, SCI_FIFO_TX4, SCI_FIFO_TX5,
    SCI_FIFO_TX6, SCI_FIFO_TX7, SCI_FIFO_TX8, SCI_FIFO_TX9, SCI_FIFO_TX10, SCI_FIFO_TX11,
    SCI_FIFO_TX12, SCI_FIFO_TX13, SCI_FIFO_TX14, SCI_FIFO_TX15, SCI_FIFO_TX16
} SCI_TxFIFOLevel;
typedef enum {
    SCI_FIFO_RX0, SCI_FIFO_RX1, SCI_FIFO_RX2, SCI_FIFO_RX3, SCI_FIFO_RX4, SCI_FIFO_RX5,
    SCI_FIFO_RX6, SCI_FIFO_RX7, SCI_FIFO_RX8, SCI_FIFO_RX9, SCI_FIFO_RX10, SCI_FIFO_RX11,
    SCI_FIFO_RX12, SCI_FIFO_RX13, SCI_FIFO_RX14, SCI_FIFO_RX15, SCI_FIFO_RX16
} SCI_RxFIFOLevel;

#define HIL_SCI(name, ...) hil_##name(HIL_SITE(#name), __VA_ARGS__)
/* (8N1 only, the links' framing; a baud rate the SCI's divider makes more than 2 % off the
 * link's garbles every byte: framing errors) */
void hil_SCI_setConfig(HilSite site, uint32_t base, uint32_t lspclkHz, uint32_t baud,
                       uint32_t config);
#define SCI_setConfig(base, lspclk, baud, config) HIL_SCI(SCI_setConfig, base, lspclk, baud, config)
void hil_SCI_setting(HilSite site, uint32_t base, int what);
#define SCI_enableFIFO(base) hil_SCI_setting(HIL_SITE("SCI_enableFIFO"), base, 0)
#define SCI_disableFIFO(base) hil_SCI_setting(HIL_SITE("SCI_disableFIFO"), base, 1)
#define SCI_enableModule(base) hil_SCI_setting(HIL_SITE("SCI_enableModule"), base, 2)
#define SCI_disableModule(base) hil_SCI_setting(HIL_SITE("SCI_disableModule"), base, 3)
#define SCI_resetChannels(base) hil_SCI_setting(HIL_SITE("SCI_resetChannels"), base, 4)
#define SCI_resetRxFIFO(base) hil_SCI_setting(HIL_SITE("SCI_resetRxFIFO"), base, 5)
#define SCI_resetTxFIFO(base) hil_SCI_setting(HIL_SITE("SCI_resetTxFIFO"), base, 6)
#define SCI_performSoftwareReset(base) \
    hil_SCI_setting(HIL_SITE("SCI_performSoftwareReset"), base, 7)
#define SCI_clearOverflowStatus(base) hil_SCI_setting(HIL_SITE("SCI_clearOverflowStatus"), base, 8)
#define SCI_enableLoopback(base) hil_SCI_setting(HIL_SITE("SCI_enableLoopback"), base, 9)
#define SCI_disableLoopback(base) hil_SCI_setting(HIL_SITE("SCI_disableLoopback"), base, 10)

/* interrupts: flags are SCI_INT_* */
void hil_SCI_clearInterruptStatus(HilSite site, uint32_t base, uint32_t flags);
#define SCI_clearInterruptStatus(base, flags) HIL_SCI(SCI_clearInterruptStatus, base, flags)
void hil_SCI_interrupts(HilSite site, uint32_t base, uint32_t flags, int on);
#define SCI_enableInterrupt(base, flags) \
    hil_SCI_interrupts(HIL_SITE("SCI_enableInterrupt"), base, flags, 1)
#define SCI_disableInterrupt(base, flags) \
    hil_SCI_interrupts(HIL_SITE("SCI_disableInterrupt"), base, flags, 0)
uint32_t hil_SCI_getInterruptStatus(HilSite site, uint32_t base);
#define SCI_getInterruptStatus(base) HIL_SCI(SCI_getInterruptStatus, base)

/* The arrays are driverlib's uint16_t, a byte a word. C28x sources that pass a char string
 * cast to uint16_t * (TI's SCI examples: a C28x char is 16 bits) build with
 * -DHIL_SCI_BYTE_ARRAYS, and the arrays are then taken as the host's 8-bit chars. */
#ifdef HIL_SCI_BYTE_ARRAYS
#define HIL_SCI_ARRAY_WORD 1
#else
#define HIL_SCI_ARRAY_WORD 2
#endif
void hil_SCI_write(HilSite site, uint32_t base, const void *data, int word, uint16_t n,
                   int block);
#define SCI_writeCharBlockingFIFO(base, c) \
    hil_SCI_write(HIL_SITE("SCI_writeCharBlockingFIFO"), base, &(uint16_t){(c)}, 2, 1, 1)
#define SCI_writeCharBlockingNonFIFO(base, c) \
    hil_SCI_write(HIL_SITE("SCI_writeCharBlockingNonFIFO"), base, &(uint16_t){(c)}, 2, 1, 1)
#define SCI_writeCharNonBlocking(base, c) \
    hil_SCI_write(HIL_SITE("SCI_writeCharNonBlocking"), base, &(uint16_t){(c)}, 2, 1, 0)
#define SCI_writeCharArray(base, array, length) \
    hil_SCI_write(HIL_SITE("SCI_writeCharArray"), base, array, HIL_SCI_ARRAY_WORD, length, 1)
uint16_t hil_SCI_read(HilSite site, uint32_t base, int block);
#define SCI_readCharBlockingFIFO(base) hil_SCI_read(HIL_SITE("SCI_readCharBlockingFIFO"), base, 1)
#define SCI_readCharBlockingNonFIFO(base) \
    hil_SCI_read(HIL_SITE("SCI_readCharBlockingNonFIFO"), base, 1)
#define SCI_readCharNonBlocking(base) hil_SCI_read(HIL_SITE("SCI_readCharNonBlocking"), base, 0)
void hil_SCI_readCharArray(HilSite site, uint32_t base, void *array, int word, uint16_t length);
#define SCI_readCharArray(base, array, length) \
    HIL_SCI(SCI_readCharArray, base, array, HIL_SCI_ARRAY_WORD, length)

/* levels and status */
int hil_SCI_query(HilSite site, uint32_t base, int what);
#define SCI_getTxFIFOStatus(base) \
    ((SCI_TxFIFOLevel)hil_SCI_query(HIL_SITE("SCI_getTxFIFOStatus"), base, 0))
#define SCI_getRxFIFOStatus(base) \
    ((SCI_RxFIFOLevel)hil_SCI_query(HIL_SITE("SCI_getRxFIFOStatus"), base, 1))
#define SCI_getRxStatus(base) ((uint16_t)hil_SCI_query(HIL_SITE("SCI_getRxStatus"), base, 2))
#define SCI_getOverflowStatus(base) \
    ((bool)hil_SCI_query(HIL_SITE("SCI_getOverflowStatus"), base, 3))
#define SCI_isTransmitterBusy(base) \
    ((bool)hil_SCI_query(HIL_SITE("SCI_isTransmitterBusy"), base, 4))
#define SCI_isDataAvailableNonFIFO(base) \
    ((bool)hil_SCI_query(HIL_SITE("SCI_isDataAvailableNonFIFO"), base, 5))
#define SCI_isSpaceAvailableNonFIFO(base) \
    ((bool)hil_SCI_query(HIL_SITE("SCI_isSpaceAvailableNonFIFO"), base, 6))

void hil_SCI_setFIFOInterruptLevel(HilSite site, uint32_t base, SCI_TxFIFOLevel txLevel,
                                   SCI_RxFIFOLevel rxLevel);
#define SCI_setFIFOInterruptLevel(base, tx, rx) HIL_SCI(SCI_setFIFOInterruptLevel, base, tx, rx)
void hil_SCI_getFIFOInterruptLevel(HilSite site, uint32_t base, SCI_TxFIFOLevel *txLevel,
                                   SCI_RxFIFOLevel *rxLevel);
#define SCI_getFIFOInterruptLevel(base, tx, rx) HIL_SCI(SCI_getFIFOInterruptLevel, base, tx, rx)

/* autobaud: main() waits (in bus time) for an 'A' or 'a' on the SCI's link; the bytes before
 * it are not received; then the SCI runs at the link's rate and has that byte in its FIFO */
void hil_SCI_lockAutobaud(HilSite site, uint32_t base);
#define SCI_lockAutobaud(base) HIL_SCI(SCI_lockAutobaud, base)
HIL_NOT_EMULATED(SCI_setParityMode);

#endif
