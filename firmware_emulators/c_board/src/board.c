/* A C board's life in the process that hosts it (board_entry.h): its options, its wakes, and
 * how it ends.
 *
 * The host's one thread runs the board: it hands it the kernel's packets, the board owns its
 * model, runs the ISRs, and gives the firmware's main() (the background loop, background.c)
 * its turns. The host's watchdog thread only looks: an ISR that runs for --hang-s seconds of
 * wall time, or a main() that keeps interrupts disabled that long, is reported hung. A
 * firmware that crashes (SIGSEGV, SIGFPE, abort) is reported with the signal and the ISR it
 * was in. Both exit with 3, as a Python firmware that raises; a mistake in the options exits
 * with 2. Either ends the process, and with it the other boards it hosts: boards that must
 * not share a fate run in processes of their own (placement "per-board"). */
#define _GNU_SOURCE
#include <errno.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "background.h"
#include "board_entry.h"
#include "options.h"
#include "runtime.h"

#define FIRMWARE_CRASH 3
#define USAGE 2

Runtime hil_rt;
const char *hil_current_isr;
static atomic_llong isr_since; /* wall us the running ISR started; 0: none runs */

long long hil_wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (long long)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

int hil_on_runtime_thread(void) { return !hil_in_firmware(); }

/* --- ending --- */

static void __attribute__((noreturn)) vreport(int code, const char *prefix, const char *fmt,
                                              va_list ap)
{
    char text[1024];
    vsnprintf(text, sizeof text, fmt, ap);
    fprintf(stderr, "board %s (%s): %s%s\n", hil_rt.name, HIL_B->part, prefix, text);
    fflush(stderr);
    _exit(code);
}

void hil_stop(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vreport(USAGE, "error: ", fmt, ap);
}

void hil_site_stop(const HilSite *site, const char *fmt, ...)
{
    char prefix[512];
    snprintf(prefix, sizeof prefix, "firmware stopped at %s:%d, bus time %.6f s: %s: ",
             site->file, site->line, HIL_B->now / 1e9, site->call);
    va_list ap;
    va_start(ap, fmt);
    vreport(FIRMWARE_CRASH, prefix, fmt, ap);
}

void HIL_fail(HilSite site, const char *what) { hil_site_stop(&site, "%s", what); }

static void on_crash(int sig)
{
    char text[512];
    const char *where = hil_in_firmware() ? "main()"
                        : hil_current_isr ? hil_current_isr : "the bench's runtime";
    int n = snprintf(text, sizeof text,
                     "board %s (%s): firmware crashed with %s in %s%s at bus time %.6f s\n",
                     hil_rt.name, HIL_B->part, sigabbrev_np(sig) ? sigabbrev_np(sig) : "?",
                     !hil_in_firmware() && hil_current_isr ? "ISR " : "", where,
                     HIL_B->now / 1e9);
    if (write(2, text, (size_t)n) < 0) _exit(FIRMWARE_CRASH);
    _exit(FIRMWARE_CRASH);
}

static void hung(const char *what)
{
    fprintf(stderr, "board %s (%s): firmware hung %s for more than %g s of wall time\n",
            hil_rt.name, HIL_B->part, what, hil_options.hang_s);
    _exit(FIRMWARE_CRASH);
}

/* the host's watchdog thread, every 50 ms */
static void check_hung(void)
{
    if (hil_options.wait_debugger) return; /* a person holds it */
    long long limit = (long long)(hil_options.hang_s * 1e6);
    long long isr = atomic_load(&isr_since), main_since = atomic_load(&hil_firmware_since);
    char what[300];
    if (isr && hil_wall_us() - isr > limit) {
        snprintf(what, sizeof what, "in ISR %s: it ran", hil_current_isr ? hil_current_isr : "?");
        hung(what);
    }
    if (main_since && hil_wall_us() - main_since > limit)
        hung(HIL_B->intm_enabled ? "in main(): it kept interrupts disabled (DINT)"
                                 : "in main(): it did not reach EINT");
}

/* --- the model's node: this board --- */

static void node_send(Board *b, int line, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                      const uint8_t *data)
{
    (void)b;
    hil_out_record(line, t, id, flags, dlc, data);
}

static void node_filters(Board *b, int line, const uint32_t (*entries)[3], int n,
                         int wake_on_tx, int port_flags)
{
    (void)b;
    hil_link_filters(line, entries, n, 0, wake_on_tx, port_flags);
}

static int node_run_isr(Board *b, Source *s, uint64_t *cycles)
{
    hil_current_isr = s->name;
    atomic_store(&isr_since, hil_wall_us());
    ((void (*)(void))s->body)();
    atomic_store(&isr_since, 0);
    hil_current_isr = NULL;
    *cycles = (uint64_t)s->cycles + b->charged;
    return 0;
}

static void node_background(Board *b)
{
    (void)b;
    hil_background_due(); /* a background delay ended: its turn at this wake */
}

static double node_value(Board *b, int source)
{
    (void)b;
    return hil_input_value(source, "an input of the board's wiring (an encoder, an ADC)");
}

const NodeOps hil_runtime_ops = {
    .send = node_send, .filters = node_filters, .run_isr = node_run_isr,
    .background = node_background, .value = node_value,
};

/* --- the runtime --- */

/* hil-bench up --debug: set up and yielded (bus time can start, and waits for this board's
 * first wake), until a debugger is attached; gdb stops it as it attaches */
static void wait_for_debugger(void)
{
    for (;;) {
        FILE *status = fopen("/proc/self/status", "r");
        char line[256];
        int traced = 0;
        while (status && fgets(line, sizeof line, status))
            if (!strncmp(line, "TracerPid:", 10)) traced = atoi(line + 10) != 0;
        if (status) fclose(status);
        if (traced) return;
        usleep(50000);
    }
}

/* main()'s turn after a wake: from where the ISRs end (at the bus time the CPU is free) */
static void background_turn(int isrs_ran)
{
    int64_t wake = HIL_B->now;
    if (HIL_B->busy_until > wake) HIL_B->now = HIL_B->busy_until;
    HIL_B->dispatching = 1; /* (what it raises, enables or acknowledges runs after its turn) */
    hil_background_turn(isrs_ran);
    HIL_B->dispatching = 0;
    HIL_B->now = wake;
    hil_dispatch(HIL_B); /* what the background loop enabled or acknowledged */
}

static void write_report(void)
{
    if (!hil_options.report) return;
    FILE *out = fopen(hil_options.report, "w");
    if (!out) hil_stop("cannot write its report %s (%s)", hil_options.report, strerror(errno));
    hil_report(out);
    fclose(out);
}

static int first_step = 1;
static uint64_t runs; /* the ISRs' runs when main() last had its turn */

static void start(const HilHost *host, int channel, int argc, char **argv)
{
    hil_parse_options(argc, argv);
    hil_link_connect(host, channel);
    hil_attach_modules();
    hil_background_start();
    hil_background_setup(); /* main() from reset to its first EINT */
    hil_check_isr_options();
    hil_rt.running = 1; /* from its first EINT on */
    hil_dispatch(HIL_B); /* what was flagged while interrupts were disabled */
    background_turn(1); /* (from its EINT on, at bus time 0) */
    runs = hil_isr_runs();
    if (HIL_B->failed) hil_stop("the board model failed (too many events or outputs)");
    hil_link_yield(hil_next_event(HIL_B));
}

/* After a wake's events, the board goes on with its next ones in the same wake while nothing
 * can reach it before them (the kernel's horizon, virtual time), as long as it has given the
 * bus nothing (a frame, a confirmation it waits for and a value it publishes keep their
 * meaning only at a wake of their own: with its first, it yields), has no serial link, and its
 * main() does not poll (it has a turn at each wake). An ADC's conversions and their
 * end-of-conversion ISR then cost one wake, not three. */
static int may_run_ahead(void)
{
    for (int k = 0; k < N_SCI; k++)
        if (HIL_B->sci[k].attached) return 0;
    return !hil_rt.realtime && !hil_link_has_output() && !hil_background_live();
}

/* In real time a wake on the wall clock takes longer to come than an ADC's conversions take
 * to end after the ISR that started them (0.4-2.4 us): the board's own next event, when it is
 * due within REALTIME_MERGE_NS, runs in this wake (its outputs keep their bus times: records
 * carry them), where its own wake would come late every cycle. What could reach the board in
 * that window is handed to it at its next wake, a lateness real time has anyway. */
#define REALTIME_MERGE_NS 20000
static int merges_in_real_time(int64_t next)
{
    return next != NO_WAKE && next - HIL_B->now <= REALTIME_MERGE_NS && !hil_background_live();
}

/* Each wake the kernel sent (and the frames before it): its events, ISRs and background turn,
 * then the next YIELD; 1 once the run is over */
static int step(void)
{
    if (first_step && hil_options.wait_debugger) wait_for_debugger();
    first_step = 0;
    for (;;) {
        int woken = hil_link_take();
        if (woken < 0) {
            write_report();
            return 1;
        }
        if (!woken) return 0; /* (the frames before a wake: it waits for the wake) */
        int64_t wake = HIL_B->now;
        hil_rt.wakes++;
        for (;;) {
            hil_run_events(HIL_B, HIL_B->now);
            uint64_t now_runs = hil_isr_runs();
            background_turn(now_runs != runs); /* after ISRs, or when its delay ended */
            runs = now_runs;
            int64_t next = hil_next_event(HIL_B);
            if (hil_rt.realtime ? !merges_in_real_time(next)
                                : !may_run_ahead() || next == NO_WAKE || next >= hil_rt.horizon)
                break;
            HIL_B->now = next; /* its next event, as its own wake would run it */
            hil_rt.ahead++;
        }
        HIL_B->now = wake;
        if (HIL_B->failed) hil_stop("the board model failed (too many events or outputs)");
        hil_link_yield(hil_next_event(HIL_B));
    }
}

static const char *board_name(void) { return hil_rt.name; }

static void probe(int sig, siginfo_t *info, void *context)
{
    hil_background_probe(sig, info, context);
}

static const HilBoardOps OPS = {
    .version = HIL_ENTRY_VERSION, .start = start, .step = step, .name = board_name,
    .in_firmware = hil_in_firmware, .probe = probe, .crashed = on_crash,
    .check_hung = check_hung,
};

__attribute__((visibility("default"))) const HilBoardOps *hil_board_entry(void) { return &OPS; }
