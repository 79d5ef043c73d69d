/* driverlib's calls for the CPU: interrupts, CPU timers, GPIO, the delay and the device's
 * set-up, on the board model's CPU (model_cpu.c). The CAN module's are in api_can.c. */
#include <ctype.h>
#include <math.h>
#include <string.h>

#include "device.h"
#include "options.h"
#include "runtime.h"

/* --- interrupts --- */

/* the PIE as at reset: every vector disabled, every flag clear */
void Interrupt_initModule(void)
{
    HIL_API;
    for (int i = 0; i < HIL_B->n_sources; i++)
        HIL_B->sources[i].enabled = HIL_B->sources[i].flag = 0;
}
void Interrupt_initVectorTable(void) { HIL_API; }

static Source *vector(uint32_t number, const HilSite *site)
{
    Source *s = hil_source(HIL_B, number);
    if (!s) hil_site_stop(site, "interrupt 0x%04X: the bench's %s has no such interrupt",
                          (unsigned)number, HIL_B->part);
    return s;
}

static const char *handler_name(const char *text)
{
    while (*text == '&' || *text == ' ' || *text == '(') text++;
    size_t n = strcspn(text, " )");
    return strndup(text, n);
}

void hil_Interrupt_register(HilSite site, uint32_t interruptNumber, void (*handler)(void),
                            const char *name)
{
    HIL_API;
    Source *s = vector(interruptNumber, &site);
    if (!handler) hil_site_stop(&site, "a NULL handler for interrupt 0x%04X",
                                (unsigned)interruptNumber);
    s->body = (void *)handler;
    s->name = handler_name(name);
    s->cycles = hil_isr_cycles(s->name);
}

void Interrupt_unregister(uint32_t interruptNumber)
{
    HIL_API;
    Source *s = hil_source(HIL_B, interruptNumber);
    if (s) s->body = NULL;
}

void hil_Interrupt_enable(HilSite site, uint32_t interruptNumber)
{
    HIL_API;
    Source *s = vector(interruptNumber, &site);
    if (!s->enabled) hil_flags_ready_now(HIL_B); /* (its flag may be set: it runs from now) */
    s->enabled = 1;
}

void hil_Interrupt_disable(HilSite site, uint32_t interruptNumber)
{
    HIL_API;
    vector(interruptNumber, &site)->enabled = 0;
}

void Interrupt_clearACKGroup(uint16_t group)
{
    HIL_API;
    if (HIL_B->pie_blocked & group) hil_flags_ready_now(HIL_B);
    HIL_B->pie_blocked &= (uint16_t)~group;
}

void hil_estop0(HilSite site)
{
    hil_site_stop(&site, "the firmware executed ESTOP0 (a debugger would halt the CPU here)");
}

/* (the C28x instructions TI's sources write inline, by what they do here) */
void hil_asm(HilSite site, const char *text)
{
    char op[32] = {0};
    size_t n = 0;
    for (const char *c = text; *c && n + 1 < sizeof op; c++)
        if (*c != ' ' && *c != '\t') op[n++] = (char)toupper((unsigned char)*c);
    if (!op[0]) return; /* (asm(""): nothing, as for the host's compiler) */
    if (!strcmp(op, "ESTOP0")) hil_estop0(site);
    else if (!strcmp(op, "CLRCINTM")) (void)Interrupt_enableMaster();
    else if (!strcmp(op, "SETCINTM")) (void)Interrupt_disableMaster();
    else if (strcmp(op, "NOP") && strcmp(op, "EALLOW") && strcmp(op, "EDIS") &&
             strcmp(op, "CLRCDBGM") && strcmp(op, "SETCDBGM"))
        hil_site_stop(&site, "\"%s\": C28x assembly does not run on the host (ESTOP0, NOP, "
                      "EALLOW, EDIS and clrc/setc INTM, DBGM do)", text);
}

/* device.c's watch variables, which TI's examples count in */
uint32_t Example_PassCount, Example_Fail;

/* --- CPU timers --- */

static CpuTimer *timer(uint32_t base, const HilSite *site, int *index)
{
    static const uint32_t BASES[N_TIMERS] = {CPUTIMER0_BASE, CPUTIMER1_BASE, CPUTIMER2_BASE};
    for (int i = 0; i < N_TIMERS; i++)
        if (BASES[i] == base) {
            if (index) *index = i;
            HIL_B->timer[i].registers = 1;
            return &HIL_B->timer[i];
        }
    hil_site_stop(site, "base 0x%X is not a CPU timer (CPUTIMER0_BASE, 1, 2)", (unsigned)base);
}

void hil_CPUTimer_setPeriod(HilSite site, uint32_t base, uint32_t periodCount)
{
    HIL_API;
    timer(base, &site, NULL)->prd = periodCount; /* the counter reloads it at zero */
}

void hil_CPUTimer_setPreScaler(HilSite site, uint32_t base, uint16_t prescaler)
{
    HIL_API;
    timer(base, &site, NULL)->tddr = prescaler;
}

void hil_CPUTimer_op(HilSite site, uint32_t base, int op)
{
    HIL_API;
    int index;
    CpuTimer *t = timer(base, &site, &index);
    Board *b = HIL_B;
    switch (op) {
    case 0: t->tie = 1; break;
    case 1: t->tie = 0; break;
    case 2: /* reload, then run */
        hil_timer_start(b, index, b->now + hil_timer_register_period(b, t));
        break;
    case 3: hil_timer_stop(b, index); break; /* the counter holds what is left */
    case 4: /* reload: the count starts again from PRD */
        if (t->running) hil_timer_start(b, index, b->now + hil_timer_register_period(b, t));
        else t->remaining_ns = 0;
        break;
    case 5: t->tif = 0; break;
    case 6: hil_timer_resume(b, index); break; /* run on from where it stopped */
    }
}

bool hil_CPUTimer_getTimerOverflowStatus(HilSite site, uint32_t base)
{
    HIL_API;
    return timer(base, &site, NULL)->tif != 0;
}

uint32_t hil_CPUTimer_getTimerCount(HilSite site, uint32_t base)
{
    HIL_API;
    CpuTimer *t = timer(base, &site, NULL);
    if (!t->running) return t->prd;
    int64_t started = t->next - t->period_ns; /* the last reload */
    __int128 cycles = (__int128)(HIL_B->now - started) * HIL_B->clock_hz / NS_PER_S;
    uint64_t ticks = (uint64_t)(cycles / ((int64_t)t->tddr + 1));
    return t->prd - (uint32_t)(ticks % ((uint64_t)t->prd + 1));
}

void hil_CPUTimer_setEmulationMode(HilSite site, uint32_t base, CPUTimer_EmulationMode mode)
{
    HIL_API;
    (void)mode; /* no debugger halts the emulated CPU's timers */
    timer(base, &site, NULL);
}

/* --- GPIO --- */

static uint8_t *pin(uint32_t number, const HilSite *site)
{
    if (number >= (uint32_t)hil_options.gpio_pins)
        hil_site_stop(site, "GPIO %u: the %s has GPIO 0..%d", (unsigned)number, HIL_B->part,
                      hil_options.gpio_pins - 1);
    return &hil_rt.gpio[number];
}

void hil_GPIO_writePin(HilSite site, uint32_t p, uint32_t outVal)
{
    HIL_API;
    *pin(p, &site) = outVal != 0;
}

uint32_t hil_GPIO_readPin(HilSite site, uint32_t p)
{
    HIL_API;
    return *pin(p, &site);
}

void hil_GPIO_togglePin(HilSite site, uint32_t p)
{
    HIL_API;
    uint8_t *level = pin(p, &site);
    *level = !*level;
}

void hil_GPIO_setDirectionMode(HilSite site, uint32_t p, GPIO_Direction pinIO)
{
    HIL_API;
    (void)pinIO;
    pin(p, &site);
}

void hil_GPIO_setPadConfig(HilSite site, uint32_t p, uint32_t pinType)
{
    HIL_API;
    (void)pinType;
    pin(p, &site);
}

void hil_GPIO_setQualificationMode(HilSite site, uint32_t p, GPIO_QualificationMode mode)
{
    HIL_API;
    (void)mode;
    pin(p, &site);
}

void hil_GPIO_setMasterCore(HilSite site, uint32_t p, GPIO_CoreSelect core)
{
    HIL_API;
    (void)core;
    pin(p, &site);
}

void GPIO_setPinConfig(uint32_t pinConfig) { (void)pinConfig; }

/* --- the device, the clocks, the delay --- */

void Device_init(void) {}
void Device_initGPIO(void) {}
void Device_enableAllPeripherals(void) {}
void SysCtl_enablePeripheral(SysCtl_PeripheralPCLOCKCR peripheral) { (void)peripheral; }
void SysCtl_disablePeripheral(SysCtl_PeripheralPCLOCKCR peripheral) { (void)peripheral; }
void SysCtl_disableWatchdog(void) {}
void SysCtl_enableWatchdog(void) {}
void SysCtl_serviceWatchdog(void) {}

static void delay_cycles(uint64_t cycles)
{
    if (hil_on_runtime_thread()) { /* in an ISR: it spins, and the ISR takes longer */
        HIL_B->charged += cycles;
        return;
    }
    hil_background_wait(HIL_B->now + hil_cycles_to_ns(HIL_B, cycles));
}

void SysCtl_delay(uint32_t count) { HIL_API; delay_cycles(5ull * count); }

void hil_delay_us(double us)
{
    HIL_API;
    if (!(us >= 0)) return;
    delay_cycles((uint64_t)ceil(us * (double)HIL_B->clock_hz / 1e6));
}

void HIL_chargeCycles(uint32_t cycles) { HIL_B->charged += cycles; }
uint64_t HIL_getBusTimeNs(void) { return (uint64_t)HIL_B->now; }
