/* The process of a C board: its options, its two threads, and how it ends.
 *
 * The runtime (this process's main thread) talks to the kernel and owns the board model; it
 * runs the ISRs. The firmware's main() runs on a thread of its own, the background loop. The
 * two never run at once: the runtime freezes the background loop (SIGUSR1, whose handler waits
 * until it is thawed) before it touches the model, and thaws it after the ISRs of a wake for a
 * quantum of wall time (--background-us, 20 us by default), so that a loop spinning on a flag
 * its ISR sets sees it. Background code takes no bus time: bus time moves only at wakes, and a
 * background delay (DEVICE_DELAY_US) waits for bus time. INTM is the signal's mask: until main()
 * calls EINT, and inside DINT .. EINT, the background loop cannot be frozen, so ISRs wait, as
 * on the chip. At its first EINT, main() stops, so that where it stops does not depend on the
 * host's scheduling; docs/c-firmware.md says what stays nondeterministic.
 *
 * A firmware that crashes (SIGSEGV, SIGFPE, abort) is reported with the signal and the ISR it
 * was in; one whose ISR runs for --hang-s seconds of wall time, or whose main() keeps
 * interrupts disabled that long, is reported hung. Both exit with 3, as a Python firmware that
 * raises; a mistake in the options exits with 2. */
#define _GNU_SOURCE
#include <errno.h>
#include <pthread.h>
#include <semaphore.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "options.h"
#include "runtime.h"

#define FIRMWARE_CRASH 3
#define USAGE 2

void hil_firmware_main(void); /* the firmware's own main(), renamed by the build */

enum { RUNNING, AT_REST, DONE };
static atomic_int fw_state = RUNNING;
static int fw_running = 1; /* the runtime's view: thawed and not yet seen at rest */
static sem_t rested, go;
static pthread_t runtime_thread, fw_thread;
static _Thread_local int in_api, freeze_deferred;
static atomic_llong isr_wall_start;

static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec / 1e9;
}

int hil_on_runtime_thread(void) { return pthread_equal(pthread_self(), runtime_thread); }

/* --- ending --- */

static void __attribute__((noreturn)) vreport(int code, const char *prefix, const char *fmt, va_list ap)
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
    int n = snprintf(text, sizeof text,
                     "board %s (%s): firmware crashed with %s %s%s at bus time %.6f s\n",
                     hil_rt.name, HIL_B->part, sigabbrev_np(sig) ? sigabbrev_np(sig) : "?",
                     hil_current_isr && hil_on_runtime_thread() ? "in ISR " : "in ",
                     hil_current_isr && hil_on_runtime_thread() ? hil_current_isr
                     : hil_on_runtime_thread() ? "the bench's runtime" : "main()",
                     HIL_B->now / 1e9);
    if (write(2, text, (size_t)n) < 0) _exit(FIRMWARE_CRASH);
    _exit(FIRMWARE_CRASH);
}

/* --- the background loop's thread --- */

static void rest(void)
{
    freeze_deferred = 0;
    atomic_store(&fw_state, AT_REST);
    sem_post(&rested);
    while (sem_wait(&go) != 0) {
    }
}

static void on_freeze(int sig)
{
    (void)sig;
    int saved = errno;
    if (in_api) freeze_deferred = 1; /* in the middle of a HAL call: at its end */
    else if (atomic_load(&fw_state) == RUNNING) rest();
    errno = saved;
}

int hil_api_enter(void) { return in_api++; }

void hil_api_leave(int *unused)
{
    (void)unused;
    if (--in_api == 0 && freeze_deferred && !hil_on_runtime_thread()) rest();
}

static void *firmware_thread(void *arg)
{
    (void)arg;
    hil_firmware_main();
    atomic_store(&fw_state, DONE); /* main() returned: nothing runs in the background */
    sem_post(&rested);
    for (;;) pause();
    return NULL;
}

static void wait_rested(const char *why)
{
    struct timespec until;
    clock_gettime(CLOCK_REALTIME, &until);
    long long ns = until.tv_nsec + (long long)(hil_options.hang_s * 1e9);
    until.tv_sec += (time_t)(ns / 1000000000LL);
    until.tv_nsec = (long)(ns % 1000000000LL);
    while (sem_timedwait(&rested, &until) != 0) {
        if (errno == ETIMEDOUT) {
            fprintf(stderr, "board %s (%s): firmware hung: %s for %g s of wall time\n",
                    hil_rt.name, HIL_B->part, why, hil_options.hang_s);
            _exit(FIRMWARE_CRASH);
        }
    }
    fw_running = 0;
}

static void freeze(void)
{
    if (!fw_running) return;
    if (atomic_load(&fw_state) == RUNNING) pthread_kill(fw_thread, SIGUSR1);
    wait_rested("main() kept interrupts disabled (DINT)");
}

static void thaw(void)
{
    if (fw_running || atomic_load(&fw_state) == DONE) return;
    atomic_store(&fw_state, RUNNING);
    fw_running = 1;
    sem_post(&go);
}

/* --- what the firmware calls that involves the threads --- */

static int background_due;

void hil_background_wait(int64_t until)
{
    hil_schedule(HIL_B, until, EV_BACKGROUND, 0, 0);
    rest();
}

/* --- the model's node: this process --- */

Runtime hil_rt;
const char *hil_current_isr;

static void isr_started(int started)
{
    atomic_store(&isr_wall_start, started ? (long long)(wall_now() * 1e6) : 0);
}

static void node_send(Board *b, int line, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                      const uint8_t *data)
{
    (void)b;
    hil_out_record(line, t, id, flags, dlc, data);
}

static void node_filters(Board *b, int line, const uint32_t (*entries)[3], int n)
{
    (void)b;
    hil_link_filters(line, entries, n, 0);
}

static int node_run_isr(Board *b, Source *s, uint64_t *cycles)
{
    hil_current_isr = s->name;
    isr_started(1);
    ((void (*)(void))s->body)();
    isr_started(0);
    hil_current_isr = NULL;
    *cycles = (uint64_t)s->cycles + b->charged;
    return 0;
}

static void node_background(Board *b)
{
    (void)b;
    background_due = 1; /* a background delay ended: its turn at this wake */
}

const NodeOps hil_runtime_ops = {
    .send = node_send, .filters = node_filters, .run_isr = node_run_isr,
    .background = node_background,
};

bool Interrupt_enableMaster(void)
{
    bool was_disabled = !HIL_B->intm_enabled;
    if (hil_on_runtime_thread()) return was_disabled; /* in an ISR: no nesting */
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGUSR1);
    if (!HIL_B->intm_enabled) {
        HIL_B->intm_enabled = 1;
        rest(); /* main() stops at its first EINT: the ISRs start from a known point */
    }
    pthread_sigmask(SIG_UNBLOCK, &set, NULL);
    return was_disabled;
}

bool Interrupt_disableMaster(void)
{
    if (hil_on_runtime_thread()) return false;
    sigset_t set, old;
    sigemptyset(&set);
    sigaddset(&set, SIGUSR1);
    pthread_sigmask(SIG_BLOCK, &set, &old);
    return sigismember(&old, SIGUSR1) == 1;
}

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

/* The background loop's turn after a wake's ISRs: it runs from where they end (at the bus
 * time the CPU is free), until it waits for bus time or has had its quantum of CPU time (its
 * own thread's, so that a busy host delays the turn rather than shortening it). */
static clockid_t fw_clock;

static double fw_cpu_us(void)
{
    struct timespec ts;
    clock_gettime(fw_clock, &ts);
    return (double)ts.tv_sec * 1e6 + ts.tv_nsec / 1e3;
}

static void background_turn(void)
{
    background_due = 0;
    int64_t wake = HIL_B->now;
    if (HIL_B->busy_until > wake) HIL_B->now = HIL_B->busy_until;
    double start = fw_cpu_us();
    thaw();
    if (!HIL_B->intm_enabled) { /* still setting up: until EINT or its next wait */
        wait_rested("main() did not reach EINT");
    } else {
        double left = hil_options.background_us;
        while (left > 0 && atomic_load(&fw_state) == RUNNING) {
            struct timespec pause = {0, (long)(left * 1e3)};
            nanosleep(&pause, NULL);
            left = hil_options.background_us - (fw_cpu_us() - start);
        }
        freeze();
    }
    HIL_B->now = wake;
    hil_dispatch(HIL_B); /* what the background loop enabled or acknowledged */
}

static void *watchdog(void *arg)
{
    (void)arg;
    for (;;) {
        usleep(100000);
        long long started = atomic_load(&isr_wall_start);
        if (started && !hil_options.wait_debugger &&
            wall_now() - started / 1e6 > hil_options.hang_s) {
            fprintf(stderr, "board %s (%s): firmware hung in ISR %s: it ran for more than %g s "
                    "of wall time\n", hil_rt.name, HIL_B->part,
                    hil_current_isr ? hil_current_isr : "?", hil_options.hang_s);
            _exit(FIRMWARE_CRASH);
        }
    }
    return NULL;
}

static void write_report(void)
{
    if (!hil_options.report) return;
    FILE *out = fopen(hil_options.report, "w");
    if (!out) hil_stop("cannot write its report %s (%s)", hil_options.report, strerror(errno));
    hil_report(out);
    fclose(out);
}

#if defined(__SANITIZE_ADDRESS__)
/* a sanitized build (hil-bench up --sanitize): AddressSanitizer reports its own crashes, with
 * the stack; leak checking needs ptrace, which a container may not allow */
const char *__asan_default_options(void) { return "detect_leaks=0"; }
#define CRASH_SIGNALS {SIGILL, SIGABRT}
#else
#define CRASH_SIGNALS {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}
#endif

static void install_signals(void)
{
    struct sigaction crash = {.sa_handler = on_crash, .sa_flags = SA_RESETHAND};
    int fatal[] = CRASH_SIGNALS;
    for (size_t i = 0; i < sizeof fatal / sizeof fatal[0]; i++) sigaction(fatal[i], &crash, NULL);
    struct sigaction freeze_action = {.sa_handler = on_freeze};
    sigaction(SIGUSR1, &freeze_action, NULL);
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGUSR1);
    pthread_sigmask(SIG_BLOCK, &set, NULL); /* INTM is set at reset; the runtime never takes it */
}

int main(int argc, char **argv)
{
    hil_parse_options(argc, argv);
    runtime_thread = pthread_self();
    install_signals();
    hil_link_connect();
    hil_attach_modules();
    sem_init(&rested, 0, 0);
    sem_init(&go, 0, 0);
    pthread_t dog;
    if (pthread_create(&dog, NULL, watchdog, NULL) ||
        pthread_create(&fw_thread, NULL, firmware_thread, NULL) ||
        pthread_getcpuclockid(fw_thread, &fw_clock))
        hil_stop("cannot start its threads");
    wait_rested("main() did not reach EINT");
    hil_check_isr_options();
    hil_dispatch(HIL_B); /* what was flagged while interrupts were disabled */
    background_turn();
    for (int first = 1;; first = 0) {
        if (HIL_B->failed) hil_stop("the board model failed (too many events or outputs)");
        hil_link_yield(hil_next_event(HIL_B));
        if (first && hil_options.wait_debugger) wait_for_debugger();
        if (hil_link_wait()) break; /* the run ended */
        uint64_t runs = hil_isr_runs();
        hil_run_events(HIL_B, HIL_B->now);
        if (hil_isr_runs() != runs || background_due) background_turn();
    }
    write_report();
    return 0;
}
