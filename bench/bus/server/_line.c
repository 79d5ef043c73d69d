/* One CAN line of the kernel, in C: its frames, their arbitration and its traffic statistics.
 *
 * bench/bus/server/line.py says what the line does (it is this type with its report); this is
 * its one implementation. Every frame of a run passes here several times (submitted, moved to
 * the ready heap, started, completed, counted), so the line keeps its frames in C heaps keyed by
 * C integers, and a Frame is a C object whose key and bit count are computed once, in C.
 *
 * The heaps are Python's heapq, step for step (push, pop, heapify), so that their arrays, and
 * with them the order in which take_back returns frames, are what heapq's would be. Entries
 * order by (time or arbitration key, sender name, sequence number): unique per frame.
 *
 * Statistics (bus load counts a frame's bits plus its 3-bit intermission as occupied time):
 * loads over sliding windows come from 10 ms buckets of occupied time (a frame is split across
 * bucket edges), so the peak over any grid-aligned 100 ms or 1 s window is exact to the
 * nanosecond. A bucket is final once a frame starts after it (frames start in order on a
 * line); each window keeps its running peak over its last buckets only, so a long run's
 * statistics take the same memory as a short one's. */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>
#include <stdint.h>

#include "core.h"

static const long long WINDOW_NS[N_WINDOWS] = {100000000LL, NS_PER_S};
static const char *WINDOW_NAMES[N_WINDOWS] = {"100ms", "1s"};

static PyObject *str_errors, *str_tec, *str_held;

/* -- Frame ----------------------------------------------------------------------------------- */



FrameObject *bench_frame_new(long long can_id, int flags, int dlc, PyObject *data,
                            int extended, int remote, long long release, PyObject *sender,
                            PyObject *sender_name, long long seq)
{
    int need = remote ? 0 : (dlc < 8 ? dlc : 8);
    if (dlc < 0 || dlc > 15 || PyBytes_GET_SIZE(data) < need || can_id < 0) {
        PyErr_SetString(PyExc_ValueError, "Frame: DLC 0..15, at least DLC data bytes, ID >= 0");
        return NULL;
    }
    FrameObject *self = (FrameObject *)bench_FrameType.tp_alloc(&bench_FrameType, 0);
    if (self == NULL) return NULL;
    self->can_id = can_id;
    self->flags = flags;
    self->dlc = dlc;
    self->data = Py_NewRef(data);
    self->extended = (char)extended;
    self->remote = (char)remote;
    self->release = release;
    self->sender = Py_NewRef(sender);
    self->sender_name = Py_NewRef(sender_name);
    self->seq = seq;
    self->key = arbitration_key(can_id, extended, remote);
    self->bits = frame_bit_count((uint32_t)can_id, extended, remote, dlc,
                                 (const uint8_t *)PyBytes_AS_STRING(data));
    self->start = -1;
    self->end = -1;
    self->port = Py_NewRef(Py_None);
    self->error = Py_NewRef(Py_None);
    return self;
}

static PyObject *Frame_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    long long can_id, release, seq;
    int flags, dlc, extended, remote;
    PyObject *data, *sender, *sender_name;
    if (kwds != NULL && PyDict_GET_SIZE(kwds)) {
        PyErr_SetString(PyExc_TypeError, "Frame takes positional arguments only");
        return NULL;
    }
    if (!PyArg_ParseTuple(args, "LiiSppLOUL:Frame", &can_id, &flags, &dlc, &data, &extended,
                          &remote, &release, &sender, &sender_name, &seq))
        return NULL;
    return (PyObject *)bench_frame_new(can_id, flags, dlc, data, extended, remote, release,
                                       sender, sender_name, seq);
}

static int Frame_traverse(FrameObject *self, visitproc visit, void *arg)
{
    Py_VISIT(self->sender);
    Py_VISIT(self->port);
    Py_VISIT(self->error);
    return 0;
}

static int Frame_clear(FrameObject *self)
{
    Py_CLEAR(self->sender);
    Py_CLEAR(self->port);
    Py_CLEAR(self->error);
    return 0;
}

static void Frame_dealloc(FrameObject *self)
{
    PyObject_GC_UnTrack(self);
    Frame_clear(self);
    Py_CLEAR(self->data);
    Py_CLEAR(self->sender_name);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

#define FRAME_MEMBER(name, type, flags) \
    {#name, type, offsetof(FrameObject, name), flags, NULL}
static PyMemberDef Frame_members[] = {
    FRAME_MEMBER(can_id, T_LONGLONG, READONLY),
    FRAME_MEMBER(flags, T_INT, READONLY),
    FRAME_MEMBER(dlc, T_INT, READONLY),
    FRAME_MEMBER(data, T_OBJECT, READONLY),
    FRAME_MEMBER(extended, T_BOOL, READONLY),
    FRAME_MEMBER(remote, T_BOOL, READONLY),
    FRAME_MEMBER(release, T_LONGLONG, 0),
    FRAME_MEMBER(sender, T_OBJECT, READONLY),
    FRAME_MEMBER(sender_name, T_OBJECT, READONLY),
    FRAME_MEMBER(seq, T_LONGLONG, READONLY),
    FRAME_MEMBER(key, T_LONGLONG, READONLY),
    FRAME_MEMBER(bits, T_INT, READONLY),
    FRAME_MEMBER(start, T_LONGLONG, 0),
    FRAME_MEMBER(end, T_LONGLONG, 0),
    {NULL},
};

/* port and error are never NULL: None stands for "none" */
static PyObject *Frame_get_port(FrameObject *self, void *c) { return Py_NewRef(self->port); }
static PyObject *Frame_get_error(FrameObject *self, void *c) { return Py_NewRef(self->error); }

static int set_object(PyObject **slot, PyObject *value)
{
    if (value == NULL) {
        PyErr_SetString(PyExc_AttributeError, "this attribute cannot be deleted (set None)");
        return -1;
    }
    Py_SETREF(*slot, Py_NewRef(value));
    return 0;
}
static int Frame_set_port(FrameObject *self, PyObject *v, void *c)
{
    return set_object(&self->port, v);
}
static int Frame_set_error(FrameObject *self, PyObject *v, void *c)
{
    return set_object(&self->error, v);
}

static PyGetSetDef Frame_getset[] = {
    {"port", (getter)Frame_get_port, (setter)Frame_set_port, NULL, NULL},
    {"error", (getter)Frame_get_error, (setter)Frame_set_error, NULL, NULL},
    {NULL},
};

PyTypeObject bench_FrameType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "bench.bus.server._core.Frame",
    .tp_doc = "Frame(can_id, flags, dlc, data, extended, remote, release, sender, sender_name, "
              "seq): a frame accepted by the kernel, from submission to the end of its EOF",
    .tp_basicsize = sizeof(FrameObject),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC,
    .tp_new = Frame_new,
    .tp_dealloc = (destructor)Frame_dealloc,
    .tp_traverse = (traverseproc)Frame_traverse,
    .tp_clear = (inquiry)Frame_clear,
    .tp_members = Frame_members,
    .tp_getset = Frame_getset,
};

/* -- heaps of frames, as heapq keeps them -------------------------------------------------- */



/* -1 on error (a name that is not a str: Frame refuses those) */
static int entry_lt(const Entry *a, const Entry *b)
{
    if (a->t != b->t) return a->t < b->t;
    if (a->name != b->name) {
        int c = PyUnicode_Compare(a->name, b->name);
        if (c != 0) return c < 0;
    }
    return a->seq < b->seq;
}

static void sift_down(Entry *heap, Py_ssize_t startpos, Py_ssize_t pos)
{
    Entry item = heap[pos];
    while (pos > startpos) {
        Py_ssize_t parentpos = (pos - 1) >> 1;
        if (entry_lt(&item, &heap[parentpos])) {
            heap[pos] = heap[parentpos];
            pos = parentpos;
            continue;
        }
        break;
    }
    heap[pos] = item;
}

static void sift_up(Entry *heap, Py_ssize_t n, Py_ssize_t pos)
{
    Py_ssize_t startpos = pos, child = 2 * pos + 1;
    Entry item = heap[pos];
    while (child < n) {
        Py_ssize_t right = child + 1;
        if (right < n && !entry_lt(&heap[child], &heap[right])) child = right;
        heap[pos] = heap[child];
        pos = child;
        child = 2 * pos + 1;
    }
    heap[pos] = item;
    sift_down(heap, startpos, pos);
}

/* Takes the references in ``entry``. */
static int heap_push(Heap *h, Entry entry)
{
    if (h->n == h->cap) {
        Py_ssize_t cap = h->cap ? 2 * h->cap : 16;
        Entry *items = PyMem_Realloc(h->items, cap * sizeof(Entry));
        if (items == NULL) {
            Py_DECREF(entry.name);
            Py_DECREF(entry.frame);
            PyErr_NoMemory();
            return -1;
        }
        h->items = items;
        h->cap = cap;
    }
    h->items[h->n++] = entry;
    sift_down(h->items, 0, h->n - 1);
    return 0;
}

/* The caller owns the references of the entry returned; the heap is not empty. */
static Entry heap_pop(Heap *h)
{
    Entry last = h->items[--h->n];
    if (h->n == 0) return last;
    Entry top = h->items[0];
    h->items[0] = last;
    sift_up(h->items, h->n, 0);
    return top;
}

static void heapify(Heap *h)
{
    for (Py_ssize_t i = h->n / 2 - 1; i >= 0; i--) sift_up(h->items, h->n, i);
}

static int push_frame(Heap *h, long long t, FrameObject *frame)
{
    Entry e = {t, Py_NewRef(frame->sender_name), frame->seq, (FrameObject *)Py_NewRef(frame)};
    return heap_push(h, e);
}

static void heap_clear(Heap *h)
{
    for (Py_ssize_t i = 0; i < h->n; i++) {
        Py_DECREF(h->items[i].name);
        Py_DECREF(h->items[i].frame);
    }
    h->n = 0;
}

/* -- a window's running peak -------------------------------------------------------------- */


static void ring_add(long long *ring, int size, int *count, int *head, long long *total,
                     long long value)
{
    if (*count == size) {
        *total -= ring[*head];
        ring[*head] = value;
        *head = (*head + 1) % size;
    } else {
        ring[(*head + *count) % size] = value;
        (*count)++;
    }
    *total += value;
}

static void peak_add(Peak *p, long long value)
{
    ring_add(p->ring, p->size, &p->count, &p->head, &p->total, value);
    if (p->count == p->size) {
        p->full = 1;
        if (p->total > p->best) p->best = p->total;
    }
}

/* -- the line ------------------------------------------------------------------------------ */


long long bench_bits_to_ns(LineObject *self, long long bits)
{
    return (bits * NS_PER_S + self->bitrate / 2) / self->bitrate;
}

static PyObject *Line_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    static char *names[] = {"name", "bitrate", "index", NULL};
    PyObject *name;
    long long bitrate;
    int index;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "ULi:CanLine", names, &name, &bitrate, &index))
        return NULL;
    if (bitrate <= 0) {
        PyErr_SetString(PyExc_ValueError, "CanLine: the bitrate must be positive");
        return NULL;
    }
    LineObject *self = (LineObject *)type->tp_alloc(type, 0);
    if (self == NULL) return NULL;
    self->name = Py_NewRef(name);
    self->bitrate = bitrate;
    self->index = index;
    self->intermission_ns = bench_bits_to_ns(self, INTERMISSION_BITS);
    self->current = Py_NewRef(Py_None);
    self->lost = PyList_New(0);
    if (self->lost == NULL) goto fail;
    self->per_sender = PyDict_New();
    self->max_queue_delay_ns = PyDict_New();
    self->max_response_ns = PyDict_New();
    if (!self->per_sender || !self->max_queue_delay_ns || !self->max_response_ns) goto fail;
    for (int w = 0; w < N_WINDOWS; w++) {
        Peak *p = &self->peaks[w];
        p->size = (int)(WINDOW_NS[w] / BUCKET_NS);
        p->ring = PyMem_Calloc(p->size, sizeof(long long));
        if (p->ring == NULL) {
            PyErr_NoMemory();
            goto fail;
        }
    }
    return (PyObject *)self;
fail:
    Py_DECREF(self);
    return NULL;
}

static int Line_traverse(LineObject *self, visitproc visit, void *arg)
{
    Py_VISIT(Py_TYPE(self));
    Py_VISIT(self->current);
    Py_VISIT(self->lost);
    for (Py_ssize_t i = 0; i < self->ready.n; i++) Py_VISIT(self->ready.items[i].frame);
    for (Py_ssize_t i = 0; i < self->future.n; i++) Py_VISIT(self->future.items[i].frame);
    return 0;
}

static int Line_clear(LineObject *self)
{
    Py_CLEAR(self->current);
    Py_CLEAR(self->lost);
    heap_clear(&self->ready);
    heap_clear(&self->future);
    return 0;
}

static void Line_dealloc(LineObject *self)
{
    PyTypeObject *type = Py_TYPE(self);
    PyObject_GC_UnTrack(self);
    Line_clear(self);
    PyMem_Free(self->ready.items);
    PyMem_Free(self->future.items);
    Py_CLEAR(self->name);
    Py_CLEAR(self->per_sender);
    Py_CLEAR(self->max_queue_delay_ns);
    Py_CLEAR(self->max_response_ns);
    PyMem_Free(self->open);
    for (int w = 0; w < N_WINDOWS; w++) PyMem_Free(self->peaks[w].ring);
    type->tp_free((PyObject *)self);
    Py_DECREF(type);
}

FrameObject *bench_as_frame(PyObject *obj)
{
    if (!PyObject_TypeCheck(obj, &bench_FrameType)) {
        PyErr_Format(PyExc_TypeError, "a Frame, not %.80s", Py_TYPE(obj)->tp_name);
        return NULL;
    }
    return (FrameObject *)obj;
}

int bench_submit(LineObject *self, FrameObject *frame)
{
    if (push_frame(&self->future, frame->release, frame) < 0) return -1;
    self->accepted++;
    return 0;
}

static PyObject *Line_submit(LineObject *self, PyObject *arg)
{
    FrameObject *frame = bench_as_frame(arg);
    if (frame == NULL || bench_submit(self, frame) < 0) return NULL;
    Py_RETURN_NONE;
}

int bench_next_event(LineObject *self, long long *t)
{
    if (self->current != Py_None) {
        *t = ((FrameObject *)self->current)->end;
        return 1;
    }
    if (self->ready.n) {
        *t = self->idle_at;
        return 1;
    }
    if (self->future.n) {
        long long release = self->future.items[0].t;
        *t = release > self->idle_at ? release : self->idle_at;
        return 1;
    }
    return 0;
}

static PyObject *Line_next_event(LineObject *self, PyObject *unused)
{
    long long t;
    if (bench_next_event(self, &t)) return PyLong_FromLongLong(t);
    Py_RETURN_NONE;
}

/* -- statistics ---------------------------------------------------------------------------- */

static void finish_buckets(LineObject *self, long long below)
{
    /* buckets below ``below`` are final: into every window's running peak */
    while (self->final < below) {
        long long value = 0;
        if (self->n_open) {
            value = self->open[0];
            memmove(self->open, self->open + 1, (self->n_open - 1) * sizeof(long long));
            self->n_open--;
        }
        for (int w = 0; w < N_WINDOWS; w++) peak_add(&self->peaks[w], value);
        self->final++;
        if (!self->n_open && self->final < below) {
            /* nothing occupied up to ``below``: zero buckets, at most one window's worth
             * matters (a longer run of zeros leaves every ring all zeros) */
            long long zeros = below - self->final;
            long long longest = WINDOW_NS[N_WINDOWS - 1] / BUCKET_NS + 1;
            long long feed = zeros < longest ? zeros : longest;
            for (long long k = 0; k < feed; k++)
                for (int w = 0; w < N_WINDOWS; w++) peak_add(&self->peaks[w], 0);
            self->final = below;
        }
    }
}

static int add_occupancy(LineObject *self, long long start, long long end)
{
    self->last_start = start;
    self->last_end = end;
    finish_buckets(self, start / BUCKET_NS); /* nothing starts before ``start`` any more */
    while (start < end) {
        long long index = start / BUCKET_NS;
        long long edge = (index + 1) * BUCKET_NS;
        if (edge > end) edge = end;
        Py_ssize_t at = (Py_ssize_t)(index - self->final);
        if (at >= self->cap_open) {
            Py_ssize_t cap = at + 4;
            long long *open = PyMem_Realloc(self->open, cap * sizeof(long long));
            if (open == NULL) {
                PyErr_NoMemory();
                return -1;
            }
            self->open = open;
            self->cap_open = cap;
        }
        while (self->n_open <= at) self->open[self->n_open++] = 0;
        self->open[at] += edge - start;
        start = edge;
    }
    return 0;
}

static int raise_max(PyObject *dict, PyObject *key, long long value)
{
    PyObject *old = PyDict_GetItemWithError(dict, key);
    if (old == NULL && PyErr_Occurred()) return -1;
    if (old != NULL && PyLong_AsLongLong(old) >= value) return 0;
    PyObject *v = PyLong_FromLongLong(value);
    if (v == NULL) return -1;
    int rc = PyDict_SetItem(dict, key, v);
    Py_DECREF(v);
    return rc;
}

static int record_frame(LineObject *self, FrameObject *f, long long end, long long busy)
{
    self->frames++;
    self->bits += f->bits;
    self->occupied_ns += busy - f->start;
    PyObject *count = PyDict_GetItemWithError(self->per_sender, f->sender_name);
    if (count == NULL && PyErr_Occurred()) return -1;
    PyObject *next = PyLong_FromLongLong(count ? PyLong_AsLongLong(count) + 1 : 1);
    if (next == NULL) return -1;
    int rc = PyDict_SetItem(self->per_sender, f->sender_name, next);
    Py_DECREF(next);
    if (rc < 0) return -1;
    PyObject *id = PyLong_FromLongLong(f->can_id);
    if (id == NULL) return -1;
    rc = raise_max(self->max_queue_delay_ns, id, f->start - f->release);
    if (rc == 0) /* release to end of EOF, as the receivers see it */
        rc = raise_max(self->max_response_ns, id, end - f->release);
    Py_DECREF(id);
    if (rc < 0) return -1;
    return add_occupancy(self, f->start, busy);
}

PyObject *bench_complete(LineObject *self, long long now)
{
    if (self->current == Py_None || ((FrameObject *)self->current)->end != now) Py_RETURN_NONE;
    FrameObject *frame = (FrameObject *)self->current; /* the line's reference, now ours */
    self->current = Py_NewRef(Py_None);
    self->idle_at = now + self->intermission_ns;
    int rc;
    if (frame->error == Py_None) {
        rc = record_frame(self, frame, now, self->idle_at);
    } else {
        self->error_frames++;
        self->occupied_ns += self->idle_at - frame->start;
        rc = add_occupancy(self, frame->start, self->idle_at);
    }
    if (rc < 0) {
        Py_DECREF(frame);
        return NULL;
    }
    return (PyObject *)frame;
}

static PyObject *Line_complete(LineObject *self, PyObject *arg)
{
    long long now;
    if (bench_ll_arg(arg, &now) < 0) return NULL;
    return bench_complete(self, now);
}

static PyObject *Line_occupied_until(LineObject *self, PyObject *arg)
{
    /* occupied time within the first ``elapsed_ns``: the latest frame's intermission (or its
     * end) may run past the run's end, and a saturated line must read 100 %, not 100.1 */
    long long elapsed;
    if (bench_ll_arg(arg, &elapsed) < 0) return NULL;
    long long from = self->last_start > elapsed ? self->last_start : elapsed;
    long long over = self->last_end - from;
    return PyLong_FromLongLong(self->occupied_ns - (over > 0 ? over : 0));
}

static PyObject *Line_peak_window_load(LineObject *self, PyObject *args)
{
    /* the highest load over any window of ``window_ns`` aligned to the bucket grid, among the
     * buckets of ``elapsed_ns`` (the ones not final yet counted as they stand) */
    long long window_ns, elapsed;
    if (!PyArg_ParseTuple(args, "LL:peak_window_load", &window_ns, &elapsed)) return NULL;
    int w = 0;
    while (w < N_WINDOWS && WINDOW_NS[w] != window_ns) w++;
    if (w == N_WINDOWS) {
        PyErr_Format(PyExc_ValueError, "no running peak over %lld ns windows", window_ns);
        return NULL;
    }
    Peak *p = &self->peaks[w];
    long long usable = elapsed / BUCKET_NS;
    if (usable < p->size) {
        if (!elapsed) return PyFloat_FromDouble(0.0);
        PyObject *occupied = Line_occupied_until(self, PyTuple_GET_ITEM(args, 1));
        if (occupied == NULL) return NULL;
        double load = (double)PyLong_AsLongLong(occupied) / (double)elapsed;
        Py_DECREF(occupied);
        return PyFloat_FromDouble(load);
    }
    long long *ring = PyMem_Malloc(p->size * sizeof(long long));
    if (ring == NULL) return PyErr_NoMemory();
    memcpy(ring, p->ring, p->size * sizeof(long long));
    int count = p->count, head = p->head;
    long long total = p->total, best = p->full ? p->best : 0;
    for (long long k = self->final; k < usable; k++) {
        long long at = k - self->final;
        ring_add(ring, p->size, &count, &head, &total, at < self->n_open ? self->open[at] : 0);
        if (count == p->size && total > best) best = total;
    }
    PyMem_Free(ring);
    return PyFloat_FromDouble((double)best / (double)window_ns);
}

/* -- arbitration --------------------------------------------------------------------------- */

/* 1 if the frame's sender is bus-off (its port's transmit error counter above 255), 0 if not
 * (or the kernel itself sends it: no port), -1 on error */
static int bus_off(FrameObject *frame)
{
    if (frame->port == Py_None) return 0;
    PyObject *errors = PyObject_GetAttr(frame->port, str_errors);
    if (errors == NULL) return -1;
    PyObject *tec = PyObject_GetAttr(errors, str_tec);
    Py_DECREF(errors);
    if (tec == NULL) return -1;
    long long value = PyLong_AsLongLong(tec);
    Py_DECREF(tec);
    if (value == -1 && PyErr_Occurred()) return -1;
    return value > 255;
}

/* the frames left ready when one won the bus lost arbitration to it: a one-shot sender's
 * (its port's one_shot) are taken off the line into ``lost``, for the kernel to confirm */
static int outbid_one_shots(LineObject *self)
{
    static PyObject *str_one_shot;
    if (str_one_shot == NULL && (str_one_shot = PyUnicode_InternFromString("one_shot")) == NULL)
        return -1;
    Py_ssize_t kept = 0, n = self->ready.n;
    for (Py_ssize_t i = 0; i < n; i++) {
        Entry e = self->ready.items[i];
        int once = e.frame->port == Py_None ? 0 : bench_attr_true(e.frame->port, str_one_shot);
        if (once < 0 || (once && PyList_Append(self->lost, (PyObject *)e.frame) < 0)) {
            for (Py_ssize_t j = i; j < n; j++) self->ready.items[kept++] = self->ready.items[j];
            self->ready.n = kept;
            heapify(&self->ready);
            return -1;
        }
        if (once) {
            Py_DECREF(e.name);
            Py_DECREF(e.frame); /* (the list's reference now) */
            self->accepted--;
        } else {
            self->ready.items[kept++] = e;
        }
    }
    if (kept != n) {
        self->ready.n = kept;
        heapify(&self->ready);
    }
    return 0;
}

PyObject *bench_arbitrate(LineObject *self, long long now)
{
    if (self->current != Py_None || now < self->idle_at) Py_RETURN_NONE;
    while (self->future.n && self->future.items[0].t <= now) {
        Entry e = heap_pop(&self->future);
        e.t = e.frame->key;
        if (heap_push(&self->ready, e) < 0) return NULL;
    }
    while (self->ready.n) {
        int off = bus_off(self->ready.items[0].frame);
        if (off < 0) return NULL;
        if (!off) break;
        Entry e = heap_pop(&self->ready); /* a bus-off node does not transmit */
        PyObject *held = PyObject_GetAttr(e.frame->port, str_held);
        int rc = held ? PyList_Append(held, (PyObject *)e.frame) : -1;
        Py_XDECREF(held);
        Py_DECREF(e.name);
        Py_DECREF(e.frame);
        if (rc < 0) return NULL;
    }
    if (!self->ready.n) Py_RETURN_NONE;
    Entry e = heap_pop(&self->ready);
    Py_DECREF(e.name);
    FrameObject *frame = e.frame;
    if (self->one_shot_any && self->ready.n && outbid_one_shots(self) < 0) {
        Py_DECREF(frame);
        return NULL;
    }
    frame->start = now;
    frame->end = now + bench_bits_to_ns(self, frame->bits);
    Py_SETREF(self->current, Py_NewRef(frame));
    return (PyObject *)frame;
}

static PyObject *Line_arbitrate(LineObject *self, PyObject *arg)
{
    long long now;
    if (bench_ll_arg(arg, &now) < 0) return NULL;
    return bench_arbitrate(self, now);
}

static PyObject *Line_retry(LineObject *self, PyObject *args)
{
    PyObject *obj;
    long long at;
    if (!PyArg_ParseTuple(args, "OL:retry", &obj, &at)) return NULL;
    FrameObject *frame = bench_as_frame(obj);
    if (frame == NULL) return NULL;
    Py_SETREF(frame->error, Py_NewRef(Py_None));
    if (push_frame(&self->future, at, frame) < 0) return NULL; /* its release stays */
    Py_RETURN_NONE;
}

static PyObject *Line_take_back(LineObject *self, PyObject *args)
{
    PyObject *sender;
    long long can_id;
    int extended;
    if (!PyArg_ParseTuple(args, "OLp:take_back", &sender, &can_id, &extended)) return NULL;
    PyObject *taken = PyList_New(0);
    if (taken == NULL) return NULL;
    Heap *heaps[2] = {&self->future, &self->ready};
    for (int h = 0; h < 2; h++) {
        Heap *heap = heaps[h];
        Py_ssize_t kept = 0, n = heap->n;
        for (Py_ssize_t i = 0; i < n; i++) {
            Entry e = heap->items[i];
            if (e.frame->sender == sender && e.frame->can_id == can_id
                    && e.frame->extended == extended) {
                if (PyList_Append(taken, (PyObject *)e.frame) < 0) {
                    Py_DECREF(taken);
                    return NULL; /* (the heap is left as it was) */
                }
            } else {
                heap->items[kept++] = e;
            }
        }
        if (kept == n) continue;
        heap->n = kept;
        heapify(heap);
    }
    Py_ssize_t count = PyList_GET_SIZE(taken);
    for (Py_ssize_t i = 0; i < count; i++) { /* the heaps' references, now the list's */
        FrameObject *f = (FrameObject *)PyList_GET_ITEM(taken, i);
        Py_DECREF(f->sender_name);
        Py_DECREF(f);
    }
    self->accepted -= count; /* taken back: as if never handed over */
    return taken;
}

static PyObject *Line_submit_late(LineObject *self, PyObject *args)
{
    PyObject *frames_arg;
    long long now, arrived;
    if (!PyArg_ParseTuple(args, "OLL:submit_late", &frames_arg, &now, &arrived)) return NULL;
    PyObject *frames = PySequence_Fast(frames_arg, "submit_late: a list of frames");
    if (frames == NULL) return NULL;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(frames);
    PyObject **items = PySequence_Fast_ITEMS(frames);
    PyObject *result = NULL;
    if (n == 0) {
        PyErr_SetString(PyExc_ValueError, "submit_late: no frames");
        goto done;
    }
    for (Py_ssize_t i = 0; i < n; i++)
        if (bench_as_frame(items[i]) == NULL) goto done;
    long long first = ((FrameObject *)items[0])->release;
    for (Py_ssize_t i = 1; i < n; i++)
        if (((FrameObject *)items[i])->release < first) first = ((FrameObject *)items[i])->release;
    FrameObject *winner = NULL;
    for (Py_ssize_t i = 0; i < n; i++) {
        FrameObject *f = (FrameObject *)items[i];
        if (f->release == first && (winner == NULL || f->key < winner->key)) winner = f;
    }
    int off = bus_off(winner);
    if (off < 0) goto done;
    int late = self->current != Py_None || self->ready.n || self->future.n
               || self->idle_at > first || off
               || first + bench_bits_to_ns(self, winner->bits) <= now;
    for (Py_ssize_t i = 0; i < n; i++) {
        FrameObject *f = (FrameObject *)items[i];
        if (late) f->release = arrived;
        if (push_frame(&self->future, f->release, f) < 0) goto done;
        self->accepted++;
    }
    result = late ? Py_NewRef(Py_None) : bench_arbitrate(self, first);
done:
    Py_DECREF(frames);
    return result;
}

static PyObject *Line_bits_to_ns(LineObject *self, PyObject *arg)
{
    long long bits;
    if (bench_ll_arg(arg, &bits) < 0) return NULL;
    return PyLong_FromLongLong(bench_bits_to_ns(self, bits));
}

static PyObject *Line_get_pending(LineObject *self, void *c)
{
    return PyLong_FromSsize_t(self->ready.n + self->future.n);
}
static PyObject *Line_get_current(LineObject *self, void *c) { return Py_NewRef(self->current); }

static PyMethodDef Line_methods[] = {
    {"submit", (PyCFunction)Line_submit, METH_O, "submit(frame): queue it from its release"},
    {"next_event", (PyCFunction)Line_next_event, METH_NOARGS,
     "bus time of the next thing this line can do, or None when it has nothing to do"},
    {"complete", (PyCFunction)Line_complete, METH_O,
     "complete(now): the frame whose EOF ends at now, taken off the wire (or None)"},
    {"arbitrate", (PyCFunction)Line_arbitrate, METH_O,
     "arbitrate(now): if the line is idle at now, start the winning pending frame, return it"},
    {"retry", (PyCFunction)Line_retry, METH_VARARGS,
     "retry(frame, at): queue frame again after an error, to compete from at"},
    {"take_back", (PyCFunction)Line_take_back, METH_VARARGS,
     "take_back(sender, can_id, extended): remove sender's frames of can_id that have not "
     "started; return them"},
    {"submit_late", (PyCFunction)Line_submit_late, METH_VARARGS,
     "submit_late(frames, now, arrived): realtime frames that came after their release"},
    {"bits_to_ns", (PyCFunction)Line_bits_to_ns, METH_O, "bits_to_ns(bits): their wire time"},
    {"occupied_until", (PyCFunction)Line_occupied_until, METH_O,
     "occupied_until(elapsed_ns): occupied ns within the first elapsed_ns"},
    {"peak_window_load", (PyCFunction)Line_peak_window_load, METH_VARARGS,
     "peak_window_load(window_ns, elapsed_ns): the highest grid-aligned window's load"},
    {NULL},
};

#define LINE_MEMBER(name, type) {#name, type, offsetof(LineObject, name), READONLY, NULL}
static PyMemberDef Line_members[] = {
    LINE_MEMBER(name, T_OBJECT),
    LINE_MEMBER(bitrate, T_LONGLONG),
    LINE_MEMBER(index, T_INT),
    LINE_MEMBER(intermission_ns, T_LONGLONG),
    LINE_MEMBER(idle_at, T_LONGLONG),
    LINE_MEMBER(accepted, T_LONGLONG),
    LINE_MEMBER(frames, T_LONGLONG),
    LINE_MEMBER(error_frames, T_LONGLONG),
    LINE_MEMBER(bits, T_LONGLONG),
    LINE_MEMBER(occupied_ns, T_LONGLONG),
    LINE_MEMBER(per_sender, T_OBJECT),
    LINE_MEMBER(max_queue_delay_ns, T_OBJECT),
    LINE_MEMBER(max_response_ns, T_OBJECT),
    {NULL},
};

static PyGetSetDef Line_getset[] = {
    {"pending", (getter)Line_get_pending, NULL, "frames queued, not yet on the wire", NULL},
    {"current", (getter)Line_get_current, NULL, "the frame on the wire, or None", NULL},
    {NULL},
};

static PyType_Slot line_slots[] = {
    {Py_tp_doc, "Line(name, bitrate, index): one CAN line's frames, arbitration and traffic "
                "statistics (bench/bus/server/line.py)"},
    {Py_tp_new, Line_new},
    {Py_tp_dealloc, Line_dealloc},
    {Py_tp_traverse, Line_traverse},
    {Py_tp_clear, Line_clear},
    {Py_tp_methods, Line_methods},
    {Py_tp_members, Line_members},
    {Py_tp_getset, Line_getset},
    {0, NULL},
};

static PyType_Spec line_spec = {
    "bench.bus.server._core.Line", sizeof(LineObject), 0,
    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE | Py_TPFLAGS_HAVE_GC, line_slots,
};

/* -- in the module ------------------------------------------------------------------------- */

PyTypeObject *bench_LineType;

int bench_line_init(PyObject *m)
{
    str_errors = PyUnicode_InternFromString("errors");
    str_tec = PyUnicode_InternFromString("tec");
    str_held = PyUnicode_InternFromString("held");
    if (!str_errors || !str_tec || !str_held || PyType_Ready(&bench_FrameType) < 0) return -1;
    bench_LineType = (PyTypeObject *)PyType_FromSpec(&line_spec);
    PyObject *windows = PyTuple_New(N_WINDOWS);
    if (bench_LineType == NULL || windows == NULL) goto fail;
    for (int w = 0; w < N_WINDOWS; w++) {
        PyObject *pair = Py_BuildValue("(sL)", WINDOW_NAMES[w], WINDOW_NS[w]);
        if (pair == NULL) goto fail;
        PyTuple_SET_ITEM(windows, w, pair);
    }
    if (PyModule_AddObjectRef(m, "Frame", (PyObject *)&bench_FrameType) < 0
            || PyModule_AddObjectRef(m, "Line", (PyObject *)bench_LineType) < 0
            || PyModule_AddObjectRef(m, "WINDOWS_NS", windows) < 0
            || PyModule_AddIntConstant(m, "BUCKET_NS", BUCKET_NS) < 0)
        goto fail;
    Py_DECREF(windows);
    return 0;
fail:
    Py_XDECREF(windows);
    return -1;
}
