/* The background loop of a C board: the firmware's main(), on a stack of its own in the
 * runtime's one thread, preempted by ISRs as on the chip.
 *
 * The runtime runs main() (switching to its context) after the ISRs of a wake, for a quantum
 * of CPU time (--background-us, 100 us by default: a wall-clock timer, which has microseconds,
 * unlike the thread's CPU-time timers, which fire on the scheduler's tick; at its end the
 * thread's CPU clock is read, and a turn the host cut short goes on for what is left, so
 * a busy host delays the turn rather than shortening it), or until main() waits: for bus time
 * (DEVICE_DELAY_US, SysCtl_delay) or at its first EINT. The quantum's end is a signal whose
 * handler switches back to the runtime, wherever main() is; a HAL call in progress finishes
 * first, so the model is never seen half changed. INTM is that signal's mask: inside
 * DINT .. EINT main() cannot be preempted, and ISRs wait, as on the chip. One thread, two
 * stacks: the ISRs never run while main() runs, and no scheduler sits between them.
 * Background code takes no bus time: main() runs from where the wake's ISRs end, at one
 * instant. */
#define _GNU_SOURCE
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <ucontext.h>
#include <unistd.h>

#include "background.h"
#include "options.h"
#include "runtime.h"

#define STACK_BYTES (1 << 20)
#define PREEMPT SIGUSR1 /* (gdb: handle SIGUSR1 nostop noprint pass) */

void hil_firmware_main(void); /* the firmware's own main(), renamed by the build */

static ucontext_t runtime_ctx, firmware_ctx;
static volatile sig_atomic_t in_firmware, in_api, preempt_deferred;
static int done, parked, due;
static timer_t quantum;
atomic_llong hil_firmware_since; /* wall time main() was entered, for the watchdog; 0: out */

int hil_in_firmware(void) { return in_firmware; }

/* main() gives the CPU back to the runtime (it waits, or its quantum is over) */
static void rest(void)
{
    preempt_deferred = 0;
    in_firmware = 0;
    swapcontext(&firmware_ctx, &runtime_ctx);
}

static char *stack;

static double turn_started_us, turn_us; /* this thread's CPU time at the turn's start */

static double cpu_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec * 1e6 + ts.tv_nsec / 1e3;
}

static void arm(double us)
{
    struct itimerspec in = {{0, 0}, {(time_t)(us / 1e6), (long)(us * 1e3) % 1000000000L}};
    if (in.it_value.tv_sec == 0 && in.it_value.tv_nsec < 1000) in.it_value.tv_nsec = 1000;
    timer_settime(quantum, 0, &in, NULL);
}

/* main() preempted at a jump to itself (``for (;;) {}``, driverlib examples' idle loop): it
 * can never see anything an ISR changes, so it needs no more turns */
static int idle_forever;

int hil_background_live(void) { return !done && !parked && !idle_forever; }

static int jump_to_itself(const void *context)
{
#if defined(__x86_64__)
    const unsigned char *pc = (const unsigned char *)((const ucontext_t *)context)
                                  ->uc_mcontext.gregs[REG_RIP];
    return (pc[0] == 0xEB && pc[1] == 0xFE) || /* jmp rel8 -2 */
           (pc[0] == 0xE9 && pc[1] == 0xFB && pc[2] == 0xFF && pc[3] == 0xFF && pc[4] == 0xFF);
#else
    (void)context;
    return 0;
#endif
}

static void on_preempt(int sig, siginfo_t *info, void *context)
{
    (void)sig;
    (void)info;
    char here;
    if (!in_firmware) return; /* (a late one, after main() had rested) */
    uintptr_t at = (uintptr_t)&here, base = (uintptr_t)stack; /* (as integers: the compiler
                                                                * may take objects unordered) */
    if (at < base || at >= base + STACK_BYTES) { /* the host held the runtime up between the */
        arm(2.0);                                 /* timer and the switch: once main() runs */
        return;
    }
    double left = turn_us - (cpu_us() - turn_started_us);
    if (left > 1.0) { /* the host took the CPU away meanwhile: the rest of its quantum */
        arm(left);
        return;
    }
    if (in_api) {
        preempt_deferred = 1; /* in the middle of a HAL call: at its end */
        return;
    }
    if (jump_to_itself(context)) idle_forever = 1;
    rest();
}

int hil_api_enter(void) { return in_api++; }

void hil_api_leave(int *unused)
{
    (void)unused;
    if (--in_api == 0 && preempt_deferred && in_firmware) rest();
}

static void entry(void)
{
    hil_firmware_main();
    done = 1; /* main() returned: nothing runs in the background any more */
    rest();
}

void hil_background_start(void)
{
    stack = malloc(STACK_BYTES);
    struct sigaction preempt = {.sa_sigaction = on_preempt, .sa_flags = SA_RESTART | SA_SIGINFO};
    sigemptyset(&preempt.sa_mask);
    struct sigevent event = {.sigev_notify = SIGEV_THREAD_ID, .sigev_signo = PREEMPT};
    event._sigev_un._tid = gettid(); /* (newer glibc: sigev_notify_thread_id) */
    if (!stack || sigaction(PREEMPT, &preempt, NULL) ||
        timer_create(CLOCK_MONOTONIC, &event, &quantum) || getcontext(&firmware_ctx))
        hil_stop("cannot set up its background loop");
    firmware_ctx.uc_stack.ss_sp = stack;
    firmware_ctx.uc_stack.ss_size = STACK_BYTES;
    firmware_ctx.uc_link = NULL;
    sigaddset(&firmware_ctx.uc_sigmask, PREEMPT); /* INTM is set at reset */
    makecontext(&firmware_ctx, entry, 0);
}

/* Run main() until it rests: for ``quantum_us`` of CPU time (0: until it waits) */
static void run_firmware(double quantum_us)
{
    turn_us = quantum_us;
    turn_started_us = cpu_us();
    atomic_store(&hil_firmware_since, hil_wall_us());
    in_firmware = 1; /* (before the timer: one that expires before the switch is re-armed) */
    if (quantum_us > 0) arm(quantum_us);
    swapcontext(&runtime_ctx, &firmware_ctx);
    atomic_store(&hil_firmware_since, 0);
    static const struct itimerspec off;
    if (quantum_us > 0) timer_settime(quantum, 0, &off, NULL);
}

void hil_background_setup(void)
{
    run_firmware(0); /* set-up: until its first EINT, a wait, or its end */
}

void hil_background_turn(int isrs_ran)
{
    /* after ISRs, at the end of its wait, or at any wake while it polls (a loop its quantum
     * cut: what woke the board, a conversion's end, a frame, may be what it waits for) */
    int turn = (isrs_ran || due || hil_background_live()) && !done && !parked && !idle_forever;
    due = 0;
    if (!turn) return;
    if (!HIL_B->intm_enabled) {
        run_firmware(0); /* still setting up (it waited for bus time): until EINT or a wait */
        if (!HIL_B->intm_enabled || !hil_background_live()) return;
        /* it reached its EINT: its loop goes on from there, at this instant (ISRs flagged
         * meanwhile run first: the runtime dispatches them after this turn) */
    }
    if (hil_options.background_us > 0) run_firmware(hil_options.background_us);
}

void hil_background_due(void)
{
    parked = 0;
    due = 1;
}

void hil_background_wait(int64_t until)
{
    hil_schedule(HIL_B, until, EV_BACKGROUND, 0, 0);
    parked = 1;
    rest();
}

bool Interrupt_enableMaster(void)
{
    bool was_disabled = !HIL_B->intm_enabled;
    if (!in_firmware) return was_disabled; /* in an ISR: no nesting */
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, PREEMPT);
    if (!HIL_B->intm_enabled) {
        HIL_B->intm_enabled = 1;
        rest(); /* main() stops at its first EINT: the ISRs start from a known point */
    }
    sigprocmask(SIG_UNBLOCK, &set, NULL);
    return was_disabled;
}

bool Interrupt_disableMaster(void)
{
    if (!in_firmware) return false;
    sigset_t set, old;
    sigemptyset(&set);
    sigaddset(&set, PREEMPT);
    sigprocmask(SIG_BLOCK, &set, &old);
    return sigismember(&old, PREEMPT) == 1;
}
