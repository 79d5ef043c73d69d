/* A C board around its model (model.h): the kernel link, the options, and the driverlib calls'
 * access to the board. The host's one thread runs the board and owns its model; the
 * firmware's main() runs on a stack of its own in that thread (background.c), so no two
 * threads touch the model at once. Each board of a process is a shared object of its own
 * (board_entry.h): these globals are the board's alone. */
#ifndef HIL_RUNTIME_H
#define HIL_RUNTIME_H

#include <stdio.h>

#include "board_entry.h"
#include "hil/base.h"
#include "model.h"

#define OUTBOX_MAX (4096 * 24) /* the kernel's records per packet */

typedef struct {
    Board model;
    const char *name, *can_kind;
    const char *line_names[N_MODULES];
    uint32_t line_bitrates[N_MODULES];
    uint8_t gpio[256];
    int realtime;
    int running; /* set up: the loop of wakes has begun */
    int64_t horizon; /* this wake's: nothing can reach the board before it (server/lookahead.py) */
    uint64_t wakes, ahead; /* the kernel's wakes; the events run ahead of a wake of their own */
} Runtime;
extern Runtime hil_rt;
#define HIL_B (&hil_rt.model)

extern const char *hil_current_isr; /* the ISR running, for a crash line */

/* --- the kernel link (link.c) --- */
void hil_link_connect(const HilHost *host, int channel); /* greet the kernel on the channel */
int hil_link_open(const char *line, uint32_t *bitrate); /* the line's index */
void hil_link_filters(int line, const uint32_t (*entries)[3], int n, int accept_all,
                      int wake_on_tx, int port_flags); /* PORT_* (model.h) */
void hil_out_record(int line, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                    const uint8_t *data);
int hil_link_take(void); /* what came: 1 a wake (now set, records dispatched), 0 nothing yet,
                          * -1 the run ended */
void hil_link_yield(int64_t next_wake);
int hil_link_has_output(void); /* this step has given the kernel something (frames, values) */
uint16_t hil_link_open_signal(const char *name, int mode); /* mode 1 subscribe, 2 publish */

/* --- the plant's I/O signals (api_signals.c) --- */
#define SIGNAL_LINE 0xFFFF /* the pseudo line of signal records */
void hil_signal_update(uint16_t index, const uint8_t *data);
int hil_open_input(const char *name);              /* the board's wiring opens one */
double hil_input_value(int input, const char *what); /* its value; stops the board if none */

/* --- the board (board.c) --- */
void hil_stop(const char *fmt, ...) __attribute__((noreturn, format(printf, 1, 2)));
void hil_site_stop(const HilSite *site, const char *fmt, ...)
    __attribute__((noreturn, format(printf, 2, 3)));
void hil_background_wait(int64_t until); /* the background loop waits for bus time */
void hil_background_poll(void); /* ...ends its turn polling: it goes on at the next wake */
int hil_on_runtime_thread(void);         /* not in main(): the runtime or an ISR */
long long hil_wall_us(void);             /* the monotonic clock, for the watchdog */
extern const NodeOps hil_runtime_ops;

/* Every API call starts with HIL_API: a freeze that comes in the middle of one waits for its
 * end, so the runtime never finds the model half-changed by the background loop. */
int hil_api_enter(void);
void hil_api_leave(int *guard);
#define HIL_API int hil_guard_ __attribute__((cleanup(hil_api_leave), unused)) = hil_api_enter()

/* --- the CAN calls' module lookup (api_can.c) and the report (options.c) --- */
int hil_can_index(uint32_t base, const HilSite *site); /* 0 or 1; stops the board if neither */
void hil_report(FILE *out);

#endif
