/* The SCI of the board model: a UART (8N1) with the 16-level transmit and receive FIFOs of the
 * C2000 parts, on one of the kernel's serial links (bench/bus/server/serial_links.py), for C
 * firmware's driverlib calls (api_sci.c) and the Python HAL's Sci (hal/sci.py) alike.
 *
 * Writes go into the transmit FIFO (16 minus the bytes written and not yet gone fit); they
 * leave at the end of the ISR that wrote them (now, outside an ISR) and then take 10 bit
 * times each on the link, one after the other: a byte is gone from the FIFO when its stop bit
 * ends, the time the kernel confirms it. Received bytes wait in the receive FIFO; a byte that
 * finds it full is lost and counted as an overrun. An SCI set to another baud rate than its
 * link's receives every byte garbled: counted as a framing error and dropped. In loopback
 * (SCI_enableLoopback) its transmitter is wired to its own receiver: a byte goes nowhere
 * else and arrives in its receive FIFO as its stop bit ends, at the SCI's own baud rate.
 * While SCI_lockAutobaud waits, bytes other than 'A' and 'a' are not received; the first of
 * those locks the SCI to the link's rate (whatever SCI_setConfig said) and is received.
 * Its interrupts are model_sci_int.c's. */
#include <string.h>

#include "model.h"

#define BITS_PER_BYTE 10

static void reset(SciModule *s, int k)
{
    memset(s, 0, sizeof *s);
    s->line = -2 - k; /* (its loopback's, until a link is wired) */
    s->depth = SCI_FIFO;
    s->rx_int_level = 0x1F; /* RXFFIL's reset value: above any level the FIFO reaches */
}

void hil_sci_init(Board *b)
{
    for (int k = 0; k < N_SCI; k++) reset(&b->sci[k], k);
}

void hil_sci_attach(Board *b, int k, int line, int64_t link_baud)
{
    SciModule *s = &b->sci[k];
    reset(s, k);
    s->attached = 1;
    s->line = line;
    s->link_baud = s->baud = link_baud;
    /* (the kernel's rounding: serial_links.py) */
    s->byte_ns = (BITS_PER_BYTE * 1000000000LL + link_baud / 2) / link_baud;
}

void hil_sci_config(Board *b, int k, int64_t baud)
{
    SciModule *s = &b->sci[k];
    s->baud = baud;
    if (!s->attached && baud > 0) /* (a loopback's own rate; a wired SCI's bytes take the link's) */
        s->byte_ns = (BITS_PER_BYTE * 1000000000LL + baud / 2) / baud;
}

int hil_sci_of_line(const Board *b, int line)
{
    for (int k = 0; k < N_SCI; k++)
        if ((b->sci[k].attached || b->sci[k].loopback) && b->sci[k].line == line) return k;
    return -1;
}

static void receive(SciModule *s, uint8_t byte)
{
    if (s->rx_n >= SCI_FIFO) {
        s->overruns++;
        return;
    }
    s->rx[(s->rx_head + s->rx_n++) % SCI_FIFO] = byte;
    s->received++;
}

/* the bytes whose stop bit has ended by now are gone (in loopback, into its receive FIFO) */
static void drain(Board *b, SciModule *s)
{
    int gone = 0;
    while (gone < s->n_ends && s->ends[gone] <= b->now) {
        if (s->loopback) receive(s, s->sent[gone]);
        gone++;
    }
    if (gone) {
        memmove(s->ends, s->ends + gone, (size_t)(s->n_ends - gone) * sizeof s->ends[0]);
        memmove(s->sent, s->sent + gone, (size_t)(s->n_ends - gone));
        s->n_ends -= gone;
    }
}

int hil_sci_tx_level(Board *b, int k)
{
    SciModule *s = &b->sci[k];
    drain(b, s);
    return s->n_ends + s->unreleased;
}

int64_t hil_sci_room_at(Board *b, int k)
{
    SciModule *s = &b->sci[k];
    drain(b, s);
    if (s->n_ends + s->unreleased < s->depth) return b->now;
    return s->n_ends ? s->ends[0] : -1; /* -1: all of it waits for the running ISR's end */
}

void hil_sci_released(Board *b, int k, int64_t t, int n, const uint8_t *data, int from_isr)
{
    SciModule *s = &b->sci[k];
    if (from_isr) s->unreleased -= n;
    for (int i = 0; i < n && s->n_ends < SCI_FIFO; i++) {
        int64_t start = t > s->wire_free ? t : s->wire_free;
        s->wire_free = start + s->byte_ns;
        s->sent[s->n_ends] = data[i];
        s->ends[s->n_ends++] = s->wire_free;
    }
    hil_sci_update(b, k);
}

int hil_sci_write(Board *b, int k, const uint8_t *data, int n)
{
    int room = b->sci[k].depth - hil_sci_tx_level(b, k);
    int accepted = n < room ? n : room;
    if (accepted <= 0) return 0;
    if (b->in_isr) b->sci[k].unreleased += accepted;
    for (int at = 0; at < accepted; at += 8) {
        uint8_t chunk[8] = {0};
        int length = accepted - at < 8 ? accepted - at : 8;
        memcpy(chunk, data + at, (size_t)length);
        hil_emit(b, b->sci[k].line, 0, 0, 0, (uint8_t)length, chunk);
    }
    hil_sci_update(b, k);
    return accepted;
}

int hil_sci_read(Board *b, int k, uint8_t *out, int limit)
{
    SciModule *s = &b->sci[k];
    int n = 0;
    while (s->rx_n > 0 && n < limit) {
        out[n++] = s->rx[s->rx_head];
        s->rx_head = (s->rx_head + 1) % SCI_FIFO;
        s->rx_n--;
    }
    if (n) hil_sci_update(b, k);
    return n;
}

void hil_sci_byte(Board *b, int k, uint8_t byte)
{
    SciModule *s = &b->sci[k];
    if (s->loopback) return; /* (its receiver hears its own transmitter only) */
    if (s->autobaud) { /* (the chip measures the 'A' or 'a' and takes the link's rate) */
        if (byte != 'A' && byte != 'a') return;
        s->autobaud = 0;
        s->baud = s->link_baud;
    }
    if (s->baud != s->link_baud) s->framing_errors++;
    else receive(s, byte);
    hil_sci_update(b, k);
}

void hil_sci_set_depth(Board *b, int k, int depth)
{
    b->sci[k].depth = depth;
    hil_sci_update(b, k);
}

void hil_sci_reset_rx(Board *b, int k)
{
    b->sci[k].rx_n = b->sci[k].rx_head = 0;
    hil_sci_update(b, k);
}
