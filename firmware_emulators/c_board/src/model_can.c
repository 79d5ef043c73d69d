/* The board model's CAN modules: 32 message objects each, numbered 1..32 (driverlib's; the
 * Python HAL's mailboxes 0..31 are objects 1..32).
 *
 * A received frame goes to the first matching receive object in the part's search order
 * (DCAN: from 1 up; eCAN: from 32 down); unread data there is overwritten and the loss counted
 * (MsgLst), unless the object is overwrite-protected (then the search goes on, and a frame no
 * object takes is counted as dropped). A transmit request leaves when the ISR that made it
 * ends. A request on an object whose frame is not yet confirmed is refused (the Python HAL's
 * transmit returns False) or held (driverlib's CAN_sendMessage: the newest data leaves once
 * that frame has gone and the request has taken effect, ``busy`` counting such requests).
 * Confirmations match the objects with a frame on its way in request order. The union of the
 * receive objects is the kernel's filter; those with receive interrupts wake the board.
 * Interrupt line 0's INT0ID names the status interrupt (0x8000) first, then the lowest object
 * with its interrupt pending (line 1: the objects CAN_setInterruptMux puts there); CANINT0 and
 * CANINT1 each interrupt the CPU once until cleared. Error
 * records carry the kernel's fault confinement (TEC, REC, state), kept in ``history``. */
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "wire_bits.h" /* the one model of a frame's bits (bench/bus) */

#define CAN_INT_IE0 0x00000002UL
#define CAN_INT_IE1 0x00020000UL
#define CAN_INT_STATUS 0x00000004UL
#define CAN_INT_ERROR 0x00000008UL
#define STATUS_TXOK 0x08U
#define STATUS_RXOK 0x10U
#define STATUS_EPASS 0x20U
#define STATUS_EWARN 0x40U
#define STATUS_BUS_OFF 0x80U
#define STATUS_LEC 0x07U
#define LEC_ACK 3U
#define LEC_BIT1 4U

/* INT_CANA0 / INT_CANB0 and INT_CANA1 / INT_CANB1 */
static const uint32_t LINE_VECTORS[2][N_MODULES] = {{0x0905, 0x0907}, {0x0906, 0x0908}};

void hil_can_attach(Board *b, int m, int line)
{
    CanModule *mod = &b->can[m];
    mod->attached = 1;
    mod->line = line;
    hil_can_reset(b, m);
}

void hil_can_reset(Board *b, int m)
{
    CanModule *mod = &b->can[m];
    memset(mod->obj, 0, sizeof mod->obj);
    mod->n_awaiting = 0;
    mod->int_enable = mod->global_enable = mod->global_flag = 0;
    mod->status_int = 0;
    mod->one_shot = 0;
    mod->filters_dirty = 1;
}

/* what an interrupt line names as its cause: line 0 the status interrupt first, then the
 * lowest object with its interrupt pending that the mux leaves on line 0; line 1 the lowest
 * the mux puts there (the status interrupt is line 0's only) */
uint32_t hil_can_line_id(const CanModule *mod, int line)
{
    if (line == 0 && mod->status_int) return 0x8000U;
    for (int n = 1; n <= N_OBJECTS; n++)
        if (mod->obj[n].intpnd && (int)((mod->mux >> (n - 1)) & 1) == line) return (uint32_t)n;
    return 0;
}

void hil_can_update_line(Board *b, int m)
{
    static const uint32_t ENABLE[2] = {CAN_INT_IE0, CAN_INT_IE1};
    CanModule *mod = &b->can[m];
    for (int line = 0; line < 2; line++) {
        uint32_t flag = 1U << line; /* CAN_GLOBAL_INT_CANINT0 / 1 */
        if (!(mod->int_enable & ENABLE[line]) || !(mod->global_enable & flag) ||
            (mod->global_flag & flag) || !hil_can_line_id(mod, line))
            continue;
        mod->global_flag |= flag;
        Source *s = hil_source(b, LINE_VECTORS[line][m]);
        if (s) hil_raise(b, s);
    }
}

static void set_status(CanModule *mod, uint32_t bits, int error)
{
    mod->es |= bits;
    if (mod->int_enable & (error ? CAN_INT_ERROR : CAN_INT_STATUS)) mod->status_int = 1;
}

static uint32_t full_mask(int ext) { return ext ? 0x1FFFFFFFu : 0x7FFu; }

/* A confirmation must wake the board while something waits for it: a transmit interrupt, a
 * request held behind a frame on its way, a background loop that may poll the requests. */
static int needs_confirmations(const Board *b, const CanModule *mod)
{
    if (b->background_live || (mod->test_mode & CAN_TEST_MODE_EXL)) return 1;
    for (int k = 1; k <= N_OBJECTS; k++)
        if (mod->obj[k].used && mod->obj[k].tx && (mod->obj[k].txie || mod->obj[k].held))
            return 1;
    return 0;
}

/* the modules on module m's line (two when a board's CAN-A and CAN-B share one: one port for
 * both, the way the kernel sees one node); the first of them, and how many */
static int sharing(const Board *b, int m, int *first)
{
    int n = 0;
    *first = -1;
    for (int k = 0; k < N_MODULES; k++)
        if (b->can[k].attached && b->can[k].line == b->can[m].line) {
            if (*first < 0) *first = k;
            n++;
        }
    return n;
}

int hil_can_shares_line(const Board *b, int m) { int first; return sharing(b, m, &first) > 1; }

/* one module's receive objects as filter entries: all of them (wake 0), then those that wake
 * the board (wake 1), appended at ``entries + n``; the new count */
static int object_entries(const CanModule *mod, int wake, uint32_t (*entries)[3], int n)
{
    for (int k = 1; k <= N_OBJECTS; k++) {
        const MsgObject *o = &mod->obj[k];
        if (!o->used || (o->tx && !o->rmten) ||
            (wake && !o->rxie && !o->rmten && !mod->wake_on_all_rx))
            continue; /* (an auto-answer object is woken by its remote frames) */
        entries[n][0] = o->id;
        entries[n][1] = o->use_mask ? o->mask & full_mask(o->ext) : full_mask(o->ext);
        entries[n][2] = (uint32_t)((o->ext ? FILTER_EXT : FILTER_STD) | (wake ? FILTER_WAKE : 0));
        n++;
    }
    return n;
}

static int port_flags(const CanModule *mod)
{
    int mode = mod->test_mode;
    int port = mode & (CAN_TEST_MODE_SILENT | CAN_TEST_MODE_LBACK) ? PORT_SILENT
             : mode & CAN_TEST_MODE_EXL ? PORT_SELF_ACK : 0;
    return port | (mod->one_shot ? PORT_ONE_SHOT : 0);
}

void hil_can_flush_filters(Board *b)
{
    int dirty[N_MODULES] = {0};
    for (int m = 0; m < N_MODULES; m++) {
        CanModule *mod = &b->can[m];
        if (!mod->attached) continue;
        int wake_on_tx = needs_confirmations(b, mod);
        /* a main() that may poll sees each frame when it comes; else only objects that
         * interrupt (or answer remote frames) wake the board, the rest wait for its next wake */
        int wake_on_all_rx = b->background_live;
        if (wake_on_tx != mod->wake_on_tx || wake_on_all_rx != mod->wake_on_all_rx)
            mod->filters_dirty = 1;
        mod->wake_on_tx = wake_on_tx;
        mod->wake_on_all_rx = wake_on_all_rx;
        int first;
        sharing(b, m, &first);
        dirty[first] |= mod->filters_dirty;
        mod->filters_dirty = 0;
    }
    for (int m = 0; m < N_MODULES; m++) { /* (one FILTER a line: its modules' objects) */
        if (!dirty[m]) continue;
        uint32_t entries[2 * N_MODULES * N_OBJECTS][3];
        int n = 0, wake_on_tx = 0, started = 0, flags = 0;
        for (int wake = 0; wake < 2; wake++)
            for (int k = m; k < N_MODULES; k++)
                if (b->can[k].attached && b->can[k].line == b->can[m].line)
                    n = object_entries(&b->can[k], wake, entries, n);
        for (int k = m; k < N_MODULES; k++)
            if (b->can[k].attached && b->can[k].line == b->can[m].line) {
                wake_on_tx |= b->can[k].wake_on_tx;
                started += b->can[k].started;
                flags |= port_flags(&b->can[k]); /* (a shared line's: none, api_can.c) */
            }
        if (started > 1) { /* the other module acknowledges, and hears each frame at its end */
            flags |= PORT_SELF_ACK;
            wake_on_tx = 1;
        }
        b->ops->filters(b, b->can[m].line, (const uint32_t(*)[3])entries, n, wake_on_tx, flags);
    }
}

void hil_can_setup(Board *b, int m, int n, int tx, uint32_t id, int ext, uint32_t mask,
                   int use_mask, int txie, int rxie, int overwrite_protect, uint16_t len)
{
    CanModule *mod = &b->can[m];
    MsgObject *o = &mod->obj[n];
    memset(o, 0, sizeof *o);
    o->used = 1;
    o->tx = tx;
    o->ext = ext;
    o->id = id;
    o->mask = mask;
    o->use_mask = use_mask;
    o->txie = txie;
    o->rxie = rxie;
    o->overwrite_protect = overwrite_protect;
    o->len = len;
    if (!tx) mod->filters_dirty = 1;
}

static void send_object(Board *b, CanModule *mod, int n, int64_t at)
{
    MsgObject *o = &mod->obj[n];
    o->pending = 1;
    mod->awaiting[mod->n_awaiting++] = n;
    /* (a receive object's request is a remote frame: its DLC, no data) */
    uint8_t flags = (uint8_t)((o->ext ? FLAG_EXTENDED : 0) | (o->tx ? 0 : FLAG_REMOTE));
    if (at < 0) {
        hil_emit(b, mod->line, mod->delay_ns, o->id, flags, (uint8_t)o->len, o->data);
    } else if (mod->test_mode & CAN_TEST_MODE_LBACK) { /* held data, on the internal loop */
        hil_can_loop(b, (int)(mod - b->can), at > b->now ? at : b->now, o->id, flags,
                     (uint8_t)o->len, o->data);
    } else { /* held data: not before its request took effect */
        b->ops->send(b, mod->line, at > b->now ? at : b->now, o->id, flags, (uint8_t)o->len,
                     o->data);
    }
}

/* whether a transmit request may go: 1, 0 (bus-off: the module is in Init), -1 (the silent
 * fault takes it: counted, and it goes nowhere) */
static int may_send(CanModule *mod)
{
    if (mod->state == 2) return 0;
    if (mod->silenced) {
        mod->suppressed++;
        return -1;
    }
    return 1;
}

int hil_can_request(Board *b, int m, int n, const uint8_t *data, int len, int hold)
{
    CanModule *mod = &b->can[m];
    MsgObject *o = &mod->obj[n];
    if (o->pending && !hold) return 0;
    int may = may_send(mod);
    if (may <= 0) return may < 0; /* (taken by the silent fault: accepted) */
    memset(o->data, 0, 8);
    memcpy(o->data, data, (size_t)len);
    o->len = (uint16_t)len;
    if (b->e2e_touched) hil_e2e_apply(b, m, o->id, o->data, len);
    if (o->pending) { /* the newest data leaves when the frame on its way has gone */
        o->held = 1;
        o->held_at = b->in_isr ? INT64_MAX : b->now; /* an ISR's: at its end */
        mod->busy++;
        return 1;
    }
    send_object(b, mod, n, -1);
    return 1;
}

void hil_can_request_again(Board *b, int m, int n)
{
    CanModule *mod = &b->can[m];
    MsgObject *o = &mod->obj[n];
    if (o->pending || may_send(mod) <= 0) return; /* (TxRqst is set already) */
    if (!o->tx) memset(o->data, 0, 8);
    send_object(b, mod, n, -1);
}

static void confirmed(Board *b, int m, uint32_t id, int ext, int aborted);

void hil_can_abort(Board *b, int m, int n)
{
    CanModule *mod = &b->can[m];
    MsgObject *o = &mod->obj[n];
    if (!o->pending) return;
    if ((mod->test_mode & (CAN_TEST_MODE_SILENT | CAN_TEST_MODE_LBACK)) == CAN_TEST_MODE_SILENT) {
        confirmed(b, m, o->id, o->ext, 1); /* (silent: it never left, it goes at once) */
        return;
    }
    static const uint8_t none[8];
    hil_emit(b, mod->line, 0, o->id, (uint8_t)(FLAG_ABORT | (o->ext ? FLAG_EXTENDED : 0)), 0,
             none);
}

void hil_can_clear(Board *b, int m, int n)
{
    CanModule *mod = &b->can[m];
    MsgObject *o = &mod->obj[n];
    if (o->pending) {
        hil_can_abort(b, m, n); /* (the kernel withdraws its frame unless it has started) */
        if (o->pending) confirmed(b, m, o->id, o->ext, 1); /* the object goes now */
    }
    memset(o, 0, sizeof *o);
    mod->filters_dirty = 1;
}

int hil_can_take(Board *b, int m, int n)
{
    MsgObject *o = &b->can[m].obj[n];
    int fresh = o->newdat;
    o->newdat = o->msglst = o->intpnd = 0;
    return fresh;
}

void hil_can_isr_ended(Board *b, int64_t end)
{
    for (int m = 0; m < N_MODULES; m++)
        for (int n = 1; n <= N_OBJECTS; n++)
            if (b->can[m].obj[n].held_at == INT64_MAX) b->can[m].obj[n].held_at = end;
}

/* the objects of a direction a frame's identifier matches, in the part's search order; from
 * ``*at`` (0: the first) on, 0: none */
static int next_match(const Board *b, const CanModule *mod, int *at, uint32_t id, int ext,
                      int tx)
{
    for (; *at < N_OBJECTS; (*at)++) {
        int n = b->search_high_first ? N_OBJECTS - *at : *at + 1;
        const MsgObject *o = &mod->obj[n];
        uint32_t mask = o->use_mask ? o->mask & full_mask(ext) : full_mask(ext);
        if (o->used && o->tx == tx && o->ext == ext && !((id ^ o->id) & mask)) {
            (*at)++;
            return n;
        }
    }
    return 0;
}

/* a remote frame: the first transmit object of its identifier answers it if it may (RmtEn;
 * it sends its data at once), as the DCAN and eCAN do; receive objects never take it */
static void remote_received(Board *b, int m, uint32_t id, int ext)
{
    CanModule *mod = &b->can[m];
    mod->rec = mod->rec > 127 ? 127 : (mod->rec > 0 ? mod->rec - 1 : 0);
    set_status(mod, STATUS_RXOK, 0);
    int at = 0, n = next_match(b, mod, &at, id, ext, 1);
    if (n && mod->obj[n].rmten) hil_can_request_again(b, m, n);
    hil_can_update_line(b, m);
}

static void receive(Board *b, int m, int64_t t, uint32_t id, int ext, uint8_t dlc,
                    const uint8_t *data)
{
    CanModule *mod = &b->can[m];
    mod->rec = mod->rec > 127 ? 127 : (mod->rec > 0 ? mod->rec - 1 : 0);
    for (int at = 0, n; (n = next_match(b, mod, &at, id, ext, 0));) {
        MsgObject *o = &mod->obj[n];
        if (o->newdat) {
            if (o->overwrite_protect) continue; /* look for the next matching object */
            o->msglst = 1;
            o->overruns++; /* the unread frame is lost */
        }
        o->len = dlc > 8 ? 8 : dlc;
        memcpy(o->data, data, 8);
        o->rx_id = id;
        o->rx_ext = ext;
        o->rx_t = t;
        o->newdat = 1;
        o->received++;
        if (o->rxie) o->intpnd = 1;
        set_status(mod, STATUS_RXOK, 0);
        hil_can_update_line(b, m);
        return;
    }
    int at = 0, n = next_match(b, mod, &at, id, ext, 1);
    if (!(n && mod->obj[n].rmten)) mod->dropped++; /* (an auto-answer object heard it) */
}

static void arrived(Board *b, int m, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                    const uint8_t *data)
{
    int ext = flags & FLAG_EXTENDED ? 1 : 0;
    if (flags & FLAG_REMOTE) remote_received(b, m, id, ext);
    else receive(b, m, t, id, ext, dlc, data);
}

static void confirmed(Board *b, int m, uint32_t id, int ext, int aborted)
{
    CanModule *mod = &b->can[m];
    for (int k = 0; k < mod->n_awaiting; k++) {
        int n = mod->awaiting[k];
        MsgObject *o = &mod->obj[n];
        if (o->id != id || o->ext != ext) continue;
        memmove(&mod->awaiting[k], &mod->awaiting[k + 1],
                (size_t)(mod->n_awaiting - k - 1) * sizeof mod->awaiting[0]);
        mod->n_awaiting--;
        o->pending = 0;
        if (aborted) {
            mod->aborted++;
        } else {
            o->transmitted++;
        }
        if (o->held) { /* the data written since: its frame, once its request took effect */
            o->held = 0;
            send_object(b, mod, n, o->held_at);
        } else if (o->txie && !aborted) {
            o->intpnd = 1;
        }
        break;
    }
    if (aborted) return;
    mod->tec = mod->tec > 0 ? mod->tec - 1 : 0;
    set_status(mod, STATUS_TXOK, 0);
    hil_can_update_line(b, m);
}

static void error_record(Board *b, int m, int64_t t, const uint8_t *info)
{
    CanModule *mod = &b->can[m];
    uint16_t tec, rec;
    memcpy(&tec, info, 2);
    memcpy(&rec, info + 2, 2);
    int kind = info[5];
    mod->tec = tec;
    mod->rec = rec;
    mod->state = info[4];
    if (mod->n_history == mod->cap_history) {
        size_t cap = mod->cap_history ? 2 * mod->cap_history : 64;
        ErrorEntry *grown = realloc(mod->history, cap * sizeof *grown);
        if (!grown) {
            b->failed = 1;
            return;
        }
        mod->history = grown;
        mod->cap_history = cap;
    }
    mod->history[mod->n_history++] = (ErrorEntry){t, mod->state, tec, rec};
    uint32_t bits = (mod->state == 1 ? STATUS_EPASS : 0) | (mod->state == 2 ? STATUS_BUS_OFF : 0)
                    | (tec >= 96 || rec >= 96 ? STATUS_EWARN : 0);
    mod->es = (mod->es & ~(uint32_t)(STATUS_EPASS | STATUS_BUS_OFF | STATUS_EWARN | STATUS_LEC))
              | bits | (kind == 0 ? LEC_ACK : kind == 1 ? LEC_BIT1 : 0);
    set_status(mod, 0, 1);
    hil_can_update_line(b, m);
}

/* which of the modules on ``line`` has a frame of this identifier on its way (-1: none) */
static int sender_of(const Board *b, int line, uint32_t id, int ext)
{
    for (int m = 0; m < N_MODULES; m++) {
        const CanModule *mod = &b->can[m];
        if (!mod->attached || mod->line != line) continue;
        for (int k = 0; k < mod->n_awaiting; k++)
            if (mod->obj[mod->awaiting[k]].id == id && mod->obj[mod->awaiting[k]].ext == ext)
                return m;
    }
    return -1;
}

/* A record of ``line`` for every module on it: a frame of another node is each one's; an error
 * record too (the port's counters are both modules'); a confirmation is its sender's, and a
 * frame the other module on a shared line hears as any node would. */
void hil_can_record(Board *b, int line, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                    const uint8_t *data)
{
    int ext = flags & FLAG_EXTENDED ? 1 : 0;
    int sender = flags & FLAG_OWN ? sender_of(b, line, id, ext) : -1;
    for (int m = 0; m < N_MODULES; m++) {
        CanModule *mod = &b->can[m];
        if (!mod->attached || mod->line != line) continue;
        if (flags & FLAG_ERROR) {
            error_record(b, m, t, data);
        } else if (flags & FLAG_OWN && (m == sender || sender < 0)) {
            confirmed(b, m, id, ext, flags & FLAG_ABORT ? 1 : 0);
            /* external loopback: its own frame comes back to its receive objects */
            if ((mod->test_mode & CAN_TEST_MODE_EXL) && !(flags & FLAG_ABORT))
                arrived(b, m, t, id, flags, dlc, data);
            if (sender < 0) return; /* (none awaited it: the first module's, as before) */
        } else if (flags & FLAG_OWN) { /* the other module's frame, heard on the wire */
            if (!(flags & FLAG_ABORT) && mod->started &&
                !(mod->test_mode & CAN_TEST_MODE_LBACK))
                arrived(b, m, t, id, (uint8_t)(flags & ~FLAG_OWN), dlc, data);
        } else if (!(mod->test_mode & CAN_TEST_MODE_LBACK)) { /* (internal: deaf to the line) */
            arrived(b, m, t, id, flags, dlc, data);
        }
    }
}

/* --- test modes --- */

int hil_can_of_line(const Board *b, int line)
{
    for (int m = 0; m < N_MODULES; m++)
        if (b->can[m].attached && b->can[m].line == line) return m;
    return -1;
}

void hil_can_test_mode(Board *b, int m, int mode)
{
    b->can[m].test_mode = mode;
    b->can[m].filters_dirty = 1;
}

static int64_t bits_ns(const CanModule *mod, int64_t bits)
{
    return (bits * 1000000000LL + mod->bitrate / 2) / mod->bitrate; /* (the kernel's rounding) */
}

/* internal loopback: the frame takes its wire time, stuff bits included, after the one
 * before it, in the order requested, and its EOF ends at the event */
void hil_can_loop(Board *b, int m, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                  const uint8_t *data)
{
    CanModule *mod = &b->can[m];
    int slot = 0;
    while (slot < CAN_LOOP_FRAMES && mod->loop[slot].used) slot++;
    if (slot == CAN_LOOP_FRAMES || mod->bitrate <= 0) {
        b->failed = 1;
        return;
    }
    int64_t start = t > mod->loop_free ? t : mod->loop_free;
    int bits = frame_bit_count(id, flags & FLAG_EXTENDED ? 1 : 0, flags & FLAG_REMOTE ? 1 : 0,
                               dlc, data);
    LoopFrame *f = &mod->loop[slot];
    *f = (LoopFrame){start + bits_ns(mod, bits), id, flags, dlc, {0}, 1};
    memcpy(f->data, data, 8);
    mod->loop_free = f->end + bits_ns(mod, INTERMISSION_BITS);
    hil_schedule(b, f->end, EV_LOOP, m * CAN_LOOP_FRAMES + slot, 0);
}

void hil_can_looped(Board *b, int arg)
{
    CanModule *mod = &b->can[arg / CAN_LOOP_FRAMES];
    LoopFrame f = mod->loop[arg % CAN_LOOP_FRAMES];
    mod->loop[arg % CAN_LOOP_FRAMES].used = 0;
    int m = arg / CAN_LOOP_FRAMES, ext = f.flags & FLAG_EXTENDED ? 1 : 0;
    confirmed(b, m, f.id, ext, 0);
    arrived(b, m, f.end, f.id, f.flags, f.dlc, f.data);
}
