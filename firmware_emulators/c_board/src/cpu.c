/* The CPU of a C board: its clock of events, its interrupts and the cost of its ISRs.
 *
 * One core runs ISRs one at a time, without nesting. An interrupt sets its flag (a second one
 * while the flag is set is lost, counted); the CPU takes the highest-priority flagged source
 * whose vector is enabled and whose PIE group is acknowledged, when it is free. The ISR's body
 * runs at that bus time and lasts its declared cycles plus what it charged (HIL_chargeCycles,
 * a blocking peripheral call); what it outputs leaves at its end. Taking an interrupt of a PIE
 * group blocks the group until the firmware acknowledges it (Interrupt_clearACKGroup), as on
 * the chip: an ISR that forgets is never entered again. These are the rules of the Python
 * boards' CPU model (firmware_emulators/hal/cpu.py), with the PIE the C API exposes. */
#include <string.h>

#include "board.h"

Board hil_board;
const char *hil_current_isr;

static Event heap[MAX_EVENTS];
static int n_events;
static uint64_t event_seq;

static int earlier(const Event *a, const Event *b)
{
    return a->t < b->t || (a->t == b->t && a->seq < b->seq);
}

void hil_schedule(int64_t t, int kind, int arg, uint32_t gen)
{
    if (n_events == MAX_EVENTS) hil_stop("more than %d pending events", MAX_EVENTS);
    int i = n_events++;
    Event e = {t, event_seq++, kind, arg, gen};
    while (i > 0 && earlier(&e, &heap[(i - 1) / 2])) {
        heap[i] = heap[(i - 1) / 2];
        i = (i - 1) / 2;
    }
    heap[i] = e;
}

static Event pop_event(void)
{
    Event top = heap[0], last = heap[--n_events];
    int i = 0;
    for (;;) {
        int child = 2 * i + 1;
        if (child >= n_events) break;
        if (child + 1 < n_events && earlier(&heap[child + 1], &heap[child])) child++;
        if (!earlier(&heap[child], &last)) break;
        heap[i] = heap[child];
        i = child;
    }
    heap[i] = last;
    return top;
}

int64_t hil_next_event(void) { return n_events ? heap[0].t : NO_WAKE; }

void hil_run_events(int64_t until)
{
    while (n_events && heap[0].t <= until) {
        Event e = pop_event();
        hil_board.now = e.t;
        if (e.kind == EV_TIMER) hil_timer_fire(e.arg, e.gen);
        else if (e.kind == EV_DISPATCH) hil_dispatch();
        else hil_background_due(); /* EV_BACKGROUND: its delay is over */
    }
    hil_board.now = until;
}

int64_t hil_cycles_to_ns(uint64_t cycles)
{
    /* ceiling: a partial cycle still costs (as the Python CPU model) */
    __int128 ns = (__int128)cycles * NS_PER_S;
    return (int64_t)((ns + hil_board.clock_hz - 1) / hil_board.clock_hz);
}

/* --- interrupts --- */

static const struct { uint32_t number; const char *what; } KNOWN[] = {
    {0x0101, "ADCA1"}, {0x0102, "ADCB1"}, {0x0103, "ADCC1"}, {0x0106, "ADCD1"},
    {0x0107, "TIMER0"}, {0x0901, "SCIA_RX"}, {0x0902, "SCIA_TX"}, {0x0903, "SCIB_RX"},
    {0x0904, "SCIB_TX"}, {0x0905, "CANA0"}, {0x0906, "CANA1"}, {0x0907, "CANB0"},
    {0x0908, "CANB1"}, {0x0D00, "TIMER1"}, {0x0E00, "TIMER2"},
};

Source *hil_source(uint32_t number, const HilSite *site)
{
    Board *b = &hil_board;
    for (int i = 0; i < b->n_sources; i++)
        if (b->sources[i].number == number) return &b->sources[i];
    for (size_t k = 0; k < sizeof KNOWN / sizeof KNOWN[0]; k++) {
        if (KNOWN[k].number != number) continue;
        Source *s = &b->sources[b->n_sources++];
        memset(s, 0, sizeof *s);
        s->number = number;
        s->name = KNOWN[k].what;
        s->cycles = 1000;
        return s;
    }
    if (site) hil_site_stop(site, "interrupt 0x%04X: the bench's %s has no such interrupt",
                            (unsigned)number, b->part);
    return NULL;
}

void hil_raise(Source *s, int64_t t)
{
    if (!s->enabled || !s->handler) return; /* its flag would wait; nothing would run it */
    if (s->flag) {
        s->lost++; /* the flag is still set from the previous trigger */
        return;
    }
    s->flag = 1;
    s->trigger = t;
    hil_dispatch();
}

static int group_of(const Source *s) { return (int)(s->number >> 8); }

static int eligible(const Board *b, const Source *s)
{
    int group = group_of(s);
    return s->flag && s->enabled && s->handler &&
           !(group <= 12 && (b->pie_blocked >> (group - 1)) & 1);
}

static void run_isr(Source *s)
{
    Board *b = &hil_board;
    int group = group_of(s);
    if (group <= 12) b->pie_blocked |= (uint16_t)(1u << (group - 1));
    s->flag = 0;
    int64_t start = b->now;
    b->in_isr = 1;
    b->charged = 0;
    b->isr_outbox_start = hil_outbox_len;
    hil_current_isr = s->name;
    hil_isr_started(1);
    s->handler();
    hil_isr_started(0);
    hil_current_isr = NULL;
    b->in_isr = 0;
    int64_t end = start + hil_cycles_to_ns((uint64_t)s->cycles + b->charged);
    for (size_t at = b->isr_outbox_start; at < hil_outbox_len; at += 24) /* leave at its end */
        memcpy(hil_outbox + at + 2, &end, sizeof end);
    hil_can_isr_ended(end);
    b->busy_until = end;
    b->busy_ns += end - start;
    s->runs++;
    if (end - s->trigger > s->worst_ns) s->worst_ns = end - s->trigger;
    if (s->period_ns && end > s->trigger + s->period_ns) s->overruns++;
}

void hil_dispatch(void)
{
    Board *b = &hil_board;
    if (!b->intm_enabled) return; /* EINT dispatches what is flagged by then */
    for (;;) {
        Source *best = NULL;
        for (int i = 0; i < b->n_sources; i++) {
            Source *s = &b->sources[i];
            if (eligible(b, s) && (!best || s->number < best->number)) best = s;
        }
        if (!best) return;
        if (b->busy_until > b->now) { /* the ISR running ends first */
            hil_schedule(b->busy_until, EV_DISPATCH, 0, 0);
            return;
        }
        run_isr(best);
    }
}

/* --- CPU timers --- */

static int64_t timer_period_ns(const CpuTimer *t)
{
    return hil_cycles_to_ns(((uint64_t)t->prd + 1) * ((uint64_t)t->tddr + 1));
}

void hil_start_timer(int index)
{
    CpuTimer *t = &hil_board.timer[index];
    t->running = 1;
    t->gen++;
    t->started = hil_board.now;
    t->period_ns = timer_period_ns(t);
    hil_schedule(t->started + t->period_ns, EV_TIMER, index, t->gen);
}

static const uint32_t TIMER_INTS[N_TIMERS] = {0x0107, 0x0D00, 0x0E00};

void hil_timer_fire(int index, uint32_t gen)
{
    CpuTimer *t = &hil_board.timer[index];
    if (!t->running || gen != t->gen) return; /* stopped or reloaded since */
    t->tif = 1;
    t->started = hil_board.now; /* the counter reloads from PRD (a new period takes effect) */
    t->period_ns = timer_period_ns(t);
    hil_schedule(t->started + t->period_ns, EV_TIMER, index, t->gen);
    if (t->tie) {
        Source *s = hil_source(TIMER_INTS[index], NULL);
        s->period_ns = t->period_ns;
        hil_raise(s, hil_board.now);
    }
}
