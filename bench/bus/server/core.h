/* The kernel's native core: what its C files share (bench/bus/server/_core.c is the module).
 *
 * A Frame and a Line are bench/bus/server/_line.c; the delivery of what a line carries to the
 * participants, and the kernel's instants that only its lines take part in, are
 * bench/bus/server/_delivery.c; the bus log's BLF objects are bench/bus/server/_blf.c; a participant's frames taken in,
 * bench/bus/server/_accept.c; I/O signals' updates, bench/bus/server/_signals.c. */

#ifndef BENCH_CORE_H
#define BENCH_CORE_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>

#include "../wire_bits.h"

#define NS_PER_S 1000000000LL
#define BUCKET_NS 10000000LL
#define N_WINDOWS 2

typedef struct {
    PyObject_HEAD
    long long can_id;
    int flags;
    int dlc;
    PyObject *data;
    char extended;
    char remote;
    long long release;
    PyObject *sender;
    PyObject *sender_name;
    long long seq;
    long long key;
    int bits;
    long long start;
    long long end;
    PyObject *port;  /* the sender's kernel port (error counters, bus-off hold), or None */
    PyObject *error; /* None, or ERROR_ACK / ERROR_BIT once the frame is destroyed */
} FrameObject;

typedef struct {
    long long t; /* release (or retry) time in the future heap, arbitration key when ready */
    PyObject *name;
    long long seq;
    FrameObject *frame;
} Entry;

typedef struct {
    Entry *items;
    Py_ssize_t n, cap;
} Heap;

typedef struct {
    int size;
    long long *ring; /* the last ``size`` buckets, oldest at ``head`` once full */
    int count, head;
    long long total, best;
    int full;
} Peak;

typedef struct {
    PyObject_HEAD
    PyObject *name;
    long long bitrate;
    int index;
    long long intermission_ns;
    PyObject *current; /* the Frame on the wire, or None */
    long long idle_at;
    long long accepted; /* frames submitted: each ends on the wire or is still queued */
    Heap ready, future;
    /* statistics */
    long long frames, error_frames, bits, occupied_ns;
    PyObject *per_sender, *max_queue_delay_ns, *max_response_ns;
    long long last_start, last_end; /* the latest frame's start and end of its hold */
    long long final;                /* buckets below this index are final */
    long long *open;                /* occupied ns of buckets final, final + 1, ... */
    Py_ssize_t n_open, cap_open;
    Peak peaks[N_WINDOWS];
    int one_shot_any; /* a port on it is one-shot: its frames that lose arbitration are lost */
    PyObject *lost;   /* ...and those of the last arbitration (a list), to confirm as aborted */
} LineObject;

typedef struct {
    PyObject_HEAD
    PyObject *objects; /* a bytearray: the BLF objects not yet written */
    long long count;   /* objects made */
    long long last_ns; /* the bus time of the latest, -1 before the first */
} BlfObjectsObject;

typedef struct {
    long long at;
    PyObject *name; /* the publisher's */
    long long seq;
    long long index;
    unsigned char value[8];
} SignalDue;

typedef struct {
    PyObject_HEAD
    PyObject *undelivered; /* the kernel's set of observers with records to send */
    PyObject *names, *subscribers, *publishers; /* per signal: name, list, set */
    SignalDue *due;
    Py_ssize_t n, cap;
    long long published;
    int signal_line;
} SignalsObject;

/* a bus time (or any integer) argument: 0, or -1 with the error set */
/* the n little-endian bytes at b (the protocol's integers) */
static inline uint64_t bench_le(const unsigned char *b, int n)
{
    uint64_t v = 0;
    for (int k = n - 1; k >= 0; k--) v = (v << 8) | b[k];
    return v;
}

/* obj.name's truth: 1 or 0, -1 on an error */
static inline int bench_attr_true(PyObject *obj, PyObject *name)
{
    PyObject *value = PyObject_GetAttr(obj, name);
    if (value == NULL) return -1;
    int truth = PyObject_IsTrue(value);
    Py_DECREF(value);
    return truth;
}

static inline int bench_ll_arg(PyObject *arg, long long *out)
{
    *out = PyLong_AsLongLong(arg);
    return *out == -1 && PyErr_Occurred() ? -1 : 0;
}

extern PyTypeObject bench_FrameType;
extern PyTypeObject *bench_SignalsType;
extern PyTypeObject *bench_BlfObjectsType;
extern PyTypeObject *bench_LineType;

FrameObject *bench_as_frame(PyObject *obj);
/* a new Frame (its key and bit count computed), or NULL with ValueError */
FrameObject *bench_frame_new(long long can_id, int flags, int dlc, PyObject *data,
                            int extended, int remote, long long release, PyObject *sender,
                            PyObject *sender_name, long long seq);
/* queue the frame from its release (the line takes a reference) */
int bench_submit(LineObject *line, FrameObject *frame);
long long bench_bits_to_ns(LineObject *line, long long bits);
/* 1 and the bus time of the next thing the line can do in *t, or 0 when it has nothing to do */
int bench_next_event(LineObject *line, long long *t);
/* the frame whose EOF ends at now, taken off the wire (a new reference), or None */
PyObject *bench_complete(LineObject *line, long long now);
/* if the line is idle at now, the winning pending frame, started; else None (new references) */
PyObject *bench_arbitrate(LineObject *line, long long now);

/* the BLF object of a frame (NULL: an error frame) that ended at t, on a BLF channel */
int bench_blf_append(BlfObjectsObject *log, int channel, long long t, FrameObject *f);

/* the protocol's numbers a participant's records are read with (bench.bus.protocol's) */
typedef struct {
    long long now_marker; /* a release of NOW: as soon as the kernel reads it */
    long long serial_base; /* line indexes from here on are serial links and signals */
    long long signal_line; /* the pseudo line of signal records */
    int flag_extended, flag_remote;
} AcceptRules;

#define RECORD_SIZE 24 /* bench.bus.protocol.FRAME_RECORD: <HqIBB8s */

/* the plain frames of body from offset on, queued on their lines: the offset of the first
 * record that is not one (size when none), or -1 on error (bench/bus/server/_accept.c) */
Py_ssize_t bench_accept(PyObject *lines, SignalsObject *signals, const AcceptRules *rules,
                        PyObject *peer, const unsigned char *body, Py_ssize_t size,
                        Py_ssize_t offset, long long now, long long release_now,
                        long long late_before);

/* a value published for at: 0, 1 when the peer has not opened that signal to publish (the
 * caller says so), -1 on error; *seq is the peer's sequence, counted up */
int bench_signal_publish(SignalsObject *signals, PyObject *peer, PyObject *name, long long *seq,
                         long long index, long long at, const unsigned char *value);

/* a YIELD's plain frames taken by the delivery's accept, in virtual time (release now, none
 * late): as bench_accept (bench/bus/server/_delivery.c) */
Py_ssize_t bench_delivery_accept(PyObject *delivery, PyObject *peer, const unsigned char *body,
                                 Py_ssize_t size, long long now);

/* Delivery.yields: the plain case of the yields in a packet (bench/bus/server/_yields.c) */
PyObject *bench_delivery_yields(PyObject *delivery, PyObject *args);
/* Delivery.wake: the participants due, woken (bench/bus/server/_yields.c) */
PyObject *bench_delivery_wake(PyObject *delivery, PyObject *args);
int bench_yields_init(void);

int bench_line_init(PyObject *module);
int bench_signals_init(PyObject *module);
int bench_accept_init(void);
int bench_blf_init(PyObject *module);
int bench_delivery_init(PyObject *module);

#endif
