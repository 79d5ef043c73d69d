/* The emulated board of a C firmware, inside its process: the clock of events, the CPU with
 * its interrupts, the CPU timers, the CAN modules, the kernel link. One runtime thread owns
 * all of it; the firmware's main() runs on a thread of its own that the runtime freezes while
 * it handles a wake (main.c), so no two threads touch the model at once. */
#ifndef HIL_BOARD_H
#define HIL_BOARD_H

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

#include "hil/base.h"

#define NS_PER_S 1000000000LL
#define NO_WAKE (-1LL)
#define MAX_EVENTS 256
#define MAX_SOURCES 16
#define N_OBJECTS 32
#define N_MODULES 2
#define N_TIMERS 3
#define OUTBOX_MAX (4096 * 24) /* the kernel's records per packet */

/* --- the event clock (cpu.c) --- */
enum { EV_TIMER, EV_DISPATCH, EV_BACKGROUND };
typedef struct { int64_t t; uint64_t seq; int kind, arg; uint32_t gen; } Event;
void hil_schedule(int64_t t, int kind, int arg, uint32_t gen);
int64_t hil_next_event(void);
void hil_run_events(int64_t until); /* every event at or before ``until``, in order */

/* --- the CPU's interrupts --- */
typedef struct {
    uint32_t number;   /* INT_TIMER0 ... */
    const char *name;  /* the handler's name, for reports and crash lines */
    void (*handler)(void);
    int enabled, flag;
    int64_t trigger, period_ns;   /* period: a timer's, for overruns (0: none) */
    uint32_t cycles;              /* declared cost of one run (--isr-cycles) */
    uint64_t runs, overruns, lost;
    int64_t worst_ns;
} Source;
Source *hil_source(uint32_t number, const HilSite *site); /* NULL + board stopped if unknown */
void hil_raise(Source *s, int64_t t);
void hil_dispatch(void);
extern const char *hil_current_isr; /* the ISR running, for a crash line */

/* --- the board --- */
typedef struct {
    uint32_t prd, pending_prd;
    uint16_t tddr, pending_tddr;
    int running, tie, tif;
    uint32_t gen;
    int64_t started, period_ns, remaining_ns;
} CpuTimer;

typedef struct {
    int used, tx, ext, use_mask, txie, rxie, remote;
    uint32_t id, mask;
    uint16_t len;
    uint8_t data[8];
    int newdat, msglst, intpnd;
    int pending; /* a frame requested and not yet confirmed */
    int held;    /* data written while it was pending: sent once it is confirmed */
    int64_t held_at; /* ...and not before its request takes effect */
    uint64_t received, transmitted, overruns;
} MsgObject;

typedef struct {
    int attached, line, started, loopback;
    uint32_t bitrate_line;
    const char *line_name;
    uint32_t int_enable, global_enable, global_flag, es;
    int status_int;
    int tec, rec, state; /* state: 0 active, 1 passive, 2 bus-off */
    MsgObject obj[N_OBJECTS + 1];
    uint64_t dropped, aborted, busy;
} CanModule;

typedef struct {
    const char *name, *part, *socket, *report, *can_kind;
    int64_t clock_hz;
    int search_high_first; /* eCAN */
    int64_t now;
    int64_t busy_until, busy_ns;
    int intm_enabled;
    uint16_t pie_blocked; /* groups interrupted and not yet acknowledged */
    CpuTimer timer[N_TIMERS];
    CanModule can[N_MODULES];
    Source sources[MAX_SOURCES];
    int n_sources;
    uint64_t charged;
    int in_isr;
    size_t isr_outbox_start; /* records an ISR adds leave at its end */
    uint8_t gpio[256];
    int realtime;
    double background_us;
} Board;
extern Board hil_board;

int64_t hil_cycles_to_ns(uint64_t cycles);
void hil_timer_fire(int index, uint32_t gen);
void hil_start_timer(int index);

/* --- CAN (can.c) --- */
CanModule *hil_can_module(uint32_t base, const HilSite *site);
void hil_can_record(int line, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                    const uint8_t *data);
void hil_can_report(FILE *out);
void hil_can_flush_filters(void); /* the filters firmware changed, to the kernel */
void hil_can_isr_ended(int64_t end); /* requests an ISR held take effect at its end */

/* --- the kernel link (link.c) --- */
void hil_link_connect(void);
int hil_link_open(const char *line, uint32_t *bitrate); /* the line's index */
void hil_link_filters(int line, const uint32_t (*entries)[3], int n, int accept_all);
void hil_out_record(int line, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                    const uint8_t *data);
const char *hil_link_wait(void); /* the next wake (now set, records dispatched); NULL: ended */
void hil_link_yield(int64_t next_wake);
extern size_t hil_outbox_len;
extern uint8_t hil_outbox[OUTBOX_MAX];

/* --- the process (main.c) --- */
void hil_stop(const char *fmt, ...) __attribute__((noreturn, format(printf, 1, 2)));
void hil_site_stop(const HilSite *site, const char *fmt, ...)
    __attribute__((noreturn, format(printf, 2, 3)));
void hil_background_wait(int64_t until); /* the background loop waits for bus time */
void hil_background_due(void);           /* ...and its wait is over */
int hil_on_runtime_thread(void);
void hil_isr_started(int started); /* for the watchdog of an ISR that never returns */

/* Every API call starts with HIL_API: a freeze that comes in the middle of one waits for its
 * end, so the runtime never finds the model half-changed by the background loop. */
int hil_api_enter(void);
void hil_api_leave(int *guard);
#define HIL_API int hil_guard_ __attribute__((cleanup(hil_api_leave), unused)) = hil_api_enter()

#endif
