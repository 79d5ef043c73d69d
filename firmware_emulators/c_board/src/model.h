/* The board model: one C2000 part's CPU (its interrupts, the cost of its ISRs, its three CPU
 * timers) and its CAN modules (32 message objects each). It exists once, for Python and C
 * firmware alike: a C board's runtime drives it (firmware_emulators/c_board/src/board.c), and
 * the Python HAL is its binding (firmware_emulators/hal/_model.c). What is around it — the
 * kernel link, the ISR bodies, the outputs that are not frames — it reaches through its node's
 * operations, so neither side knows the other. */
#ifndef HIL_MODEL_H
#define HIL_MODEL_H

#include <stddef.h>
#include <stdint.h>

#define NS_PER_S 1000000000LL
#define NO_WAKE (-1LL)
#define MAX_EVENTS 256
#define MAX_SOURCES 48 /* every vector of model_cpu.c's table once, at most */
#define N_OBJECTS 32
#define N_MODULES 2
#define N_TIMERS 3
#define MAX_ISR_OUTPUTS 512

/* the kernel protocol's record flags (bench/bus/protocol.py) */
#define FLAG_EXTENDED 0x01
#define FLAG_REMOTE 0x02
#define FLAG_ERROR 0x04
#define FLAG_OWN 0x08
#define FLAG_ABORT 0x10
#define FILTER_STD 1
#define FILTER_EXT 2
#define FILTER_WAKE 0x80
/* what the kernel's port of a CAN module does beside filtering (the FILTER packet's flags,
 * bench/bus/protocol.py): it acknowledges its own frames too (external loopback), none
 * (silent mode: listen only; internal loopback: deaf to the line), or its frames are sent
 * once (one-shot: one that fails or loses arbitration is dropped, confirmed as aborted) */
enum { PORT_SELF_ACK = 0x08, PORT_SILENT = 0x10, PORT_ONE_SHOT = 0x20 };

typedef struct Board Board;

/* a peripheral's TX and RX interrupt lines to the PIE, and its pending wake
 * (model_int_lines.c) */
#define LINE_TX 1
#define LINE_RX 2
typedef struct {
    int lines;      /* LINE_TX | LINE_RX: high now */
    uint32_t gen;   /* its pending wake's (older ones are stale) */
    int pending;    /* a wake is pending, at pending_at */
    int64_t pending_at;
} IntLines;

/* SPI (model_spi.c): masters with devices on their chip selects */
#define N_SPI 3
#define SPI_SELECTS 4
enum { DEVICE_NONE, DEVICE_ENCODER, DEVICE_HOST };
enum { ENCODER_OK, ENCODER_STUCK, ENCODER_PARITY, ENCODER_MAGNET, ENCODER_CORDIC };
#define ENCODER_FRAME_BITS 18

typedef struct {
    int kind;
    int source;        /* an encoder's angle (ops->value), a host device's number */
    int zero_counts;   /* an encoder's reading at 0 deg */
    int fault;         /* ENCODER_OK ... */
    uint32_t last;     /* its last frame */
    uint32_t frame;    /* the frame on its way out, and how many of its bits have gone */
    int pos;
} SpiDevice;

/* ADC (model_adc.c): 12-bit converters, 0..3.0 V, with start-of-conversion slots (SOCs) */
#define N_ADC 4
#define ADC_SOCS 16
#define ADC_CHANNELS 24 /* (the Python HAL's one ADC numbers the F28379D's 24 inputs) */
#define ADC_VREF 3.0
#define ADC_FULL_SCALE 4095
#define ADC_CONVERSION_CYCLES 44 /* after its sample window: 11 ADC clocks at SYSCLK / 4 */
enum { ADC_TRIGGER_SOFTWARE = 0, ADC_TRIGGER_TIMER0 = 1, ADC_TRIGGER_TIMER1, ADC_TRIGGER_TIMER2 };
enum { ADC_FAULT_NONE, ADC_FAULT_OPEN, ADC_FAULT_SHORT, ADC_FAULT_STUCK, ADC_FAULT_DRIFT };

typedef struct {
    int channel, trigger;
    uint32_t window; /* sample window, SYSCLK cycles */
    uint16_t result;
} AdcSoc;

typedef struct {
    int source[ADC_CHANNELS]; /* the input each channel reads (ops->value); -1: none */
    AdcSoc soc[ADC_SOCS];
    int int_soc[4], int_enabled[4], int_flag[4], int_overflow[4];
    int64_t busy_until; /* its conversions run one after the other */
    uint64_t conversions;
    /* input faults: mode, drift V/s and since when */
    int fault[ADC_CHANNELS];
    double fault_rate[ADC_CHANNELS];
    int64_t fault_since[ADC_CHANNELS];
    uint16_t last[ADC_CHANNELS]; /* a channel's last code (stuck) */
} AdcModule;

/* its FIFOs (model_spi_fifo.c): 16 words each way; interrupt flags as driverlib's SPI_INT_* */
#define SPI_FIFO 16
#define SPI_RX_OVERRUN 0x01
#define SPI_RX_DATA_TX_EMPTY 0x02
#define SPI_RXFF 0x04
#define SPI_RXFF_OVERFLOW 0x08
#define SPI_TXFF 0x10

typedef struct {
    int64_t bit_rate;
    int width; /* bits a word */
    SpiDevice device[SPI_SELECTS];
    uint16_t received;
    int fifo, loopback;
    /* the words written and not yet received: in the transmit FIFO or the shifter, each with
     * its start and end on the wire (start -1: written in the running ISR, it starts at its
     * end); the word itself (the loopback receives it) */
    int64_t start[SPI_FIFO + 1], end[SPI_FIFO + 1];
    uint16_t out[SPI_FIFO + 1];
    int n_way;
    int64_t shift_free; /* when the shifter is free */
    uint16_t rx[SPI_FIFO];
    int rx_head, rx_n;
    int int_enable, flags;          /* SPI_RX_OVERRUN .. SPI_TXFF */
    int tx_int_level, rx_int_level; /* TXFFIL, RXFFIL */
    IntLines ints;                  /* its interrupt lines, and its pending EV_SPI */
} SpiModule;

/* SCI (model_sci.c): UARTs, 8N1, with the 16-level FIFOs of the C2000 parts, on the kernel's
 * serial links */
#define N_SCI 4
#define SCI_FIFO 16

/* its interrupt flags and enables, driverlib's SCI_INT_* values */
#define SCI_RXERR 0x01
#define SCI_RXRDY 0x02
#define SCI_TXRDY 0x04
#define SCI_TXFF 0x08
#define SCI_RXFF 0x10
#define SCI_FE 0x20
#define SCI_OE 0x40

typedef struct {
    int attached, line; /* the link's index (the kernel's, or the binding's; loopback only:
                         * a line of its own, below -1) */
    int64_t link_baud, baud, byte_ns; /* what the link runs at; what the SCI is set to */
    int depth;              /* its transmit FIFO's: 16, or 1 with the FIFOs disabled */
    int unreleased;         /* bytes written in the running ISR: they leave at its end */
    int64_t ends[SCI_FIFO]; /* the stop-bit end of each byte released and not yet gone */
    uint8_t sent[SCI_FIFO]; /* ...and the byte (the loopback receives it then) */
    int n_ends;
    int64_t wire_free; /* when its transmit wire is free (the link's timing) */
    uint8_t rx[SCI_FIFO];
    int rx_head, rx_n;
    uint64_t received, overruns, framing_errors;
    int loopback;                 /* its transmitter wired to its receiver, not to the link */
    int autobaud; /* SCI_lockAutobaud waits: no byte is received until an 'A' or 'a' */
    int int_enable, flags;        /* SCI_* interrupt enables; TXFF / RXFF / RXERR latched */
    int tx_int_level, rx_int_level; /* the FIFO interrupt levels (TXFFIL, RXFFIL) */
    IntLines ints;                /* its interrupt lines, and its pending EV_SCI */
    uint64_t framing_seen, overruns_seen; /* the counts at the last software reset */
} SciModule;

typedef struct Source {
    uint32_t number;  /* driverlib's INT_TIMER0 ... (group << 8 | channel): lower runs first */
    const char *name; /* the handler's, for reports and crash lines */
    void *body;       /* the handler: a C function, or the binding's callable */
    int enabled, flag, auto_ack; /* auto_ack: the Python HAL has no PIE to acknowledge */
    int64_t trigger, period_ns;  /* period: its timer's, for overruns (0: none) */
    int64_t ready;               /* the earliest it may start: its trigger, or when the vector
                                  * was enabled or its group acknowledged while it waited */
    uint32_t cycles;             /* declared cost of one run */
    uint64_t runs, overruns, lost;
    int64_t worst_ns;
} Source;

typedef struct {
    void (*send)(Board *b, int line, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                 const uint8_t *data);
    /* its receive filters, whether its frames' confirmations must wake it, and its port's
     * PORT_* flags */
    void (*filters)(Board *b, int line, const uint32_t (*entries)[3], int n, int wake_on_tx,
                    int port_flags);
    int (*run_isr)(Board *b, Source *s, uint64_t *cycles); /* its body; 0, or -1: failed */
    void (*isr_ended)(Board *b, Source *s, int64_t end);   /* may be NULL */
    void (*triggered)(Board *b, Source *s);  /* a timer's trigger (ADC starts); may be NULL */
    void (*background)(Board *b);            /* a background delay ended; may be NULL */
    double (*value)(Board *b, int source);   /* an encoder's angle now (deg) */
} NodeOps;

typedef struct { int64_t t; uint64_t seq; int kind, arg; uint32_t gen; } Event;
/* (a fault at an instant comes first: it applies to everything the board does then) */
enum { EV_FAULT, EV_TIMER, EV_DISPATCH, EV_BACKGROUND, EV_ADC, EV_LOOP, EV_SCI, EV_SPI };

/* The faults a board injects inside itself (firmware_emulators/boards/faults.py says what each
 * does): on its CAN modules, and on the protected frames it sends (model_e2e.c). */
enum { FAULT_SILENT, FAULT_DELAY, FAULT_BAD_CRC, FAULT_BAD_COUNTER, FAULT_STALE, FAULT_ENCODER,
       FAULT_ADC, N_FAULTS };
extern const char *const HIL_FAULT_NAMES[N_FAULTS]; /* the fault language's kinds */
int hil_fault_kind(const char *name);                /* -1: not one of the model's */
#define MAX_PLANNED 64
#define MAX_PROTECTED 128

/* A message whose frames carry an AliveCounter and a checksum (docs/dbc-conventions.md), as
 * its DBC lays it out; and what the E2E faults have done to its frames so far. */
typedef struct {
    int module;
    uint32_t id;
    int checksum;       /* its byte, -1: none */
    int8_t counter[4];  /* the payload bit (byte * 8 + bit) of each counter bit, LSB first */
    int has_counter;
    uint8_t offset;     /* the counter sent less the firmware's (bad-counter moved it) */
    uint8_t last;       /* the counter last sent */
    int counting;       /* bad-counter was on at its last frame */
    uint8_t frozen[8];  /* stale: the payload of the fault's first frame */
    int frozen_valid;
} Protected;

typedef struct {
    uint32_t prd;
    uint16_t tddr;
    int registers; /* its period is PRD and TDDR's (driverlib), not a given one (Python) */
    int running, tie, tif;
    uint32_t gen;
    int64_t next, period_ns, remaining_ns;
    Source *source;
} CpuTimer;

typedef struct {
    int used, tx, ext, use_mask, txie, rxie, overwrite_protect;
    int rmten; /* a transmit object that answers a remote frame of its identifier (RmtEn) */
    uint32_t id, mask;
    uint16_t len;
    uint8_t data[8];
    int newdat, msglst, intpnd;
    uint32_t rx_id; /* what was received: its identifier, kind and end */
    int rx_ext;
    int64_t rx_t;
    int pending;     /* a frame requested and not yet confirmed */
    int held;        /* data written while it was pending: sent once it is confirmed */
    int64_t held_at; /* ...and not before its request takes effect */
    uint64_t received, transmitted, overruns;
} MsgObject;

typedef struct { int64_t t; int state, tec, rec; } ErrorEntry;

/* test modes (driverlib's CAN_TEST_* values): external loopback (its frames go on the line
 * and come back to its own objects; it acknowledges them itself), internal loopback (they
 * only come back, on an internal wire at the line's bit rate; the line is not heard) and
 * silent mode (it receives, and sends nothing: no frame, no acknowledge); silent and internal
 * loopback together are a module that only talks to itself */
#define CAN_TEST_MODE_SILENT 0x0008
#define CAN_TEST_MODE_LBACK 0x0010
#define CAN_TEST_MODE_EXL 0x0100
#define CAN_LOOP_FRAMES 32
typedef struct { int64_t end; uint32_t id; uint8_t flags, dlc, data[8]; int used; } LoopFrame;

typedef struct {
    int attached, line, started;
    uint32_t int_enable, global_enable, global_flag, es; /* global_flag: CANINT0 / 1 bits */
    uint32_t mux; /* bit n - 1: object n interrupts on line 1 (CAN_setInterruptMux) */
    int status_int, filters_dirty;
    int wake_on_tx; /* what the node was last told: confirmations wake it (-1: not yet) */
    int wake_on_all_rx; /* what the node was last told: every frame received wakes it */
    int tec, rec, state; /* state: 0 active, 1 passive, 2 bus-off */
    MsgObject obj[N_OBJECTS + 1];
    int awaiting[2 * N_OBJECTS]; /* objects with a frame on its way, in request order */
    int n_awaiting;
    int silenced;     /* fault: requests go nowhere (counted) */
    int one_shot;     /* CAN_disableRetry: a frame gets one attempt */
    int64_t delay_ns; /* fault: frames leave this much after their ISR */
    uint64_t dropped, aborted, busy, suppressed;
    uint64_t ids_cut; /* identifiers set up wider than the frame's: the chip's bits kept */
    int test_mode;      /* CAN_TEST_MODE_* */
    int64_t bitrate;    /* its line's (for the internal loop) */
    int64_t loop_free;  /* when the internal loop's wire is free */
    LoopFrame loop[CAN_LOOP_FRAMES];
    ErrorEntry *history;
    size_t n_history, cap_history;
} CanModule;

/* a board's seeded noise (model_random.c): CPython's Mersenne Twister and Gaussian */
#define HIL_MT_N 624
typedef struct {
    uint32_t mt[HIL_MT_N];
    int index, has_next;
    double next; /* the Gaussian pair's second value */
} HilRandom;

void hil_random_seed(HilRandom *r, const uint32_t *key, size_t n); /* random.seed(int) */
uint32_t hil_random_u32(HilRandom *r);
double hil_random_double(HilRandom *r);                     /* random.random() */
double hil_random_gauss(HilRandom *r, double mu, double sigma); /* random.gauss() */

struct Board {
    const NodeOps *ops;
    void *ctx;
    const char *part;
    int64_t clock_hz;
    int search_high_first; /* eCAN: receive objects searched from 32 down */
    int64_t now, busy_until, busy_ns;
    int64_t isr_start; /* the running ISR's start */
    int dispatching;   /* hil_dispatch's loop runs, or main() has its turn: ISRs wait */
    int intm_enabled, failed;
    uint16_t pie_blocked; /* groups interrupted and not yet acknowledged */
    CpuTimer timer[N_TIMERS];
    CanModule can[N_MODULES];
    Source sources[MAX_SOURCES];
    int n_sources;
    uint64_t charged, skipped_periods;
    int in_isr;
    int background_live; /* main() may poll (its runtime says): every confirmation wakes it */
    Source *current;
    struct { int line; uint32_t id; uint8_t flags, dlc, data[8]; int64_t delay; }
        outputs[MAX_ISR_OUTPUTS];
    int n_outputs;
    Event heap[MAX_EVENTS];
    int n_events;
    uint64_t seq;
    int fault_on[N_FAULTS];
    int e2e_touched; /* an E2E fault has been on: its frames are rewritten from then on */
    int64_t counter_step; /* bad-counter: what the counter advances by */
    struct { int kind, on; int64_t param; } planned[MAX_PLANNED];
    int n_planned;
    Protected protected[MAX_PROTECTED];
    int n_protected;
    SpiModule spi[N_SPI];
    AdcModule adc[N_ADC];
    SciModule sci[N_SCI];
    HilRandom rng;      /* the board's noise, seeded from the run's seed and its name */
    double adc_noise_v; /* its ADC inputs' noise, volts rms (0: none) */
};

void hil_board_init(Board *b, const NodeOps *ops, void *ctx, const char *part,
                    int64_t clock_hz, int search_high_first);
int64_t hil_cycles_to_ns(const Board *b, uint64_t cycles);

/* events (model_cpu.c) */
void hil_schedule(Board *b, int64_t t, int kind, int arg, uint32_t gen);
int64_t hil_next_event(const Board *b);
void hil_run_events(Board *b, int64_t now); /* every event due by ``now``, at ``now`` */

/* interrupts */
Source *hil_source(Board *b, uint32_t number); /* NULL: not one of the part's */
void hil_raise(Board *b, Source *s);
void hil_dispatch(Board *b);
void hil_flags_ready_now(Board *b); /* what waits in its flag may start now at the earliest */
double hil_cpu_load(const Board *b);

/* CPU timers */
void hil_timer_start(Board *b, int index, int64_t first); /* its period set before */
int64_t hil_timer_register_period(const Board *b, const CpuTimer *t);
void hil_timer_stop(Board *b, int index);
void hil_timer_resume(Board *b, int index);

/* outputs: a record now, or at the end of the running ISR (plus ``delay``) */
void hil_emit(Board *b, int line, int64_t delay, uint32_t id, uint8_t flags, uint8_t dlc,
              const uint8_t *data);

/* CAN (model_can.c); module m 0..1, object n 1..32 */
void hil_can_attach(Board *b, int m, int line);
void hil_can_reset(Board *b, int m);
void hil_can_setup(Board *b, int m, int n, int tx, uint32_t id, int ext, uint32_t mask,
                   int use_mask, int txie, int rxie, int overwrite_protect, uint16_t len);
int hil_can_request(Board *b, int m, int n, const uint8_t *data, int len, int hold);
/* its transmit request: a transmit object sends its data, a receive object a remote frame */
void hil_can_request_again(Board *b, int m, int n);
void hil_can_abort(Board *b, int m, int n);
void hil_can_clear(Board *b, int m, int n); /* invalidated, a pending request withdrawn */
int hil_can_take(Board *b, int m, int n); /* 1 if it held unread data; clears it */
void hil_can_record(Board *b, int line, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                    const uint8_t *data);
void hil_can_flush_filters(Board *b);
int hil_can_shares_line(const Board *b, int m); /* CAN-A and CAN-B on one line */
uint32_t hil_can_line_id(const CanModule *mod, int line); /* INT0ID, INT1ID */
void hil_can_update_line(Board *b, int m);
void hil_can_isr_ended(Board *b, int64_t end);
int hil_can_of_line(const Board *b, int line); /* its module; -1: not a CAN module's line */
void hil_can_test_mode(Board *b, int m, int mode);
void hil_can_loop(Board *b, int m, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                  const uint8_t *data);   /* a frame onto the internal loop */
void hil_can_looped(Board *b, int arg);  /* an EV_LOOP: its frame's EOF ended */

/* SPI (model_spi.c); module k 0..2, chip select cs 0..3 */
void hil_spi_config(Board *b, int k, int64_t bit_rate, int width);
void hil_spi_attach(Board *b, int k, int cs, int kind, int source, int zero_counts);
/* one word of ``width`` bits out and in (MSB first), its time charged to the running code */
uint16_t hil_spi_word(Board *b, int k, int cs, int width);
uint32_t hil_encoder_frame(Board *b, SpiDevice *d); /* the frame it latches now */
/* an encoder's next frame for ``angle`` (deg), from its calibration, fault and last frame */
uint32_t hil_encoder_next(double angle, int zero_counts, int fault, uint32_t last);
uint32_t hil_encoder_encode(uint32_t counts, uint32_t status);
void hil_spi_charge(Board *b, int k, int bits); /* what ``bits`` at the master's rate cost */
void hil_encoder_fault(Board *b, int64_t param);     /* (cs + 1) * 16 + fault; cs -1: all */
uint16_t hil_spi_clock(Board *b, int k, int cs, int width); /* a word in, nothing charged */
/* its FIFOs (model_spi_fifo.c): on, reset, a word written (0: the FIFO was full, it is
 * lost), one read (0: empty), the levels, the interrupts, an EV_SPI, an ISR's end */
void hil_lines_set(Board *b, IntLines *l, int lines, uint32_t tx_vector, uint32_t rx_vector);
void hil_lines_wake(Board *b, IntLines *l, int kind, int k, int64_t t); /* unless sooner */
int hil_lines_woken(IntLines *l, uint32_t gen); /* 1: the latest wake asked for */
void hil_spi_init(Board *b);
void hil_spi_fifo(Board *b, int k, int on);
void hil_spi_fifo_reset(Board *b, int k, int tx, int rx);
int hil_spi_push(Board *b, int k, uint16_t word);
int hil_spi_pop(Board *b, int k, uint16_t *word);
int hil_spi_tx_level(Board *b, int k);
int hil_spi_rx_level(Board *b, int k);
int64_t hil_spi_tx_room_at(Board *b, int k); /* when the transmit FIFO has room */
int64_t hil_spi_rx_word_at(Board *b, int k); /* when a word is there to read; NO_WAKE: none */
void hil_spi_loopback(Board *b, int k, int on);
void hil_spi_interrupts(Board *b, int k, int enable);
void hil_spi_int_levels(Board *b, int k, int tx, int rx);
void hil_spi_clear(Board *b, int k, int flags);
int hil_spi_status(Board *b, int k);
void hil_spi_event(Board *b, int k, uint32_t gen);
void hil_spi_isr_ended(Board *b, int64_t end);

/* ADC (model_adc.c); module k 0..3, SOC 0..15, channel 0..23 */
void hil_adc_init(Board *b);
int hil_adc_code(double volts);  /* the 12-bit code of a voltage (noise not included) */
/* the code of a conversion of ``volts`` with the noise of ``noise_v`` volts rms drawn from
 * ``r`` (none drawn when it is 0): a C board's conversions and a Python board's (hal/adc.py) */
int hil_adc_noisy_code(HilRandom *r, double volts, double noise_v);
/* the voltage a channel's input fault makes of ``volts`` now; NaN: stuck (keep its code) */
double hil_adc_faulty(Board *b, int k, int channel, double volts);
double hil_adc_fault_volts(int mode, double rate, int64_t since, int64_t now, double volts);
void hil_adc_set_fault(Board *b, int k, int channel, int mode, double rate);
void hil_adc_setup_soc(Board *b, int k, int soc, int trigger, int channel, uint32_t window);
void hil_adc_force(Board *b, int k, uint16_t socs); /* a software start of these SOCs */
void hil_adc_timer(Board *b, int timer);            /* CPU timer ``timer`` expired */
void hil_adc_done(Board *b, int arg);               /* an EV_ADC: a conversion ended */

/* SCI (model_sci.c); module k 0..3. The transmit FIFO's level is the link's timing: a byte
 * leaves at its writer's ISR end (or now) and takes 10 bit times after the one before it */
void hil_sci_init(Board *b); /* every module as at reset, on no link */
void hil_sci_attach(Board *b, int k, int line, int64_t link_baud);
void hil_sci_config(Board *b, int k, int64_t baud);
int hil_sci_write(Board *b, int k, const uint8_t *data, int n); /* how many fitted */
int hil_sci_tx_level(Board *b, int k);
int64_t hil_sci_room_at(Board *b, int k); /* when the transmit FIFO has room again */
int hil_sci_read(Board *b, int k, uint8_t *out, int limit);
void hil_sci_byte(Board *b, int k, uint8_t byte); /* one received (its stop bit ended) */
int hil_sci_of_line(const Board *b, int line);    /* its module; -1: not an SCI's link */
void hil_sci_released(Board *b, int k, int64_t t, int n, const uint8_t *data, int from_isr);
void hil_sci_reset_rx(Board *b, int k); /* its receive FIFO emptied */
void hil_sci_set_depth(Board *b, int k, int depth);
/* its interrupts (model_sci_int.c): TXFF when the transmit FIFO holds no more than its level,
 * RXFF when the receive FIFO holds at least its; TXRDY / RXRDY without the FIFOs; RXERR */
void hil_sci_loopback(Board *b, int k, int on);
void hil_sci_interrupts(Board *b, int k, int enable); /* the SCI_* enables */
void hil_sci_int_levels(Board *b, int k, int tx, int rx);
void hil_sci_clear(Board *b, int k, int flags);
int hil_sci_status(Board *b, int k); /* the SCI_* flags now */
void hil_sci_update(Board *b, int k); /* after any change: flags, pulses, the next EV_SCI */
void hil_sci_event(Board *b, int k, uint32_t gen);

/* faults (model_e2e.c): one now, or planned at a bus time; param: delay ns, counter step */
void hil_fault_set(Board *b, int kind, int on, int64_t param);
void hil_fault_at(Board *b, int64_t t, int kind, int on, int64_t param);
void hil_fault_planned(Board *b, int index); /* its event came */
void hil_protect(Board *b, int m, uint32_t id, int checksum, const int8_t counter[4]);
/* what a protected frame carries under the E2E faults on now (data rewritten in place) */
void hil_e2e_apply(Board *b, int m, uint32_t id, uint8_t *data, int len);

#endif
