/* driverlib's SCI calls (hil/sci.h) on the board model's SCIs (model_sci.c). A blocking call
 * waits in bus time from main(): a write until its transmit FIFO has room (a byte's stop bit
 * ended), a read until a byte came (the board wakes as bytes arrive). In an ISR bus time
 * stands still, so a wait that would be needed there stops the board instead. The interrupt
 * flags, their levels and the loopback are the model's (model_sci_int.c). */
#include <stdlib.h>

#include "hil/sci.h"
#include "runtime.h"

static struct {
    int configured, enabled, fifo;
    uint64_t overflow_cleared; /* the overruns at the last SCI_clearOverflowStatus */
} state[N_SCI];

static int module_of(uint32_t base, const HilSite *site)
{
    int k = base == SCIA_BASE ? 0 : base == SCIB_BASE ? 1 : base == SCIC_BASE ? 2
          : base == SCID_BASE ? 3 : -1;
    if (k < 0)
        hil_site_stop(site, "base 0x%08X is not an SCI module (SCIA_BASE .. SCID_BASE)",
                      (unsigned)base);
    return k;
}

/* a module its firmware uses for data: wired, set up and enabled */
static SciModule *ready(uint32_t base, const HilSite *site)
{
    int k = module_of(base, site);
    if (!HIL_B->sci[k].attached && !HIL_B->sci[k].loopback)
        hil_site_stop(site, "SCI-%c is on no serial link: wire it (sci = { %c = \"LINK\" } in "
                      "the system file), or loop it back (SCI_enableLoopback)", 'A' + k, 'A' + k);
    if (!state[k].configured) hil_site_stop(site, "SCI-%c before SCI_setConfig", 'A' + k);
    if (!state[k].enabled) hil_site_stop(site, "SCI-%c before SCI_enableModule", 'A' + k);
    return &HIL_B->sci[k];
}

void hil_SCI_setConfig(HilSite site, uint32_t base, uint32_t lspclkHz, uint32_t baud,
                       uint32_t config)
{
    HIL_API;
    int k = module_of(base, &site);
    if ((config & SCI_CONFIG_WLEN_MASK) != SCI_CONFIG_WLEN_8 ||
        (config & SCI_CONFIG_STOP_MASK) != SCI_CONFIG_STOP_ONE ||
        (config & SCI_CONFIG_PAR_MASK) != SCI_CONFIG_PAR_NONE)
        hil_site_stop(&site, "SCI-%c as config 0x%04X: the bench's serial links carry 8N1 "
                      "(SCI_CONFIG_WLEN_8 | SCI_CONFIG_STOP_ONE | SCI_CONFIG_PAR_NONE)",
                      'A' + k, (unsigned)config);
    if (baud == 0 || lspclkHz / (baud * 8U) < 1U)
        hil_site_stop(&site, "%lu baud with LSPCLK at %lu Hz (its divider needs LSPCLK / "
                      "(8 x baud) of at least 1)", (unsigned long)baud, (unsigned long)lspclkHz);
    /* the chip's divider: BRR = LSPCLK / (8 x baud) - 1, and the rate it makes */
    uint32_t brr = lspclkHz / (baud * 8U) - 1U;
    int64_t actual = (int64_t)lspclkHz / (8 * ((int64_t)brr + 1));
    SciModule *s = &HIL_B->sci[k];
    int near = s->attached && llabs(actual - s->link_baud) * 50 <= s->link_baud;
    hil_sci_config(HIL_B, k, near ? s->link_baud : actual); /* (unwired: its loopback's rate) */
    state[k].configured = 1;
}

void hil_SCI_setting(HilSite site, uint32_t base, int what)
{
    HIL_API;
    int k = module_of(base, &site);
    SciModule *s = &HIL_B->sci[k];
    switch (what) {
    case 0: state[k].fifo = 1; break;                 /* SCI_enableFIFO */
    case 1: state[k].fifo = 0; break;                 /* SCI_disableFIFO */
    case 2: state[k].enabled = state[k].configured; break; /* SCI_enableModule */
    case 3: state[k].enabled = 0; break;              /* SCI_disableModule */
    case 5:                                           /* SCI_resetRxFIFO */
    case 4:                                           /* SCI_resetChannels */
        hil_sci_reset_rx(HIL_B, k);
        break;
    case 6: break; /* SCI_resetTxFIFO (bytes written have left for the link) */
    case 7:        /* SCI_performSoftwareReset: the receive errors are cleared */
        hil_sci_clear(HIL_B, k, SCI_INT_RXERR); /* (the errors so far go) */
        break;
    case 8: state[k].overflow_cleared = s->overruns; break; /* SCI_clearOverflowStatus */
    case 9: hil_sci_loopback(HIL_B, k, 1); break;       /* SCI_enableLoopback */
    case 10: hil_sci_loopback(HIL_B, k, 0); break;      /* SCI_disableLoopback */
    }
    if (what == 2 && !state[k].configured)
        hil_site_stop(&site, "SCI-%c before SCI_setConfig", 'A' + k);
    hil_sci_set_depth(HIL_B, k, state[k].fifo ? SCI_FIFO : 1);
}

/* TXFF and RXFF are cleared; the others as driverlib clears them, by a software reset */
void hil_SCI_clearInterruptStatus(HilSite site, uint32_t base, uint32_t flags)
{
    HIL_API;
    int k = module_of(base, &site);
    hil_sci_clear(HIL_B, k, (int)(flags & (SCI_INT_TXFF | SCI_INT_RXFF)));
    if (flags & (SCI_INT_RXERR | SCI_INT_RXRDY_BRKDT | SCI_INT_FE | SCI_INT_OE | SCI_INT_PE))
        hil_sci_clear(HIL_B, k, SCI_INT_RXERR); /* (the errors so far go) */
}

void hil_SCI_interrupts(HilSite site, uint32_t base, uint32_t flags, int on)
{
    HIL_API;
    int k = module_of(base, &site);
    int enable = HIL_B->sci[k].int_enable;
    hil_sci_interrupts(HIL_B, k, on ? enable | (int)flags : enable & ~(int)flags);
}

uint32_t hil_SCI_getInterruptStatus(HilSite site, uint32_t base)
{
    HIL_API;
    int k = module_of(base, &site);
    SciModule *s = &HIL_B->sci[k];
    int flags = hil_sci_status(HIL_B, k);
    if (s->framing_errors > s->framing_seen) flags |= SCI_INT_FE;
    if (s->overruns > s->overruns_seen) flags |= SCI_INT_OE;
    return (uint32_t)flags;
}

void hil_SCI_setFIFOInterruptLevel(HilSite site, uint32_t base, SCI_TxFIFOLevel txLevel,
                                   SCI_RxFIFOLevel rxLevel)
{
    HIL_API;
    int k = module_of(base, &site);
    if ((unsigned)txLevel > SCI_FIFO_TX16 || (unsigned)rxLevel > SCI_FIFO_RX16)
        hil_site_stop(&site, "FIFO interrupt levels %d / %d: SCI_FIFO_TX0..16, SCI_FIFO_RX0..16",
                      (int)txLevel, (int)rxLevel);
    hil_sci_int_levels(HIL_B, k, (int)txLevel, (int)rxLevel);
}

void hil_SCI_getFIFOInterruptLevel(HilSite site, uint32_t base, SCI_TxFIFOLevel *txLevel,
                                   SCI_RxFIFOLevel *rxLevel)
{
    HIL_API;
    SciModule *s = &HIL_B->sci[module_of(base, &site)];
    *txLevel = (SCI_TxFIFOLevel)s->tx_int_level;
    *rxLevel = (SCI_RxFIFOLevel)s->rx_int_level;
}

void hil_SCI_write(HilSite site, uint32_t base, const void *data, int word, uint16_t n,
                   int block)
{
    HIL_API;
    SciModule *s = ready(base, &site);
    int k = (int)(s - HIL_B->sci);
    for (uint16_t i = 0; i < n; i++) {
        uint8_t byte = word == 1 ? ((const uint8_t *)data)[i]
                                 : (uint8_t)((const uint16_t *)data)[i]; /* (a byte a word) */
        while (block && hil_sci_tx_level(HIL_B, k) >= s->depth) {
            int64_t room = hil_sci_room_at(HIL_B, k);
            if (hil_on_runtime_thread() || room < 0)
                hil_site_stop(&site, "SCI-%c's transmit FIFO is full in an ISR: bus time stands "
                              "still there (its bytes leave at its end); write at most %d "
                              "bytes an ISR, or from main()", 'A' + k, s->depth);
            hil_background_wait(room);
        }
        hil_sci_write(HIL_B, k, &byte, 1);
    }
}

uint16_t hil_SCI_read(HilSite site, uint32_t base, int block)
{
    HIL_API;
    SciModule *s = ready(base, &site);
    int k = (int)(s - HIL_B->sci);
    while (block && s->rx_n == 0) {
        if (hil_on_runtime_thread())
            hil_site_stop(&site, "SCI-%c's receive FIFO is empty in an ISR: bus time stands "
                          "still there, no byte can come; read what SCI_getRxFIFOStatus says "
                          "is there", 'A' + k);
        hil_background_poll();
    }
    uint8_t byte = 0;
    hil_sci_read(HIL_B, k, &byte, 1);
    return byte;
}

void hil_SCI_lockAutobaud(HilSite site, uint32_t base)
{
    HIL_API;
    SciModule *s = ready(base, &site);
    int k = (int)(s - HIL_B->sci);
    if (!s->attached || s->loopback)
        hil_site_stop(&site, "SCI-%c: autobaud needs a wired link (sci = { %c = \"LINK\" }), "
                      "not the loopback: the 'A' comes from the other end", 'A' + k, 'A' + k);
    if (hil_on_runtime_thread())
        hil_site_stop(&site, "SCI-%c: autobaud in an ISR: bus time stands still there, no "
                      "byte can come; lock it from main()", 'A' + k);
    s->autobaud = 1;
    while (s->autobaud) hil_background_poll();
}

void hil_SCI_readCharArray(HilSite site, uint32_t base, void *array, int word, uint16_t length)
{
    for (uint16_t i = 0; i < length; i++) {
        uint16_t byte = hil_SCI_read(site, base, 1);
        if (word == 1) ((uint8_t *)array)[i] = (uint8_t)byte;
        else ((uint16_t *)array)[i] = byte;
    }
}

int hil_SCI_query(HilSite site, uint32_t base, int what)
{
    HIL_API;
    SciModule *s = ready(base, &site);
    int k = (int)(s - HIL_B->sci);
    hil_sci_update(HIL_B, k); /* (what ended by now: an interrupt it raises runs first) */
    int level = hil_sci_tx_level(HIL_B, k);
    switch (what) {
    case 0: return level;                                   /* SCI_getTxFIFOStatus */
    case 1: return s->rx_n;                                 /* SCI_getRxFIFOStatus */
    case 2: {                                               /* SCI_getRxStatus */
        int framing = s->framing_errors > s->framing_seen;
        int overrun = s->overruns > s->overruns_seen;
        return (s->rx_n ? SCI_RXSTATUS_READY : 0) | (framing ? SCI_RXSTATUS_FRAMING : 0) |
               (overrun ? SCI_RXSTATUS_OVERRUN : 0) |
               (framing || overrun ? SCI_RXSTATUS_ERROR : 0);
    }
    case 3: return s->overruns > state[k].overflow_cleared; /* SCI_getOverflowStatus */
    case 4: return level > 0;                               /* SCI_isTransmitterBusy */
    case 5: return s->rx_n > 0;                             /* SCI_isDataAvailableNonFIFO */
    default: return level < s->depth;                       /* SCI_isSpaceAvailableNonFIFO */
    }
}
