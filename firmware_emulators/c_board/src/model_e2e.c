/* The faults a board injects inside itself: its CAN modules silenced or late, and its
 * protected frames made bad (an inverted checksum, a counter that moves by the fault's step,
 * the values of the fault's start with a live counter and a valid checksum). They act on the
 * frames as the board hands them to its CAN module, whoever wrote the firmware (Python's
 * Sender or a C node's own E2E code): what reaches the bus is what a node with that fault
 * would send. A bad counter stays moved once the fault ends, as a node's counter would. An
 * encoder fault and an ADC input fault act on the model's SPI encoders and ADC inputs. */
#include <string.h>

#include "e2e_crc.h"
#include "model.h"

const char *const HIL_FAULT_NAMES[N_FAULTS] = {"silent", "delay", "bad-crc", "bad-counter",
                                                "stale", "encoder", "adc"};

int hil_fault_kind(const char *name)
{
    for (int kind = 0; kind < N_FAULTS; kind++)
        if (!strcmp(name, HIL_FAULT_NAMES[kind])) return kind;
    return -1;
}

void hil_fault_set(Board *b, int kind, int on, int64_t param)
{
    if (kind < 0 || kind >= N_FAULTS) return;
    b->fault_on[kind] = on;
    if (on && (kind == FAULT_BAD_CRC || kind == FAULT_BAD_COUNTER || kind == FAULT_STALE))
        b->e2e_touched = 1;
    if (kind == FAULT_SILENT || kind == FAULT_DELAY)
        for (int m = 0; m < N_MODULES; m++) {
            if (kind == FAULT_SILENT) b->can[m].silenced = on;
            else b->can[m].delay_ns = on ? param : 0;
        }
    if (kind == FAULT_BAD_COUNTER && on) b->counter_step = param;
    if (kind == FAULT_ENCODER) hil_encoder_fault(b, on ? param : param / 16 * 16);
    if (kind == FAULT_ADC) { /* (its input, mode and rate: boards/faults.py's model_param) */
        int input = (int)(param & 0xFF), mode = (int)((param >> 8) & 0xFF);
        hil_adc_set_fault(b, input / 16, input % 16, on ? mode : ADC_FAULT_NONE,
                          (double)(param >> 16) / 1e6);
    }
    if (kind == FAULT_STALE && !on)
        for (int i = 0; i < b->n_protected; i++) b->protected[i].frozen_valid = 0;
}

void hil_fault_at(Board *b, int64_t t, int kind, int on, int64_t param)
{
    if (b->n_planned == MAX_PLANNED) {
        b->failed = 1;
        return;
    }
    b->planned[b->n_planned].kind = kind;
    b->planned[b->n_planned].on = on;
    b->planned[b->n_planned].param = param;
    hil_schedule(b, t, EV_FAULT, b->n_planned++, 0);
}

void hil_fault_planned(Board *b, int index)
{
    hil_fault_set(b, b->planned[index].kind, b->planned[index].on, b->planned[index].param);
}

void hil_protect(Board *b, int m, uint32_t id, int checksum, const int8_t counter[4])
{
    if (b->n_protected == MAX_PROTECTED) {
        b->failed = 1;
        return;
    }
    Protected *p = &b->protected[b->n_protected++];
    memset(p, 0, sizeof *p);
    p->module = m;
    p->id = id;
    p->checksum = checksum;
    memcpy(p->counter, counter, 4);
    p->has_counter = counter[0] >= 0;
}

static uint8_t counter_of(const Protected *p, const uint8_t *data)
{
    uint8_t value = 0;
    for (int i = 0; i < 4; i++)
        if (p->counter[i] >= 0 && data[p->counter[i] / 8] >> (p->counter[i] % 8) & 1)
            value |= (uint8_t)(1U << i);
    return value;
}

static void set_counter(const Protected *p, uint8_t *data, uint8_t value)
{
    for (int i = 0; i < 4; i++) {
        if (p->counter[i] < 0) continue;
        uint8_t bit = (uint8_t)(1U << (p->counter[i] % 8));
        if (value >> i & 1) data[p->counter[i] / 8] |= bit;
        else data[p->counter[i] / 8] &= (uint8_t)~bit;
    }
}

void hil_e2e_apply(Board *b, int m, uint32_t id, uint8_t *data, int len)
{
    Protected *p = NULL;
    for (int i = 0; i < b->n_protected && !p; i++)
        if (b->protected[i].module == m && b->protected[i].id == id) p = &b->protected[i];
    if (!p || (p->checksum >= len)) return;
    uint8_t own = p->has_counter ? counter_of(p, data) : 0, sent = (uint8_t)(own + p->offset);
    if (b->fault_on[FAULT_BAD_COUNTER] || p->counting) { /* the counter moves by the step */
        if (p->counting) sent = (uint8_t)(p->last + b->counter_step);
        p->counting = b->fault_on[FAULT_BAD_COUNTER];
    }
    sent &= 0x0F;
    p->offset = (uint8_t)((sent - own) & 0x0F);
    p->last = sent;
    int changed = p->has_counter && sent != own;
    if (b->fault_on[FAULT_STALE]) {
        if (!p->frozen_valid) {
            memcpy(p->frozen, data, 8);
            p->frozen_valid = 1;
        }
        memcpy(data, p->frozen, (size_t)len);
        changed = 1;
    }
    if (p->has_counter) set_counter(p, data, sent);
    if (p->checksum < 0) return;
    if (changed) data[p->checksum] = hil_e2e_checksum(id, data, (size_t)len, (size_t)p->checksum);
    if (b->fault_on[FAULT_BAD_CRC]) data[p->checksum] ^= 0xFFU;
}
