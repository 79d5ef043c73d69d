/* A C board's link to the kernel: the participant protocol of bench/bus/protocol.py (its
 * layouts are the specification), on its channel of its host's one connection (board_entry.h:
 * the host bundles the packets of all its boards). The board greets as a timed participant,
 * opens its lines, and then lives in the loop of timed participants: it yields with the frames
 * of its step and its next event, and takes the kernel's wake. */
#include <stdlib.h>
#include <string.h>

#include "background.h"
#include "board_entry.h"
#include "options.h"
#include "runtime.h"

enum {
    HELLO = 'H', WELCOME = 'W', OPEN = 'O', OPENED = 'P', FILTER = 'F', YIELD = 'Y',
    DELIVER = 'D', OPEN_SIGNAL = 'V', SIGNAL_OPENED = 'v', ADVANCE = 'A', ENDED = 'X', ERROR_PACKET = 'E', OPT_WAKE_ON_RX = 0x02,
    OPT_WAKE_ON_TX = 0x04, FILTER_ACCEPT_ALL = 0x01, FILTER_SET_WAKE_ON_TX = 0x02,
    FILTER_WAKE_ON_TX = 0x04, FILTER_WAKE_LISTED = 0x40,
    RECORD = 24, VERSION = 1, TIMED = 0x01, HELLO_LOOKAHEAD = 0x02, HORIZON_LINE = 0xFFFE,
};

static uint8_t outbox[OUTBOX_MAX];
static size_t outbox_len;
static const HilHost *host;
static int channel;
static const uint8_t *packet; /* the last packet taken (the host's, until the next) */

static void send_packet(const uint8_t *data, size_t n) { host->send(channel, data, n); }

/* the kernel's next packet for the board (0 bytes: none yet, and ``block`` is 0) */
static size_t receive(int block)
{
    size_t n;
    packet = host->next(channel, &n, block);
    if (!packet) return 0;
    if (n == 0) hil_stop("the kernel at %s dropped the board", host->socket);
    return n;
}

static size_t reply(int kind, const char *what)
{
    for (;;) {
        size_t n = receive(1);
        if (packet[0] == kind) return n;
        if (packet[0] == ERROR_PACKET)
            hil_stop("%s: %.*s", what, (int)(n - 1), (const char *)packet + 1);
        if (packet[0] == ENDED) hil_stop("the run ended before the board's %s", what);
    }
}

void hil_link_connect(const HilHost *the_host, int the_channel)
{
    host = the_host;
    channel = the_channel;
    /* (with --lock-step it takes no horizon: each of its events a wake of its own) */
    uint8_t hello[1 + 3 + 200] = {HELLO, VERSION, 0,
                                  hil_options.lock_step ? TIMED : TIMED | HELLO_LOOKAHEAD};
    size_t name = strlen(hil_rt.name);
    if (name > 200) hil_stop("a board name of %zu characters (at most 200)", name);
    memcpy(hello + 4, hil_rt.name, name);
    send_packet(hello, 4 + name);
    size_t n = reply(WELCOME, "greeting");
    if (n < 1 + 17) hil_stop("a short WELCOME from the kernel");
    hil_rt.realtime = packet[1];
    memcpy(&HIL_B->now, packet + 2, 8);
}

/* Open a named line or signal: [kind, option, name], and the kernel's answer (at least
 * ``least`` bytes after its kind); the index it gives */
static uint16_t open_named(uint8_t kind, uint8_t option, const char *name, int answer,
                           const char *what, size_t least)
{
    uint8_t open[2 + 256] = {kind, option};
    size_t length = strlen(name);
    if (length > 256) hil_stop("a %s name of %zu characters (at most 256)", what, length);
    memcpy(open + 2, name, length);
    send_packet(open, 2 + length);
    size_t n = reply(answer, what);
    if (n < 1 + least) hil_stop("a short answer from the kernel to the %s %s", what, name);
    uint16_t index;
    memcpy(&index, packet + 1, 2);
    return index;
}

int hil_link_open(const char *line, uint32_t *bitrate)
{
    /* (its interrupts need both options; FILTER narrows the second) */
    uint16_t index = open_named(OPEN, OPT_WAKE_ON_RX | OPT_WAKE_ON_TX, line, OPENED, "line", 8);
    memcpy(bitrate, packet + 3, 4);
    return index;
}

void hil_link_filters(int line, const uint32_t (*entries)[3], int n, int accept_all,
                      int wake_on_tx, int port_flags)
{
    enum { MAX_ENTRIES = 2 * N_MODULES * N_OBJECTS }; /* (two modules may share a line) */
    uint8_t out[4 + MAX_ENTRIES * 9] = {FILTER};
    uint16_t index = (uint16_t)line;
    memcpy(out + 1, &index, 2);
    /* (only the entries marked FILTER_WAKE wake the board: model_can.c marks those whose
     * objects interrupt, and all while main() may poll) */
    out[3] = (uint8_t)((accept_all ? FILTER_ACCEPT_ALL : 0) | FILTER_SET_WAKE_ON_TX |
                       FILTER_WAKE_LISTED |
                       (wake_on_tx ? FILTER_WAKE_ON_TX : 0) | port_flags);
    size_t at = 4;
    for (int i = 0; i < n && i < MAX_ENTRIES; i++, at += 9) {
        memcpy(out + at, &entries[i][0], 4);
        memcpy(out + at + 4, &entries[i][1], 4);
        out[at + 8] = (uint8_t)entries[i][2];
    }
    send_packet(out, at);
}

void hil_out_record(int line, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                    const uint8_t *data)
{
    if (outbox_len + RECORD > OUTBOX_MAX)
        hil_stop("more than %d frames and requests in one step", OUTBOX_MAX / RECORD);
    uint8_t *r = outbox + outbox_len;
    uint16_t index = (uint16_t)line;
    memcpy(r, &index, 2);
    memcpy(r + 2, &t, 8);
    memcpy(r + 10, &id, 4);
    r[14] = flags;
    r[15] = dlc;
    memcpy(r + 16, data, 8);
    outbox_len += RECORD;
}

int hil_link_has_output(void) { return outbox_len > 0; }

void hil_link_yield(int64_t next_wake)
{
    HIL_B->background_live = hil_background_live();
    hil_can_flush_filters(HIL_B);
    static uint8_t out[1 + 8 + OUTBOX_MAX];
    out[0] = YIELD;
    memcpy(out + 1, &next_wake, 8);
    memcpy(out + 9, outbox, outbox_len);
    send_packet(out, 9 + outbox_len);
    outbox_len = 0;
}

uint16_t hil_link_open_signal(const char *name, int mode)
{
    return open_named(OPEN_SIGNAL, (uint8_t)mode, name, SIGNAL_OPENED, "signal", 2);
}

static void dispatch(const uint8_t *body, size_t n)
{
    if (n % RECORD) hil_stop("a packet of %zu record bytes from the kernel", n);
    for (size_t at = 0; at < n; at += RECORD) {
        const uint8_t *r = body + at;
        uint16_t line;
        int64_t t;
        uint32_t id;
        memcpy(&line, r, 2);
        memcpy(&t, r + 2, 8);
        memcpy(&id, r + 10, 4);
        if (line == SIGNAL_LINE) {
            hil_signal_update((uint16_t)id, r + 16);
            continue;
        }
        if (line == HORIZON_LINE) {
            hil_rt.horizon = t;
            continue;
        }
        int sci = hil_sci_of_line(HIL_B, line);
        if (sci >= 0) { /* a byte received (its own confirmed: the model's timing knew) */
            if (!(r[14] & FLAG_OWN))
                for (int i = 0; i < r[15] && i < 8; i++) hil_sci_byte(HIL_B, sci, r[16 + i]);
            continue;
        }
        hil_can_record(HIL_B, line, t, id, r[14], r[15], r + 16);
    }
}

int hil_link_take(void)
{
    for (;;) {
        size_t n = receive(0);
        if (!n) return 0;
        if (packet[0] == DELIVER) {
            dispatch(packet + 1, n - 1);
        } else if (packet[0] == ADVANCE && n >= 9) {
            memcpy(&HIL_B->now, packet + 1, 8);
            hil_rt.horizon = HIL_B->now; /* (none unless the wake brings one) */
            dispatch(packet + 9, n - 9);
            return 1;
        } else if (packet[0] == ENDED && n >= 9) {
            memcpy(&HIL_B->now, packet + 1, 8); /* (its reason is the kernel's to say) */
            return -1;
        } else {
            hil_stop("an unexpected packet 0x%02X from the kernel while waiting", packet[0]);
        }
    }
}
