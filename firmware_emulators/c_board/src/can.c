/* The CAN modules of a C board: 32 message objects each, as driverlib numbers them (1..32).
 *
 * A received frame goes to the first matching receive object in the part's search order
 * (DCAN: from object 1 up; eCAN: from 32 down, as the Python boards' model); an object that
 * still holds unread data is overwritten and the loss counted (MsgLst). A transmit request
 * leaves when the ISR that made it ends; a new request on an object whose frame has not yet
 * been confirmed holds the new data, which leaves when that frame has gone (``busy`` counts
 * such requests; the DCAN would send only the new data if the old frame had not started, but
 * in the model that frame was released at an earlier ISR's end (the model's ISR outputs leave at the ISR's end, and the frame on its
 * way was released earlier: docs/c-firmware.md). The union of the receive objects is the kernel's filter; those with receive
 * interrupts are the frames that wake the board. Interrupt line 0's INT0ID names the status
 * interrupt (0x8000) first, then the lowest object with its interrupt pending; the module's
 * CANINT0 flag interrupts the CPU once until it is cleared. */
#include <string.h>

#include "board.h"
#include "hil/can.h"

#define FLAG_EXTENDED 0x01
#define FLAG_REMOTE 0x02
#define FLAG_ERROR 0x04
#define FLAG_OWN 0x08
#define FLAG_ABORT 0x10
#define FILTER_STD 1
#define FILTER_EXT 2
#define FILTER_WAKE 0x80

static const uint32_t BASES[N_MODULES] = {CANA_BASE, CANB_BASE};
static const uint32_t LINE0_INTS[N_MODULES] = {0x0905, 0x0907};
static int filters_dirty[N_MODULES];

CanModule *hil_can_module(uint32_t base, const HilSite *site)
{
    for (int m = 0; m < N_MODULES; m++) {
        if (BASES[m] != base) continue;
        CanModule *mod = &hil_board.can[m];
        if (!mod->attached)
            hil_site_stop(site, "CAN-%c is not attached to a line: attach it (can = { %c = "
                          "\"LINE\" } in the system file)", 'A' + m, 'A' + m);
        return mod;
    }
    hil_site_stop(site, "base 0x%X is not a CAN module (CANA_BASE, CANB_BASE)", (unsigned)base);
}

static MsgObject *object(CanModule *mod, uint32_t number, const HilSite *site)
{
    if (number < 1 || number > N_OBJECTS)
        hil_site_stop(site, "message object %u: driverlib numbers them 1..32",
                      (unsigned)number);
    return &mod->obj[number];
}

static int module_index(const CanModule *mod) { return (int)(mod - hil_board.can); }

/* line 0's interrupt: asserted while INT0ID is not 0; CANINT0 interrupts once per clear */
static uint32_t int0id(const CanModule *mod)
{
    if (mod->status_int) return CAN_INT_INT0ID_STATUS;
    for (int n = 1; n <= N_OBJECTS; n++)
        if (mod->obj[n].intpnd) return (uint32_t)n;
    return 0;
}

static void update_line(CanModule *mod)
{
    if (!(mod->int_enable & CAN_INT_IE0) || !(mod->global_enable & CAN_GLOBAL_INT_CANINT0) ||
        mod->global_flag || !int0id(mod))
        return;
    mod->global_flag = 1;
    hil_raise(hil_source(LINE0_INTS[module_index(mod)], NULL), hil_board.now);
}

static void set_status(CanModule *mod, uint32_t bits, int error)
{
    mod->es |= bits;
    if (mod->int_enable & (error ? CAN_INT_ERROR : CAN_INT_STATUS)) mod->status_int = 1;
}

static void install_filters(int m)
{
    CanModule *mod = &hil_board.can[m];
    uint32_t entries[2 * N_OBJECTS][3];
    int n = 0;
    for (int wake = 0; wake < 2; wake++)
        for (int k = 1; k <= N_OBJECTS; k++) {
            MsgObject *o = &mod->obj[k];
            if (!o->used || o->tx || (wake && !o->rxie)) continue;
            uint32_t full = o->ext ? 0x1FFFFFFFu : 0x7FFu;
            entries[n][0] = o->id;
            entries[n][1] = o->use_mask ? o->mask & full : full;
            entries[n][2] = (uint32_t)((o->ext ? FILTER_EXT : FILTER_STD) | (wake ? FILTER_WAKE : 0));
            n++;
        }
    hil_link_filters(mod->line, (const uint32_t(*)[3])entries, n, 0);
}

void hil_can_isr_ended(int64_t end)
{
    for (int m = 0; m < N_MODULES; m++)
        for (int n = 1; n <= N_OBJECTS; n++)
            if (hil_board.can[m].obj[n].held_at == INT64_MAX) hil_board.can[m].obj[n].held_at = end;
}

void hil_can_flush_filters(void)
{
    for (int m = 0; m < N_MODULES; m++)
        if (filters_dirty[m]) {
            filters_dirty[m] = 0;
            install_filters(m);
        }
}

static void receive(CanModule *mod, uint32_t id, int ext, uint8_t dlc, const uint8_t *data)
{
    mod->rec = mod->rec > 127 ? 127 : (mod->rec > 0 ? mod->rec - 1 : 0);
    for (int i = 0; i < N_OBJECTS; i++) {
        int n = hil_board.search_high_first ? N_OBJECTS - i : i + 1;
        MsgObject *o = &mod->obj[n];
        uint32_t full = ext ? 0x1FFFFFFFu : 0x7FFu, mask = o->use_mask ? o->mask & full : full;
        if (!o->used || o->tx || o->ext != ext || ((id ^ o->id) & mask)) continue;
        if (o->newdat) {
            o->msglst = 1;
            o->overruns++;
        }
        o->len = dlc > 8 ? 8 : dlc;
        memcpy(o->data, data, 8);
        o->newdat = 1;
        o->received++;
        if (o->rxie) o->intpnd = 1;
        set_status(mod, CAN_STATUS_RXOK, 0);
        update_line(mod);
        return;
    }
    mod->dropped++;
}

static void confirmed(CanModule *mod, uint32_t id, int ext, int aborted)
{
    for (int n = 1; n <= N_OBJECTS; n++) {
        MsgObject *o = &mod->obj[n];
        if (!o->used || !o->tx || !o->pending || o->id != id || o->ext != ext) continue;
        o->pending = 0;
        if (!aborted) o->transmitted++;
        else mod->aborted++;
        if (o->held) { /* the data written since: its frame, once its request took effect */
            o->held = 0;
            o->pending = 1;
            hil_out_record(mod->line, o->held_at > hil_board.now ? o->held_at : hil_board.now,
                           o->id, o->ext ? FLAG_EXTENDED : 0, (uint8_t)o->len, o->data);
        } else if (o->txie && !aborted) {
            o->intpnd = 1;
        }
        break;
    }
    if (aborted) return;
    mod->tec = mod->tec > 0 ? mod->tec - 1 : 0;
    set_status(mod, CAN_STATUS_TXOK, 0);
    update_line(mod);
}

void hil_can_record(int line, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                    const uint8_t *data)
{
    (void)t;
    for (int m = 0; m < N_MODULES; m++) {
        CanModule *mod = &hil_board.can[m];
        if (!mod->attached || mod->line != line) continue;
        int ext = flags & FLAG_EXTENDED ? 1 : 0;
        if (flags & FLAG_ERROR) {
            uint16_t tec, rec;
            memcpy(&tec, data, 2);
            memcpy(&rec, data + 2, 2);
            int kind = data[5];
            mod->tec = tec;
            mod->rec = rec;
            mod->state = data[4];
            uint32_t bits = (mod->state == 1 ? CAN_STATUS_EPASS : 0) |
                            (mod->state == 2 ? CAN_STATUS_BUS_OFF : 0) |
                            (tec >= 96 || rec >= 96 ? CAN_STATUS_EWARN : 0);
            mod->es = (mod->es & ~(uint32_t)(CAN_STATUS_EPASS | CAN_STATUS_BUS_OFF |
                                             CAN_STATUS_EWARN | CAN_STATUS_LEC_MSK)) | bits |
                      (kind == 0 ? CAN_STATUS_LEC_ACK : kind == 1 ? CAN_STATUS_LEC_BIT1 : 0);
            set_status(mod, 0, 1);
            update_line(mod);
        } else if (flags & FLAG_OWN) {
            confirmed(mod, id, ext, flags & FLAG_ABORT ? 1 : 0);
        } else {
            receive(mod, id, ext, dlc, data);
        }
        return;
    }
}

/* --- the API --- */

void hil_CAN_initModule(HilSite site, uint32_t base)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    memset(mod->obj, 0, sizeof mod->obj);
    mod->started = 0;
    mod->int_enable = mod->global_enable = mod->global_flag = 0;
    mod->status_int = 0;
    filters_dirty[module_index(mod)] = 1;
}

void hil_CAN_selectClockSource(HilSite site, uint32_t base, CAN_ClockSource source)
{
    HIL_API;
    (void)source;
    hil_can_module(base, &site);
}

void hil_CAN_setBitRate(HilSite site, uint32_t base, uint32_t clock, uint32_t bitRate,
                        uint16_t bitTime)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    if (clock != (uint32_t)hil_board.clock_hz)
        hil_site_stop(&site, "a clock of %u Hz; the %s's CAN clock is %lld Hz", (unsigned)clock,
                      hil_board.part, (long long)hil_board.clock_hz);
    if (bitTime < 8 || bitTime > 25)
        hil_site_stop(&site, "a bit time of %u quanta: the module takes 8..25", bitTime);
    if (bitRate != mod->bitrate_line)
        hil_site_stop(&site, "%u bit/s, but line %s runs at %u bit/s", (unsigned)bitRate,
                      mod->line_name, (unsigned)mod->bitrate_line);
}

void hil_CAN_setBitTiming(HilSite site, uint32_t base, uint16_t prescaler,
                          uint16_t prescalerExtension, uint16_t tSeg1, uint16_t tSeg2,
                          uint16_t sjw)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    uint64_t brp = (uint64_t)prescaler + 1 + 64ull * prescalerExtension;
    uint64_t quanta = 1 + ((uint64_t)tSeg1 + 1) + ((uint64_t)tSeg2 + 1);
    (void)sjw;
    if ((uint64_t)hil_board.clock_hz != brp * quanta * mod->bitrate_line)
        hil_site_stop(&site, "these bit timings give %.0f bit/s, but line %s runs at %u bit/s",
                      (double)hil_board.clock_hz / (double)(brp * quanta), mod->line_name,
                      (unsigned)mod->bitrate_line);
}

void hil_CAN_startModule(HilSite site, uint32_t base) { HIL_API; hil_can_module(base, &site)->started = 1; }

void hil_CAN_setupMessageObject(HilSite site, uint32_t base, uint32_t objID, uint32_t msgID,
                                CAN_MsgFrameType frame, CAN_MsgObjType msgType,
                                uint32_t msgIDMask, uint32_t flags, uint16_t msgLen)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    MsgObject *o = object(mod, objID, &site);
    int ext = frame == CAN_MSG_FRAME_EXT;
    if (msgID > (ext ? 0x1FFFFFFFu : 0x7FFu))
        hil_site_stop(&site, "identifier 0x%X does not fit a%s frame", (unsigned)msgID,
                      ext ? "n extended" : " standard");
    if (msgLen > 8) hil_site_stop(&site, "a length of %u bytes: a CAN frame holds 0..8", msgLen);
    if (msgType == CAN_MSG_OBJ_TYPE_TX_REMOTE || msgType == CAN_MSG_OBJ_TYPE_RXTX_REMOTE)
        hil_site_stop(&site, "remote-frame objects are not emulated by hil-bench");
    memset(o, 0, sizeof *o);
    o->used = 1;
    o->tx = msgType == CAN_MSG_OBJ_TYPE_TX;
    o->ext = ext;
    o->id = msgID;
    o->mask = msgIDMask;
    o->use_mask = (flags & CAN_MSG_OBJ_USE_ID_FILTER) != 0;
    o->txie = (flags & CAN_MSG_OBJ_TX_INT_ENABLE) != 0;
    o->rxie = (flags & CAN_MSG_OBJ_RX_INT_ENABLE) != 0;
    o->len = msgLen;
    filters_dirty[module_index(mod)] = 1;
}

void hil_CAN_sendMessage(HilSite site, uint32_t base, uint32_t objID, uint16_t msgLen,
                         const uint16_t *msgData)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    MsgObject *o = object(mod, objID, &site);
    if (!o->used || !o->tx)
        hil_site_stop(&site, "message object %u is not a transmit object", (unsigned)objID);
    if (msgLen > 8) hil_site_stop(&site, "a length of %u bytes: a CAN frame holds 0..8", msgLen);
    if (!mod->started || mod->state == 2) return; /* in Init (not started, or bus-off) */
    uint8_t data[8] = {0};
    for (int i = 0; i < msgLen; i++) data[i] = (uint8_t)(msgData[i] & 0xFF);
    memcpy(o->data, data, 8);
    o->len = msgLen;
    if (o->pending) { /* the newest data leaves when the frame on its way has gone */
        o->held = 1;
        o->held_at = hil_board.in_isr ? INT64_MAX : hil_board.now; /* an ISR's: at its end */
        mod->busy++;
        return;
    }
    o->pending = 1;
    hil_out_record(mod->line, hil_board.now, o->id, o->ext ? FLAG_EXTENDED : 0, (uint8_t)msgLen,
                   data);
}

bool hil_CAN_readMessage(HilSite site, uint32_t base, uint32_t objID, uint16_t *msgData)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    MsgObject *o = object(mod, objID, &site);
    for (int i = 0; i < o->len; i++) msgData[i] = o->data[i];
    bool fresh = o->newdat != 0;
    o->newdat = 0;
    o->msglst = 0;
    o->intpnd = 0;
    return fresh;
}

void hil_CAN_clearMessage(HilSite site, uint32_t base, uint32_t objID)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    memset(object(mod, objID, &site), 0, sizeof(MsgObject));
    filters_dirty[module_index(mod)] = 1;
}

void hil_CAN_enableInterrupt(HilSite site, uint32_t base, uint32_t intFlags)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    mod->int_enable |= intFlags;
    update_line(mod);
}

void hil_CAN_disableInterrupt(HilSite site, uint32_t base, uint32_t intFlags)
{
    HIL_API;
    hil_can_module(base, &site)->int_enable &= ~intFlags;
}

void hil_CAN_setInterruptMux(HilSite site, uint32_t base, uint32_t mux)
{
    HIL_API;
    if (mux) hil_site_stop(&site, "interrupt line 1 (a mux of 0x%X) is not emulated by hil-bench",
                           (unsigned)mux);
    hil_can_module(base, &site);
}

void hil_CAN_enableGlobalInterrupt(HilSite site, uint32_t base, uint16_t intLineMask)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    mod->global_enable |= intLineMask;
    update_line(mod);
}

void hil_CAN_disableGlobalInterrupt(HilSite site, uint32_t base, uint16_t intLineMask)
{
    HIL_API;
    hil_can_module(base, &site)->global_enable &= ~(uint32_t)intLineMask;
}

bool hil_CAN_getGlobalInterruptStatus(HilSite site, uint32_t base, uint16_t intLineMask)
{
    HIL_API;
    return (hil_can_module(base, &site)->global_flag & intLineMask & CAN_GLOBAL_INT_CANINT0) != 0;
}

void hil_CAN_clearGlobalInterruptStatus(HilSite site, uint32_t base, uint16_t intLineMask)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    if (intLineMask & CAN_GLOBAL_INT_CANINT0) mod->global_flag = 0;
    update_line(mod); /* still asserted: it interrupts again */
}

uint32_t hil_CAN_getInterruptCause(HilSite site, uint32_t base)
{
    HIL_API;
    return int0id(hil_can_module(base, &site));
}

void hil_CAN_clearInterruptStatus(HilSite site, uint32_t base, uint32_t intClr)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    if (intClr == CAN_INT_INT0ID_STATUS) {
        mod->status_int = 0;
        return;
    }
    object(mod, intClr, &site)->intpnd = 0;
}

uint32_t hil_CAN_getStatus(HilSite site, uint32_t base)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    uint32_t es = mod->es;
    mod->es &= ~(uint32_t)(CAN_STATUS_TXOK | CAN_STATUS_RXOK | CAN_STATUS_LEC_MSK);
    mod->status_int = 0; /* reading the status register clears the status interrupt */
    return es;
}

static uint32_t object_bits(CanModule *mod, int which)
{
    uint32_t bits = 0;
    for (int n = 1; n <= N_OBJECTS; n++)
        if (which ? mod->obj[n].pending : mod->obj[n].newdat) bits |= 1u << (n - 1);
    return bits;
}

uint32_t hil_CAN_getNewDataFlags(HilSite site, uint32_t base)
{
    HIL_API;
    return object_bits(hil_can_module(base, &site), 0);
}

uint32_t hil_CAN_getTxRequests(HilSite site, uint32_t base)
{
    HIL_API;
    return object_bits(hil_can_module(base, &site), 1);
}

bool hil_CAN_getErrorCount(HilSite site, uint32_t base, uint32_t *rxCount, uint32_t *txCount)
{
    HIL_API;
    CanModule *mod = hil_can_module(base, &site);
    *rxCount = (uint32_t)(mod->rec > 127 ? 127 : mod->rec);
    *txCount = (uint32_t)(mod->tec > 255 ? 255 : mod->tec);
    return mod->rec >= 128; /* RP: receive error passive */
}

void hil_CAN_enableTestMode(HilSite site, uint32_t base, uint16_t mode)
{
    HIL_API;
    hil_can_module(base, &site);
    hil_site_stop(&site, "test mode 0x%X is not emulated by hil-bench yet", mode);
}

void hil_CAN_disableTestMode(HilSite site, uint32_t base) { HIL_API; hil_can_module(base, &site); }
void hil_CAN_enableRetry(HilSite site, uint32_t base) { HIL_API; hil_can_module(base, &site); }

void hil_CAN_disableRetry(HilSite site, uint32_t base)
{
    HIL_API;
    hil_can_module(base, &site);
    hil_site_stop(&site, "one-shot transmission is not emulated by hil-bench");
}

void hil_can_report(FILE *out)
{
    static const char *STATES[] = {"error-active", "error-passive", "bus-off"};
    int first = 1;
    fputs("\"can\": {", out);
    for (int m = 0; m < N_MODULES; m++) {
        CanModule *mod = &hil_board.can[m];
        if (!mod->attached) continue;
        uint64_t overruns = 0, tx = 0, rx = 0;
        for (int n = 1; n <= N_OBJECTS; n++) {
            overruns += mod->obj[n].overruns;
            tx += mod->obj[n].transmitted;
            rx += mod->obj[n].received;
        }
        fprintf(out, "%s\"%c\": {\"state\": \"%s\", \"tec\": %d, \"rec\": %d, "
                "\"rx_overruns\": %llu, \"rx_dropped\": %llu, \"transmitted\": %llu, "
                "\"received\": %llu", first ? "" : ", ", 'A' + m, STATES[mod->state % 3],
                mod->tec, mod->rec, (unsigned long long)overruns,
                (unsigned long long)mod->dropped, (unsigned long long)tx,
                (unsigned long long)rx);
        if (mod->aborted) fprintf(out, ", \"aborted\": %llu", (unsigned long long)mod->aborted);
        if (mod->busy) fprintf(out, ", \"busy\": %llu", (unsigned long long)mod->busy);
        fputs("}", out);
        first = 0;
    }
    fputs("}", out);
}
