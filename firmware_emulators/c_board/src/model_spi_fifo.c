/* The SPI's FIFOs and interrupts, as the C2000 parts have them (the F2837xD / F2833x SPI
 * chapters), in the board model:
 *
 * - with the FIFOs on (SPI_enableFIFO), a word written goes into the 16-word transmit FIFO
 *   and the CPU goes on; the shifter takes the words one after the other, each for its width
 *   at the master's bit rate, and the word clocked in meanwhile lands in the 16-word receive
 *   FIFO at its end (a word that finds it full is lost: RXFFOVF). A word written in an ISR
 *   starts no earlier than the ISR's end, as an SCI byte does (bus time stands still in an
 *   ISR); from main(), at once. A write to a full transmit FIFO is lost, as on the chip;
 * - TXFF is set while the transmit FIFO holds no more words than its level (TXFFIL), RXFF
 *   while the receive FIFO holds at least its level (RXFFIL, 0x1F at reset: never), both
 *   latched until cleared and set again at once if the level still holds; RXFFOVF stays set
 *   until cleared. TXFF reaches the PIE on the module's TX line, RXFF and RXFFOVF on its RX
 *   line (INT_SPIA_RX/TX .. INT_SPIC_RX/TX), when the line rises;
 * - without the FIFOs the same holds with one-word buffers (SPITXBUF, SPIRXBUF): a word
 *   written non-blocking goes out while the CPU goes on, one that finds SPIRXBUF unread
 *   overwrites it (OVERRUN, latched: the older word is lost); INT_FLAG
 *   (SPI_INT_RX_DATA_TX_EMPTY) is set while SPIRXBUF holds a word not yet read. Both reach the PIE on the module's RX line (SPIINT is SPIRXINT
 *   without the FIFOs), SPIINTENA and OVERRUNINTENA their enables. Clearing INT_FLAG is
 *   driverlib's software reset: the unread word and OVERRUN go with it. The blocking
 *   non-FIFO write is the polled word of model_spi.c, unless SPIINTENA is set: then the word
 *   goes out as a non-blocking one, and its end raises the interrupt;
 * - the loopback (SPI_enableLoopback) receives each word sent; otherwise the device on the
 *   module's chip select answers (an encoder's frame, zeros from nothing), at the word's end.
 *
 * The words in the FIFOs are received when the firmware asks about them (every call drains
 * what has ended by then) and, with an interrupt enabled, at the end of the word that matters
 * (an EV_SPI), so that an ISR starts at the word end that set its flag. */
#include "model.h"

static const uint32_t RX_VECTOR[N_SPI] = {0x0601, 0x0603, 0x0609};
static const uint32_t TX_VECTOR[N_SPI] = {0x0602, 0x0604, 0x060A};

#define LATCHED (SPI_RXFF | SPI_RXFF_OVERFLOW | SPI_TXFF | SPI_RX_OVERRUN)
#define RX_FLAGS (SPI_RXFF | SPI_RXFF_OVERFLOW | SPI_RX_OVERRUN | SPI_RX_DATA_TX_EMPTY)

/* now, for the model: in an ISR its start (bus time stands still there) */
static int64_t now_of(const Board *b) { return b->in_isr ? b->isr_start : b->now; }

void hil_spi_init(Board *b)
{
    for (int k = 0; k < N_SPI; k++) b->spi[k].rx_int_level = 0x1F; /* (RXFFIL at reset) */
}

/* the transmit FIFO's and the receive FIFO's depth: 16, or without the FIFOs the one-word
 * buffers (SPITXBUF, SPIRXBUF) */
static int depth(const SpiModule *s) { return s->fifo ? SPI_FIFO : 1; }

static int64_t word_ns(const SpiModule *s)
{
    int64_t rate = s->bit_rate ? s->bit_rate : 1000000;
    return ((int64_t)(s->width ? s->width : 8) * NS_PER_S + rate - 1) / rate;
}

/* the words that ended by now land in the receive FIFO, in order */
static void drain(Board *b, int k)
{
    SpiModule *s = &b->spi[k];
    int done = 0;
    while (done < s->n_way && s->start[done] >= 0 && s->end[done] <= now_of(b)) {
        uint16_t word = s->loopback ? s->out[done] : hil_spi_clock(b, k, 0, s->width);
        if (s->rx_n < depth(s)) s->rx[(s->rx_head + s->rx_n++) % SPI_FIFO] = word;
        else if (s->fifo) s->flags |= SPI_RXFF_OVERFLOW; /* (the new word is lost) */
        else { /* (SPIRXBUF is overwritten: the word not read is lost) */
            s->rx[s->rx_head] = word;
            s->flags |= SPI_RX_OVERRUN;
        }
        done++;
    }
    if (!done) return;
    s->n_way -= done;
    for (int i = 0; i < s->n_way; i++) {
        s->start[i] = s->start[i + done];
        s->end[i] = s->end[i + done];
        s->out[i] = s->out[i + done];
    }
}

int hil_spi_tx_level(Board *b, int k)
{
    SpiModule *s = &b->spi[k];
    drain(b, k);
    int waiting = 0; /* written, and not yet in the shifter */
    for (int i = 0; i < s->n_way; i++)
        if (s->start[i] < 0 || s->start[i] > now_of(b)) waiting++;
    return waiting;
}

int hil_spi_rx_level(Board *b, int k)
{
    drain(b, k);
    return b->spi[k].rx_n;
}

static int conditions(Board *b, int k)
{
    SpiModule *s = &b->spi[k];
    int now = 0;
    if (!s->fifo) return hil_spi_rx_level(b, k) ? SPI_RX_DATA_TX_EMPTY : 0;
    if (hil_spi_tx_level(b, k) <= s->tx_int_level) now |= SPI_TXFF;
    if (s->rx_n >= s->rx_int_level) now |= SPI_RXFF;
    return now;
}

static int lines_of(const SpiModule *s)
{
    int enabled = s->flags & s->int_enable;
    return (enabled & SPI_TXFF ? LINE_TX : 0) | (enabled & RX_FLAGS ? LINE_RX : 0);
}

/* the next word end that can change a flag an interrupt is enabled for */
static int64_t next_end(const SpiModule *s)
{
    for (int i = 0; i < s->n_way; i++)
        if (s->start[i] >= 0) return s->end[i];
    return NO_WAKE;
}

static void update(Board *b, int k)
{
    SpiModule *s = &b->spi[k];
    drain(b, k);
    s->flags = (s->flags & LATCHED) | conditions(b, k);
    hil_lines_set(b, &s->ints, lines_of(s), TX_VECTOR[k], RX_VECTOR[k]);
    if (s->int_enable) hil_lines_wake(b, &s->ints, EV_SPI, k, next_end(s));
}

static void schedule_word(SpiModule *s, int i, int64_t earliest)
{
    s->start[i] = s->shift_free > earliest ? s->shift_free : earliest;
    s->end[i] = s->start[i] + word_ns(s);
    s->shift_free = s->end[i];
}

int hil_spi_push(Board *b, int k, uint16_t word)
{
    SpiModule *s = &b->spi[k];
    if (hil_spi_tx_level(b, k) >= depth(s)) return 0;
    int i = s->n_way++;
    s->out[i] = word;
    if (b->in_isr) s->start[i] = -1; /* (it starts at the ISR's end) */
    else schedule_word(s, i, now_of(b));
    update(b, k);
    return 1;
}

int hil_spi_pop(Board *b, int k, uint16_t *word)
{
    SpiModule *s = &b->spi[k];
    drain(b, k);
    if (!s->rx_n) return 0;
    *word = s->rx[s->rx_head];
    s->rx_head = (s->rx_head + 1) % SPI_FIFO;
    s->rx_n--;
    update(b, k);
    return 1;
}

int64_t hil_spi_tx_room_at(Board *b, int k)
{
    SpiModule *s = &b->spi[k];
    if (hil_spi_tx_level(b, k) < depth(s)) return now_of(b);
    for (int i = 0; i < s->n_way; i++) /* the first word still waiting enters the shifter */
        if (s->start[i] > now_of(b)) return s->start[i];
    return NO_WAKE; /* (written in this ISR: its words start at its end) */
}

int64_t hil_spi_rx_word_at(Board *b, int k)
{
    SpiModule *s = &b->spi[k];
    drain(b, k);
    if (s->rx_n) return now_of(b);
    if (s->n_way && s->start[0] >= 0 && s->rx_n < depth(s)) return s->end[0];
    return NO_WAKE;
}

void hil_spi_isr_ended(Board *b, int64_t end)
{
    for (int k = 0; k < N_SPI; k++) {
        SpiModule *s = &b->spi[k];
        int released = 0;
        for (int i = 0; i < s->n_way; i++)
            if (s->start[i] < 0) {
                schedule_word(s, i, end);
                released = 1;
            }
        if (released && s->int_enable) hil_lines_wake(b, &s->ints, EV_SPI, k, next_end(s));
    }
}

void hil_spi_event(Board *b, int k, uint32_t gen)
{
    if (hil_lines_woken(&b->spi[k].ints, gen)) update(b, k);
}

void hil_spi_fifo(Board *b, int k, int on)
{
    b->spi[k].fifo = on;
    update(b, k);
}

void hil_spi_fifo_reset(Board *b, int k, int tx, int rx)
{
    SpiModule *s = &b->spi[k];
    drain(b, k);
    if (tx) { /* (the word in the shifter finishes; those waiting are gone) */
        int keep = 0;
        while (keep < s->n_way && s->start[keep] >= 0 && s->start[keep] <= now_of(b)) keep++;
        s->n_way = keep;
        s->shift_free = keep ? s->end[keep - 1] : now_of(b);
    }
    if (rx) {
        s->rx_n = s->rx_head = 0;
        s->flags &= ~SPI_RXFF_OVERFLOW;
    }
    update(b, k);
}

void hil_spi_loopback(Board *b, int k, int on) { b->spi[k].loopback = on; }

void hil_spi_interrupts(Board *b, int k, int enable)
{
    b->spi[k].int_enable = enable & (RX_FLAGS | SPI_TXFF);
    update(b, k);
}

void hil_spi_int_levels(Board *b, int k, int tx, int rx)
{
    b->spi[k].tx_int_level = tx;
    b->spi[k].rx_int_level = rx;
    update(b, k);
}

void hil_spi_clear(Board *b, int k, int flags)
{
    SpiModule *s = &b->spi[k];
    drain(b, k);
    if (flags & SPI_RX_DATA_TX_EMPTY && !s->fifo) { /* (the software reset driverlib does) */
        if (s->rx_n) s->received = s->rx[s->rx_head];
        s->rx_n = s->rx_head = 0;
        flags |= SPI_RX_OVERRUN;
    }
    s->flags &= ~(flags & LATCHED);
    s->ints.lines = lines_of(s); /* (the line falls: a flag its level sets again raises it) */
    update(b, k);
}

int hil_spi_status(Board *b, int k)
{
    update(b, k);
    return b->spi[k].flags;
}
