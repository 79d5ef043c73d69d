/* The background loop of a C board: the firmware's main(), on a stack of its own in the
 * runtime's one thread, preempted by ISRs as on the chip.
 *
 * The runtime runs main() (switching to its context) after the ISRs of a wake, for a turn of
 * --background-blocks basic blocks of the firmware's code (10,000 by default), or until
 * main() waits: for bus time (DEVICE_DELAY_US, SysCtl_delay) or at its first EINT. The
 * firmware is compiled with -fsanitize-coverage=trace-pc, so the compiler calls
 * __sanitizer_cov_trace_pc at the start of each of its basic blocks: the callback counts them
 * and, at the turn's end, switches back to the runtime from there, on main()'s own stack. The
 * turn is a count, not a time: where main() is cut depends on its code only, never on the
 * host's load (a CPU-time quantum lost one turn in ~30,000 on a loaded host: time the host
 * took from the thread still counted as its CPU time). HAL calls are the bench's (not instrumented): one in
 * progress finishes first, so the model is never seen half changed. INTM: inside
 * DINT .. EINT main() is not cut, and ISRs wait, as on the chip. One thread, two stacks: the
 * ISRs never run while main() runs, and no scheduler sits between them.
 *
 * The one loop the compiler does not instrument is a jump to itself (``for (;;) {}``,
 * driverlib examples' idle loop): a wall-clock timer signal probes for it (its handler reads
 * main()'s program counter) and main() gets no more turns; a loop of nothing but the callback
 * is seen by the callback. Background code takes no bus time: main() runs from where the
 * wake's ISRs end, at one instant. */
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
#define PROBE SIGUSR1 /* the idle probe (gdb: handle SIGUSR1 nostop noprint pass) */
#define PROBE_US 100.0 /* wall time between two probes of a turn */
#define UNBOUNDED UINT64_MAX

void hil_firmware_main(void); /* the firmware's own main(), renamed by the build */

static ucontext_t runtime_ctx, firmware_ctx;
static volatile sig_atomic_t in_firmware, in_api, dint;
static int done, parked, due;
static uint64_t blocks, budget; /* basic blocks main() ran in this turn, and its turn's */
static uint64_t turns, all_blocks; /* for the report */
static timer_t probe;
static char *stack;
atomic_llong hil_firmware_since; /* wall time main() was entered, for the watchdog; 0: out */

int hil_in_firmware(void) { return in_firmware; }

static void arm_probe(void)
{
    struct itimerspec in = {{0, 0}, {0, (long)(PROBE_US * 1e3)}};
    timer_settime(probe, 0, &in, NULL);
}

/* main() gives the CPU back to the runtime (it waits, or its turn is over); it goes on from
 * here at its next turn, whose count and probe start here, on its own stack */
static void rest(void)
{
    in_firmware = 0;
    swapcontext(&firmware_ctx, &runtime_ctx);
    blocks = 0;
    if (budget != UNBOUNDED) arm_probe();
}

/* main() is idle for ever: ``for (;;) {}`` (compiled to a jump to itself, with no callback),
 * or a loop of nothing but the callback (a call, then a jump back to it); nothing an ISR
 * changes can reach it, so it needs no more turns */
static int idle_forever;

int hil_background_live(void) { return !done && !parked && !idle_forever; }

static int jump_to_itself(const unsigned char *pc)
{
#if defined(__x86_64__)
    return (pc[0] == 0xEB && pc[1] == 0xFE) || /* jmp rel8 -2 */
           (pc[0] == 0xE9 && pc[1] == 0xFB && pc[2] == 0xFF && pc[3] == 0xFF && pc[4] == 0xFF);
#else
    (void)pc;
    return 0;
#endif
}

static int jump_to_the_call(const unsigned char *after_call)
{
#if defined(__x86_64__)
    return after_call[-5] == 0xE8 && after_call[0] == 0xEB && after_call[1] == 0xF9;
#else
    (void)after_call;
    return 0;
#endif
}

void __sanitizer_cov_trace_pc(void)
{
    if (!in_firmware || ++blocks < budget || dint || in_api) return;
    if (jump_to_the_call(__builtin_return_address(0))) idle_forever = 1;
    rest();
}

void hil_background_probe(int sig, siginfo_t *info, void *context)
{
    (void)sig;
    (void)info;
    char here;
    uintptr_t at = (uintptr_t)&here, base = (uintptr_t)stack; /* (as integers: the compiler
                                                                * may take objects unordered) */
    if (!in_firmware || at < base || at >= base + STACK_BYTES)
        return; /* a late one, fired as main() rested (the runtime disarms it after) */
#if defined(__x86_64__)
    const unsigned char *pc = (const unsigned char *)((const ucontext_t *)context)
                                  ->uc_mcontext.gregs[REG_RIP];
#else
    const unsigned char *pc = NULL;
#endif
    if (!in_api && pc && jump_to_itself(pc)) {
        idle_forever = 1;
        rest();
        return;
    }
    arm_probe(); /* it computes (the callback ends its turn), or is in a HAL or libc call */
}

int hil_api_enter(void) { return in_api++; }

void hil_api_leave(int *unused)
{
    (void)unused;
    --in_api;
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
    struct sigevent event = {.sigev_notify = SIGEV_THREAD_ID, .sigev_signo = PROBE};
    event._sigev_un._tid = gettid(); /* (newer glibc: sigev_notify_thread_id) */
    if (!stack || /* (the host's handler passes PROBE on: board_entry.h) */
        timer_create(CLOCK_MONOTONIC, &event, &probe) || getcontext(&firmware_ctx))
        hil_stop("cannot set up its background loop");
    firmware_ctx.uc_stack.ss_sp = stack;
    firmware_ctx.uc_stack.ss_size = STACK_BYTES;
    firmware_ctx.uc_link = NULL;
    sigaddset(&firmware_ctx.uc_sigmask, PROBE); /* INTM is set at reset */
    dint = 1;
    makecontext(&firmware_ctx, entry, 0);
}

/* Run main() until it rests: for ``turn`` basic blocks (UNBOUNDED: until it waits) */
static void run_firmware(uint64_t turn)
{
    budget = turn;
    atomic_store(&hil_firmware_since, hil_wall_us());
    in_firmware = 1;
    swapcontext(&runtime_ctx, &firmware_ctx);
    atomic_store(&hil_firmware_since, 0);
    turns++;
    all_blocks += blocks;
    static const struct itimerspec off;
    timer_settime(probe, 0, &off, NULL);
}

void hil_background_setup(void)
{
    run_firmware(UNBOUNDED); /* set-up: until its first EINT, a wait, or its end */
}

void hil_background_turn(int isrs_ran)
{
    /* after ISRs, at the end of its wait, or at any wake while it polls (a loop its turn
     * cut: what woke the board, a conversion's end, a frame, may be what it waits for) */
    int turn = (isrs_ran || due || hil_background_live()) && !done && !parked && !idle_forever;
    due = 0;
    if (!turn) return;
    if (!HIL_B->intm_enabled) {
        run_firmware(UNBOUNDED); /* still setting up (it waited for bus time): until EINT or
                                  * a wait */
        if (!HIL_B->intm_enabled || !hil_background_live()) return;
        /* it reached its EINT: its loop goes on from there, at this instant (ISRs flagged
         * meanwhile run first: the runtime dispatches them after this turn) */
    }
    if (hil_options.background_blocks > 0) run_firmware(hil_options.background_blocks);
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

void hil_background_poll(void) { rest(); }

static void mask_probe(int how)
{
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, PROBE);
    sigprocmask(how, &set, NULL);
}

bool Interrupt_enableMaster(void)
{
    bool was_disabled = dint;
    if (!in_firmware) return !HIL_B->intm_enabled; /* in an ISR: no nesting */
    if (!HIL_B->intm_enabled) {
        HIL_B->intm_enabled = 1;
        rest(); /* main() stops at its first EINT: the ISRs start from a known point */
    }
    dint = 0;
    mask_probe(SIG_UNBLOCK);
    if (blocks >= budget) rest(); /* its turn ended while interrupts were disabled */
    return was_disabled;
}

bool Interrupt_disableMaster(void)
{
    if (!in_firmware) return false;
    bool was = dint;
    dint = 1;
    mask_probe(SIG_BLOCK);
    return was;
}

void hil_background_report(FILE *out)
{
    const char *state = done ? "ended" : idle_forever ? "idle" : parked ? "waiting" : "polling";
    fprintf(out, "\"background\": {\"turns\": %llu, \"blocks\": %llu, \"state\": \"%s\"}",
            (unsigned long long)turns, (unsigned long long)all_blocks, state);
}
