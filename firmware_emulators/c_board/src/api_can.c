/* driverlib's CAN calls on the board model's CAN modules (model_can.c): the argument checks
 * that stop the board with the call's source line, and the registers' view of the model. */
#include <string.h>

#include "hil/can.h"
#include "runtime.h"

static const uint32_t BASES[N_MODULES] = {CANA_BASE, CANB_BASE};

int hil_can_index(uint32_t base, const HilSite *site)
{
    for (int m = 0; m < N_MODULES; m++) {
        if (BASES[m] != base) continue;
        if (!HIL_B->can[m].attached)
            hil_site_stop(site, "CAN-%c is not attached to a line: attach it (can = { %c = "
                          "\"LINE\" } in the system file)", 'A' + m, 'A' + m);
        return m;
    }
    hil_site_stop(site, "base 0x%X is not a CAN module (CANA_BASE, CANB_BASE)", (unsigned)base);
}

static CanModule *module(uint32_t base, const HilSite *site)
{
    return &HIL_B->can[hil_can_index(base, site)];
}

static MsgObject *object(uint32_t base, uint32_t number, const HilSite *site)
{
    CanModule *mod = module(base, site);
    if (number < 1 || number > N_OBJECTS)
        hil_site_stop(site, "message object %u: driverlib numbers them 1..32", (unsigned)number);
    return &mod->obj[number];
}

void hil_CAN_initModule(HilSite site, uint32_t base)
{
    HIL_API;
    hil_can_reset(HIL_B, hil_can_index(base, &site));
    module(base, &site)->started = 0;
}

/* on a line CAN-A and CAN-B share, each acknowledges the other's frames once both run: the
 * port's acknowledging changes with either's start (model_can.c) */
static void started(HilSite site, uint32_t base, int on)
{
    CanModule *mod = module(base, &site);
    mod->started = on;
    if (hil_can_shares_line(HIL_B, (int)(mod - HIL_B->can))) mod->filters_dirty = 1;
}

/* what one port cannot do for one of two modules alone */
static void not_shared(HilSite site, uint32_t base, const char *what)
{
    CanModule *mod = module(base, &site);
    int m = (int)(mod - HIL_B->can);
    if (hil_can_shares_line(HIL_B, m))
        hil_site_stop(&site, "CAN-%c shares its line with CAN-%c: %s is not emulated by "
                      "hil-bench for one of two modules on a line (wire them to lines of "
                      "their own)", 'A' + m, 'A' + (1 - m), what);
}

void hil_CAN_selectClockSource(HilSite site, uint32_t base, CAN_ClockSource source)
{
    HIL_API;
    (void)source;
    module(base, &site);
}

void hil_CAN_setBitRate(HilSite site, uint32_t base, uint32_t clock, uint32_t bitRate,
                        uint16_t bitTime)
{
    HIL_API;
    int m = hil_can_index(base, &site);
    if (clock != (uint32_t)HIL_B->clock_hz)
        hil_site_stop(&site, "a clock of %u Hz; the %s's CAN clock is %lld Hz", (unsigned)clock,
                      HIL_B->part, (long long)HIL_B->clock_hz);
    if (bitTime < 8 || bitTime > 25)
        hil_site_stop(&site, "a bit time of %u quanta: the module takes 8..25", bitTime);
    if (bitRate != hil_rt.line_bitrates[m])
        hil_site_stop(&site, "%u bit/s, but line %s runs at %u bit/s", (unsigned)bitRate,
                      hil_rt.line_names[m], (unsigned)hil_rt.line_bitrates[m]);
}

void hil_CAN_setBitTiming(HilSite site, uint32_t base, uint16_t prescaler,
                          uint16_t prescalerExtension, uint16_t tSeg1, uint16_t tSeg2,
                          uint16_t sjw)
{
    HIL_API;
    int m = hil_can_index(base, &site);
    uint64_t brp = (uint64_t)prescaler + 1 + 64ull * prescalerExtension;
    uint64_t quanta = 1 + ((uint64_t)tSeg1 + 1) + ((uint64_t)tSeg2 + 1);
    (void)sjw;
    if ((uint64_t)HIL_B->clock_hz != brp * quanta * hil_rt.line_bitrates[m])
        hil_site_stop(&site, "these bit timings give %.0f bit/s, but line %s runs at %u bit/s",
                      (double)HIL_B->clock_hz / (double)(brp * quanta), hil_rt.line_names[m],
                      (unsigned)hil_rt.line_bitrates[m]);
}

void hil_CAN_startModule(HilSite site, uint32_t base)
{
    HIL_API;
    started(site, base, 1);
}

void hil_CAN_setupMessageObject(HilSite site, uint32_t base, uint32_t objID, uint32_t msgID,
                                CAN_MsgFrameType frame, CAN_MsgObjType msgType,
                                uint32_t msgIDMask, uint32_t flags, uint16_t msgLen)
{
    HIL_API;
    object(base, objID, &site);
    int ext = frame == CAN_MSG_FRAME_EXT;
    int m = hil_can_index(base, &site);
    uint32_t bits = ext ? 0x1FFFFFFFu : 0x7FFu;
    if (msgID & ~bits) { /* the chip keeps the identifier's low 11 or 29 bits (its ARB field),
                          * as TI's can_ex3 relies on with 0x95555555: counted in the report */
        HIL_B->can[m].ids_cut++;
        msgID &= bits;
    }
    if (msgLen > 8) hil_site_stop(&site, "a length of %u bytes: a CAN frame holds 0..8", msgLen);
    /* TX and RXTX_REMOTE (answers remote frames) transmit; RX and TX_REMOTE receive, and a
     * request of theirs is a remote frame; only transmit objects keep the length given */
    int tx = msgType == CAN_MSG_OBJ_TYPE_TX || msgType == CAN_MSG_OBJ_TYPE_RXTX_REMOTE;
    hil_can_setup(HIL_B, m, (int)objID, tx, msgID, ext, msgIDMask,
                  (flags & CAN_MSG_OBJ_USE_ID_FILTER) != 0,
                  (flags & CAN_MSG_OBJ_TX_INT_ENABLE) != 0,
                  (flags & CAN_MSG_OBJ_RX_INT_ENABLE) != 0, 0, tx ? msgLen : 0);
    HIL_B->can[m].obj[objID].rmten = msgType == CAN_MSG_OBJ_TYPE_RXTX_REMOTE;
}

void hil_CAN_sendMessage(HilSite site, uint32_t base, uint32_t objID, uint16_t msgLen,
                         const uint16_t *msgData)
{
    HIL_API;
    MsgObject *o = object(base, objID, &site);
    if (!o->used)
        hil_site_stop(&site, "message object %u is not set up", (unsigned)objID);
    if (msgLen > 8) hil_site_stop(&site, "a length of %u bytes: a CAN frame holds 0..8", msgLen);
    if (!module(base, &site)->started) return; /* in Init: nothing leaves */
    if (!o->tx) { /* (a receive object's request: a remote frame) */
        hil_can_request_again(HIL_B, hil_can_index(base, &site), (int)objID);
        return;
    }
    uint8_t data[8] = {0};
    for (int i = 0; i < msgLen; i++) data[i] = (uint8_t)(msgData[i] & 0xFF);
    hil_can_request(HIL_B, hil_can_index(base, &site), (int)objID, data, msgLen, 1);
}

void hil_CAN_sendRemoteRequestMessage(HilSite site, uint32_t base, uint32_t objID)
{
    HIL_API;
    if (!object(base, objID, &site)->used)
        hil_site_stop(&site, "message object %u is not set up", (unsigned)objID);
    if (module(base, &site)->started)
        hil_can_request_again(HIL_B, hil_can_index(base, &site), (int)objID);
}

bool hil_CAN_readMessage(HilSite site, uint32_t base, uint32_t objID, uint16_t *msgData)
{
    HIL_API;
    MsgObject *o = object(base, objID, &site);
    for (int i = 0; i < o->len; i++) msgData[i] = o->data[i];
    return hil_can_take(HIL_B, hil_can_index(base, &site), (int)objID) != 0;
}

void hil_CAN_clearMessage(HilSite site, uint32_t base, uint32_t objID)
{
    HIL_API;
    (void)object(base, objID, &site); /* (1..32) */
    hil_can_clear(HIL_B, hil_can_index(base, &site), (int)objID);
}

void hil_CAN_enableInterrupt(HilSite site, uint32_t base, uint32_t intFlags)
{
    HIL_API;
    module(base, &site)->int_enable |= intFlags;
    hil_can_update_line(HIL_B, hil_can_index(base, &site));
}

void hil_CAN_disableInterrupt(HilSite site, uint32_t base, uint32_t intFlags)
{
    HIL_API;
    module(base, &site)->int_enable &= ~intFlags;
}

void hil_CAN_setInterruptMux(HilSite site, uint32_t base, uint32_t mux)
{
    HIL_API;
    module(base, &site)->mux = mux;
    hil_can_update_line(HIL_B, hil_can_index(base, &site));
}

uint32_t hil_CAN_getInterruptMux(HilSite site, uint32_t base)
{
    HIL_API;
    return module(base, &site)->mux;
}

void hil_CAN_enableGlobalInterrupt(HilSite site, uint32_t base, uint16_t intLineMask)
{
    HIL_API;
    module(base, &site)->global_enable |= intLineMask;
    hil_can_update_line(HIL_B, hil_can_index(base, &site));
}

void hil_CAN_disableGlobalInterrupt(HilSite site, uint32_t base, uint16_t intLineMask)
{
    HIL_API;
    module(base, &site)->global_enable &= ~(uint32_t)intLineMask;
}

bool hil_CAN_getGlobalInterruptStatus(HilSite site, uint32_t base, uint16_t intLineMask)
{
    HIL_API;
    return (module(base, &site)->global_flag & intLineMask) != 0;
}

void hil_CAN_clearGlobalInterruptStatus(HilSite site, uint32_t base, uint16_t intLineMask)
{
    HIL_API;
    module(base, &site)->global_flag &= ~(uint32_t)(intLineMask & 3U);
    hil_can_update_line(HIL_B, hil_can_index(base, &site)); /* still asserted: again */
}

uint32_t hil_CAN_getInterruptCause(HilSite site, uint32_t base)
{
    HIL_API;
    CanModule *mod = module(base, &site);
    return hil_can_line_id(mod, 1) << 16 | hil_can_line_id(mod, 0); /* (the CAN_INT register) */
}

void hil_CAN_clearInterruptStatus(HilSite site, uint32_t base, uint32_t intClr)
{
    HIL_API;
    if (intClr == CAN_INT_INT0ID_STATUS) {
        module(base, &site)->status_int = 0;
        return;
    }
    object(base, intClr, &site)->intpnd = 0;
}

uint32_t hil_CAN_getStatus(HilSite site, uint32_t base)
{
    HIL_API;
    CanModule *mod = module(base, &site);
    uint32_t es = mod->es;
    mod->es &= ~(uint32_t)(CAN_STATUS_TXOK | CAN_STATUS_RXOK | CAN_STATUS_LEC_MSK);
    mod->status_int = 0; /* reading the status register clears the status interrupt */
    return es;
}

static uint32_t object_bits(const CanModule *mod, int which)
{
    uint32_t bits = 0;
    for (int n = 1; n <= N_OBJECTS; n++)
        if (which ? mod->obj[n].pending : mod->obj[n].newdat) bits |= 1u << (n - 1);
    return bits;
}

uint32_t hil_CAN_getNewDataFlags(HilSite site, uint32_t base)
{
    HIL_API;
    return object_bits(module(base, &site), 0);
}

uint32_t hil_CAN_getTxRequests(HilSite site, uint32_t base)
{
    HIL_API;
    return object_bits(module(base, &site), 1);
}

bool hil_CAN_getErrorCount(HilSite site, uint32_t base, uint32_t *rxCount, uint32_t *txCount)
{
    HIL_API;
    CanModule *mod = module(base, &site);
    *rxCount = (uint32_t)(mod->rec > 127 ? 127 : mod->rec);
    *txCount = (uint32_t)(mod->tec > 255 ? 255 : mod->tec);
    return mod->rec >= 128; /* RP: receive error passive */
}

void hil_CAN_enableTestMode(HilSite site, uint32_t base, uint16_t mode)
{
    HIL_API;
    CanModule *mod = module(base, &site);
    not_shared(site, base, "a test mode");
    if (mode != CAN_TEST_LBACK && mode != CAN_TEST_EXL && mode != CAN_TEST_SILENT &&
        mode != (CAN_TEST_LBACK | CAN_TEST_SILENT))
        hil_site_stop(&site, "test mode 0x%X: the bench emulates CAN_TEST_LBACK (internal "
                      "loopback), CAN_TEST_EXL (external loopback), CAN_TEST_SILENT, and "
                      "CAN_TEST_LBACK | CAN_TEST_SILENT", mode);
    hil_can_test_mode(HIL_B, (int)(mod - HIL_B->can), mode);
}

void hil_CAN_disableTestMode(HilSite site, uint32_t base)
{
    HIL_API;
    CanModule *mod = module(base, &site);
    hil_can_test_mode(HIL_B, (int)(mod - HIL_B->can), 0);
}

void hil_CAN_enableRetry(HilSite site, uint32_t base)
{
    HIL_API;
    module(base, &site)->one_shot = 0;
    module(base, &site)->filters_dirty = 1;
}

/* one-shot (DCAN's DAR): a frame that fails or loses arbitration is not sent again */
void hil_CAN_disableRetry(HilSite site, uint32_t base)
{
    HIL_API;
    not_shared(site, base, "one-shot (CAN_disableRetry)");
    module(base, &site)->one_shot = 1;
    module(base, &site)->filters_dirty = 1;
}
