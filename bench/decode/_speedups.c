/* The loops of `hil-bench decode` that no library does fast enough: Python's own number
 * formatting, a chunk's rows of text put together from their pieces, and the regular lines
 * of a candump log read into columns.
 *
 * Each writes exactly the characters (or reads exactly the values) of the Python code it
 * stands in for, because it calls the same CPython routines: repr() of a float is
 * PyOS_double_to_string(x, 'r', 0, Py_DTSF_ADD_DOT_0), format(x, ".6f") is
 * PyOS_double_to_string(x, 'f', 6, 0), round(x, 9) is the correctly rounded nine-decimal
 * string read back with PyOS_string_to_double, and float() of a plain decimal is
 * PyOS_string_to_double. Where a float is a short decimal (most values of scaled CAN signals,
 * most timestamps), its text is written straight from the decimal instead (fast_text, with
 * the argument for why it is the same). bench/decode/speedups.py holds the pure-Python equivalents, which run
 * where this module is not built, and the tests compare both.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

/* ---- floats as text ----------------------------------------------------------------------- */

enum { REPR_ROUND9 = 0, REPR = 1, FIXED6_W12 = 2, FIXED6 = 3 };

static char *repr_of(double x) {
    return PyOS_double_to_string(x, 'r', 0, Py_DTSF_ADD_DOT_0, NULL);
}

/* repr(round(x, 9)); round() is needed only where repr(x) has an exponent or more than nine
 * decimals (elsewhere the nine-decimal number nearest x is x itself). */
static char *repr_round9(double x) {
    char *text = repr_of(x);
    if (text == NULL)
        return NULL;
    const char *dot = strchr(text, '.');
    if (strchr(text, 'e') == NULL && (dot == NULL || strlen(dot + 1) <= 9))
        return text;
    PyMem_Free(text);
    char *nine = PyOS_double_to_string(x, 'f', 9, 0, NULL);
    if (nine == NULL)
        return NULL;
    double rounded = PyOS_string_to_double(nine, NULL, NULL);
    PyMem_Free(nine);
    if (rounded == -1.0 && PyErr_Occurred())
        return NULL;
    return repr_of(rounded);
}

/* The integer nearest x * scale, as the correctly rounded decimal has it: 0 when x * scale is
 * too large, or too near a half for the product's rounding error to be ruled out (the caller
 * then asks CPython's dtoa, which rounds exact halves to even). */
static int nearest_scaled(double x, double scale, long long *out) {
    double p = x * scale;
    if (!(fabs(p) < 4503599627370496.0))  /* 2^52: p - floor(p) is exact below it */
        return 0;
    double whole = floor(p), frac = p - whole;
    double ulp = nextafter(fabs(p), INFINITY) - fabs(p);  /* > the product's error (ulp/2) */
    if (fabs(frac - 0.5) <= ulp)
        return 0;
    *out = (long long)(frac < 0.5 ? whole : whole + 1.0);
    return 1;
}

/* "[-]I.F": |n| with `decimals` implied decimals; trailing zeros of F dropped where `trim`
 * (keeping one: "12.0"). Returns the length written into buf (at least 48 bytes). */
static Py_ssize_t decimal_text(char *buf, int negative, unsigned long long n, int decimals,
                               int trim) {
    char digits[32];
    int count = 0;
    do {
        digits[count++] = (char)('0' + n % 10);
        n /= 10;
    } while (n);
    while (count <= decimals)
        digits[count++] = '0';
    Py_ssize_t at = 0;
    if (negative)
        buf[at++] = '-';
    for (int k = count - 1; k >= decimals; k--)
        buf[at++] = digits[k];
    buf[at++] = '.';
    int last = 0;  /* how many decimals to keep */
    for (int k = 0; k < decimals; k++)
        if (!trim || digits[k] != '0') { last = decimals - k; break; }
    if (trim && last == 0)
        last = 1;
    for (int k = decimals - 1; k >= decimals - last; k--)
        buf[at++] = digits[k];
    return at;
}

/* The fast paths: a decimal of at most 15 significant digits that reads back as the value is
 * the value's repr (two decimals of at most DBL_DIG digits never read back as one double), so
 * the repr of a value that is such a decimal of up to nine places is that decimal. Returns the
 * length written, or 0 where CPython's dtoa must decide. */
static Py_ssize_t fast_text(double x, int mode, char *buf) {
    if (!isfinite(x))
        return 0;
    int negative = signbit(x) != 0;
    long long n;
    if (mode == FIXED6_W12 || mode == FIXED6) {
        if (!nearest_scaled(x, 1e6, &n))
            return 0;
        Py_ssize_t length = decimal_text(buf, n < 0 || (n == 0 && negative),
                                         (unsigned long long)llabs(n), 6, 0);
        if (mode == FIXED6_W12 && length < 12) {
            memmove(buf + 12 - length, buf, (size_t)length);
            memset(buf, ' ', (size_t)(12 - length));
            length = 12;
        }
        return length;
    }
    if (x == 0.0)
        return decimal_text(buf, negative, 0, 9, 1);
    if (!(fabs(x) < 1e6))
        return 0;
    if (mode == REPR) {
        n = llround(x * 1e9);
        if ((double)n / 1e9 != x)
            return 0;
    } else if (!nearest_scaled(x, 1e9, &n)) {  /* round(x, 9): the nearest nine-decimal */
        return 0;
    }
    if (n == 0)  /* round() kept the sign: -0.0 */
        return decimal_text(buf, negative, 0, 9, 1);
    if (llabs(n) < 100000)  /* under 1e-4: repr writes an exponent */
        return 0;
    return decimal_text(buf, n < 0, (unsigned long long)llabs(n), 9, 1);
}

/* x as text in `mode` (ASCII), in buf (64 bytes) or, where longer, in *heap (the caller frees
 * it with PyMem_Free); the length, or -1 with an exception set. */
static Py_ssize_t float_text(double x, int mode, char *buf, char **heap) {
    *heap = NULL;
    Py_ssize_t quick = fast_text(x, mode, buf);
    if (quick)
        return quick;
    char *text = mode == REPR_ROUND9 ? repr_round9(x)
               : mode == REPR ? repr_of(x)
               : PyOS_double_to_string(x, 'f', 6, 0, NULL);
    if (text == NULL)
        return -1;
    size_t length = strlen(text);
    if (mode == FIXED6_W12 && length < 12) {  /* "{:12.6f}": right-aligned in 12 */
        memset(buf, ' ', 12 - length);
        memcpy(buf + 12 - length, text, length);
        PyMem_Free(text);
        return 12;
    }
    if (length < 64) {
        memcpy(buf, text, length);
        PyMem_Free(text);
        return (Py_ssize_t)length;
    }
    *heap = text;
    return (Py_ssize_t)length;
}

/* str(v) of an integer, in buf (24 bytes); the length. */
static Py_ssize_t int_text(long long value, int is_signed, char *buf) {
    char text[24];
    int negative = is_signed && value < 0;
    unsigned long long n = negative ? 0ULL - (unsigned long long)value
                                    : (unsigned long long)value;
    int at = 24;
    do {
        text[--at] = (char)('0' + n % 10);
        n /= 10;
    } while (n);
    if (negative)
        text[--at] = '-';
    memcpy(buf, text + at, (size_t)(24 - at));
    return 24 - at;
}

static PyObject *ascii_text(const char *text, Py_ssize_t length) {
    PyObject *item = PyUnicode_New(length, 127);
    if (item != NULL)
        memcpy(PyUnicode_1BYTE_DATA(item), text, (size_t)length);
    return item;
}

/* The values of a buffer of float64 ("d") or int64/uint64 ("l", "q", "L", "Q"): 'f', 'i',
 * 'u', or 0 with a TypeError. */
static char number_kind(Py_buffer *view) {
    const char *f = view->format;
    if (view->itemsize == 8 && f != NULL) {
        if (strcmp(f, "d") == 0) return 'f';
        if (strcmp(f, "l") == 0 || strcmp(f, "q") == 0) return 'i';
        if (strcmp(f, "L") == 0 || strcmp(f, "Q") == 0) return 'u';
    }
    PyErr_SetString(PyExc_TypeError, "needs contiguous float64, int64 or uint64 values");
    return 0;
}

static PyObject *float_texts(PyObject *self, PyObject *args) {
    PyObject *values;
    int mode;
    if (!PyArg_ParseTuple(args, "Oi", &values, &mode))
        return NULL;
    if (mode < REPR_ROUND9 || mode > FIXED6) {
        PyErr_Format(PyExc_ValueError, "unknown float format %d", mode);
        return NULL;
    }
    Py_buffer view;
    if (PyObject_GetBuffer(values, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0)
        return NULL;
    if (number_kind(&view) != 'f') {
        PyBuffer_Release(&view);
        PyErr_SetString(PyExc_TypeError, "float_texts needs contiguous float64 values");
        return NULL;
    }
    Py_ssize_t count = view.len / 8;
    const double *x = (const double *)view.buf;
    PyObject *out = PyList_New(count);
    if (out == NULL) {
        PyBuffer_Release(&view);
        return NULL;
    }
    for (Py_ssize_t i = 0; i < count; i++) {
        char buf[64], *heap;
        Py_ssize_t length = float_text(x[i], mode, buf, &heap);
        if (length < 0)
            goto fail;
        PyObject *item = ascii_text(heap ? heap : buf, length);
        PyMem_Free(heap);
        if (item == NULL)
            goto fail;
        PyList_SET_ITEM(out, i, item);
    }
    PyBuffer_Release(&view);
    return out;
fail:
    PyBuffer_Release(&view);
    Py_DECREF(out);
    return NULL;
}

/* int_texts(values): str(v) of each int64 or uint64 value. */
static PyObject *int_texts(PyObject *self, PyObject *args) {
    PyObject *values;
    if (!PyArg_ParseTuple(args, "O", &values))
        return NULL;
    Py_buffer view;
    if (PyObject_GetBuffer(values, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0)
        return NULL;
    char kind = number_kind(&view);
    if (kind != 'i' && kind != 'u') {
        PyBuffer_Release(&view);
        if (kind)
            PyErr_SetString(PyExc_TypeError, "int_texts needs int64 or uint64 values");
        return NULL;
    }
    Py_ssize_t count = view.len / 8;
    const long long *v = (const long long *)view.buf;
    PyObject *out = PyList_New(count);
    if (out == NULL) {
        PyBuffer_Release(&view);
        return NULL;
    }
    for (Py_ssize_t i = 0; i < count; i++) {
        char text[24];
        PyObject *item = ascii_text(text, int_text(v[i], kind == 'i', text));
        if (item == NULL) {
            PyBuffer_Release(&view);
            Py_DECREF(out);
            return NULL;
        }
        PyList_SET_ITEM(out, i, item);
    }
    PyBuffer_Release(&view);
    return out;
}

/* ---- a chunk's text at once ------------------------------------------------------------ */

typedef struct {
    char *data;
    Py_ssize_t size, capacity;
} Text;

static int put(Text *t, const char *bytes, Py_ssize_t n) {
    if (t->size + n > t->capacity) {
        Py_ssize_t capacity = t->capacity ? t->capacity : 1 << 16;
        while (capacity < t->size + n)
            capacity *= 2;
        char *grown = PyMem_Realloc(t->data, (size_t)capacity);
        if (grown == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        t->data = grown;
        t->capacity = capacity;
    }
    memcpy(t->data + t->size, bytes, (size_t)n);
    t->size += n;
    return 0;
}

/* One column of a block: texts (a list of str) or numbers in a format. */
typedef struct {
    PyObject *texts;
    Py_buffer view;
    char kind;  /* 'f', 'i', 'u' for numbers; 0 for texts */
    int mode;
} Column;

enum { NOT_ASCII = 1 };

/* The ASCII text of a str, or NOT_ASCII (the caller falls back to Python). */
static int put_str(Text *t, PyObject *text) {
    if (!PyUnicode_Check(text)) {
        PyErr_SetString(PyExc_TypeError, "rows_text: every part and text must be a str");
        return -1;
    }
    if (!PyUnicode_IS_ASCII(text))
        return NOT_ASCII;
    return put(t, (const char *)PyUnicode_1BYTE_DATA(text), PyUnicode_GET_LENGTH(text));
}

static int put_cell(Text *t, Column *c, Py_ssize_t row) {
    if (c->kind == 0)
        return put_str(t, PyList_GET_ITEM(c->texts, row));
    char buf[64], *heap = NULL;
    Py_ssize_t length;
    if (c->kind == 'f') {
        length = float_text(((const double *)c->view.buf)[row], c->mode, buf, &heap);
        if (length < 0)
            return -1;
    } else {
        length = int_text(((const long long *)c->view.buf)[row], c->kind == 'i', buf);
    }
    int status = put(t, heap ? heap : buf, length);
    PyMem_Free(heap);
    return status;
}

/* rows_text(count, blocks): the text of `count` rows, each row written where its block puts
 * it. A block is (positions, parts, columns): int64 positions of its rows among the count,
 * the fixed parts around the cells (one more than columns), and columns that are each a list
 * of str or (values, mode): float64 values in a float_texts mode, or int64/uint64 values with
 * mode -1. Every position is taken once. None if any text is not ASCII (the caller then puts
 * the rows together itself). */
static PyObject *rows_text(PyObject *self, PyObject *args) {
    Py_ssize_t count;
    PyObject *blocks;
    if (!PyArg_ParseTuple(args, "nO!", &count, &PyList_Type, &blocks))
        return NULL;
    Py_ssize_t nblocks = PyList_GET_SIZE(blocks);
    Text *texts = PyMem_Calloc((size_t)(nblocks ? nblocks : 1), sizeof(Text));
    Py_ssize_t *start = PyMem_Malloc((size_t)(count ? count : 1) * sizeof(Py_ssize_t));
    Py_ssize_t *length = PyMem_Malloc((size_t)(count ? count : 1) * sizeof(Py_ssize_t));
    Py_ssize_t *owner = PyMem_Malloc((size_t)(count ? count : 1) * sizeof(Py_ssize_t));
    PyObject *result = NULL;
    int status = 0;
    if (texts == NULL || start == NULL || length == NULL || owner == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    for (Py_ssize_t i = 0; i < count; i++)
        owner[i] = -1;
    for (Py_ssize_t b = 0; b < nblocks && status == 0; b++) {
        PyObject *block = PyList_GET_ITEM(blocks, b), *positions, *parts, *columns;
        if (!PyArg_ParseTuple(block, "OO!O!;a block is (positions, parts, columns)",
                              &positions, &PyList_Type, &parts, &PyList_Type, &columns)) {
            status = -1;
            break;
        }
        Py_ssize_t width = PyList_GET_SIZE(columns);
        if (PyList_GET_SIZE(parts) != width + 1) {
            PyErr_SetString(PyExc_ValueError, "rows_text: one more part than columns");
            status = -1;
            break;
        }
        Py_buffer where;
        if (PyObject_GetBuffer(positions, &where, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
            status = -1;
            break;
        }
        Column *cols = PyMem_Calloc((size_t)(width ? width : 1), sizeof(Column));
        Py_ssize_t rows = where.len / 8, opened = 0;
        if (cols == NULL) {
            PyErr_NoMemory();
            status = -1;
        } else if (number_kind(&where) != 'i') {
            status = -1;
        }
        for (Py_ssize_t k = 0; k < width && status == 0; k++, opened++) {
            PyObject *column = PyList_GET_ITEM(columns, k), *values;
            if (PyList_Check(column)) {
                cols[k].texts = column;
                if (PyList_GET_SIZE(column) != rows) {
                    PyErr_SetString(PyExc_ValueError, "rows_text: a column of another length");
                    status = -1;
                }
                continue;
            }
            if (!PyArg_ParseTuple(column, "Oi;a column is a list of str or (values, mode)",
                                  &values, &cols[k].mode)
                || PyObject_GetBuffer(values, &cols[k].view,
                                      PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
                status = -1;
                break;
            }
            cols[k].kind = number_kind(&cols[k].view);
            if (cols[k].kind == 0 || cols[k].view.len / 8 != rows
                || (cols[k].kind == 'f' && (cols[k].mode < REPR_ROUND9 || cols[k].mode > FIXED6))) {
                if (cols[k].kind)
                    PyErr_SetString(PyExc_ValueError, "rows_text: a column of another length, "
                                    "or a float format that is not one");
                PyBuffer_Release(&cols[k].view);
                cols[k].kind = 0;
                cols[k].texts = NULL;
                status = -1;
            }
        }
        const long long *pos = (const long long *)where.buf;
        for (Py_ssize_t r = 0; r < rows && status == 0; r++) {
            if (pos[r] < 0 || pos[r] >= count || owner[pos[r]] != -1) {
                PyErr_SetString(PyExc_ValueError, "rows_text: a position outside the rows, "
                                "or taken twice");
                status = -1;
                break;
            }
            Py_ssize_t at = texts[b].size;
            for (Py_ssize_t k = 0; k <= width && status == 0; k++) {
                status = put_str(&texts[b], PyList_GET_ITEM(parts, k));
                if (status == 0 && k < width)
                    status = put_cell(&texts[b], &cols[k], r);
            }
            owner[pos[r]] = b;
            start[pos[r]] = at;
            length[pos[r]] = texts[b].size - at;
        }
        for (Py_ssize_t k = 0; k < opened && cols != NULL; k++)
            if (cols[k].kind)
                PyBuffer_Release(&cols[k].view);
        PyMem_Free(cols);
        PyBuffer_Release(&where);
    }
    if (status == NOT_ASCII) {
        result = Py_None;
        Py_INCREF(result);
        goto done;
    }
    if (status < 0)
        goto done;
    Py_ssize_t total = 0;
    for (Py_ssize_t i = 0; i < count; i++) {
        if (owner[i] == -1) {
            PyErr_SetString(PyExc_ValueError, "rows_text: a row no block writes");
            goto done;
        }
        total += length[i];
    }
    result = PyUnicode_New(total, 127);
    if (result == NULL)
        goto done;
    char *out = (char *)PyUnicode_1BYTE_DATA(result);
    for (Py_ssize_t i = 0; i < count; i++) {
        memcpy(out, texts[owner[i]].data + start[i], (size_t)length[i]);
        out += length[i];
    }
done:
    for (Py_ssize_t b = 0; texts != NULL && b < nblocks; b++)
        PyMem_Free(texts[b].data);
    PyMem_Free(texts);
    PyMem_Free(start);
    PyMem_Free(length);
    PyMem_Free(owner);
    return result;
}

/* ---- candump lines ------------------------------------------------------------------------ */

static int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* One line "(SECONDS) CHANNEL ID#DATA[ R|T]\n", fields apart by spaces, ASCII; 0 if the line
 * is anything else (the caller's Python reader, and python-can's, take those). */
static int candump_line(const char *s, Py_ssize_t n, double *stamp, long long *can_id,
                        unsigned char *extended, unsigned char *rx, long long *dlc,
                        unsigned char payload[8], const char **channel, Py_ssize_t *channel_len) {
    if (n && s[n - 1] == '\n') n--;
    if (n && s[n - 1] == '\r') n--;
    Py_ssize_t i = 0;
    if (i >= n || s[i] != '(') return 0;
    Py_ssize_t start = ++i, dots = 0;
    while (i < n && ((s[i] >= '0' && s[i] <= '9') || s[i] == '.')) dots += s[i++] == '.';
    Py_ssize_t digits = i - start;
    if (i >= n || s[i] != ')' || digits == 0 || digits > 40 || dots > 1 || s[start] == '.'
        || s[i - 1] == '.') return 0;
    char number[48];
    memcpy(number, s + start, (size_t)digits);
    number[digits] = '\0';
    *stamp = PyOS_string_to_double(number, NULL, NULL);
    if (*stamp == -1.0 && PyErr_Occurred()) { PyErr_Clear(); return 0; }
    i++;
    if (i >= n || s[i] != ' ') return 0;
    while (i < n && s[i] == ' ') i++;
    *channel = s + i;
    while (i < n && s[i] > ' ' && s[i] < 127) i++;
    *channel_len = s + i - *channel;
    if (*channel_len == 0 || i >= n || s[i] != ' ') return 0;
    while (i < n && s[i] == ' ') i++;
    Py_ssize_t id_start = i;
    long long ident = 0;
    while (i < n && hex_value(s[i]) >= 0) ident = ident * 16 + hex_value(s[i++]);
    Py_ssize_t id_len = i - id_start;
    if (id_len < 1 || id_len > 8 || i >= n || s[i] != '#') return 0;
    i++;
    Py_ssize_t bytes = 0;
    memset(payload, 0, 8);
    while (i + 1 < n && hex_value(s[i]) >= 0 && hex_value(s[i + 1]) >= 0) {
        if (bytes == 8) return 0;
        payload[bytes++] = (unsigned char)(hex_value(s[i]) * 16 + hex_value(s[i + 1]));
        i += 2;
    }
    *rx = 1;
    if (i < n) {  /* " R" / " T": the direction python-can's writer adds */
        if (s[i] != ' ') return 0;
        while (i < n && s[i] == ' ') i++;
        if (i + 1 != n) return 0;
        char d = s[i];
        if (d == 'T' || d == 't') *rx = 0;
        else if (d != 'R' && d != 'r') return 0;
    }
    *extended = id_len > 3;
    if (*extended && ident >= 0x20000000LL) return 0;  /* python-can's error-frame flag */
    *can_id = ident;
    *dlc = bytes;
    return 1;
}

/* candump(lines) -> None, or (stamps, ids, extended, rx, dlc, payloads, channel_index,
 * channels): bytes of float64, int64, uint8, uint8, int64, n x 8 uint8, int64, and the distinct
 * channel names in the order they first come. None when any line is not a plain one. */
static PyObject *candump(PyObject *self, PyObject *args) {
    PyObject *lines;
    if (!PyArg_ParseTuple(args, "O!", &PyList_Type, &lines))
        return NULL;
    Py_ssize_t count = PyList_GET_SIZE(lines);
    PyObject *columns[7] = {
        PyBytes_FromStringAndSize(NULL, count * 8), PyBytes_FromStringAndSize(NULL, count * 8),
        PyBytes_FromStringAndSize(NULL, count), PyBytes_FromStringAndSize(NULL, count),
        PyBytes_FromStringAndSize(NULL, count * 8), PyBytes_FromStringAndSize(NULL, count * 8),
        PyBytes_FromStringAndSize(NULL, count * 8)};
    PyObject *names = PyDict_New(), *channels = PyList_New(0), *result = NULL;
    for (int k = 0; k < 7; k++)
        if (columns[k] == NULL) goto done;
    if (names == NULL || channels == NULL) goto done;
    double *stamps = (double *)PyBytes_AS_STRING(columns[0]);
    long long *ids = (long long *)PyBytes_AS_STRING(columns[1]);
    unsigned char *extended = (unsigned char *)PyBytes_AS_STRING(columns[2]);
    unsigned char *rx = (unsigned char *)PyBytes_AS_STRING(columns[3]);
    long long *dlc = (long long *)PyBytes_AS_STRING(columns[4]);
    unsigned char *payloads = (unsigned char *)PyBytes_AS_STRING(columns[5]);
    long long *which = (long long *)PyBytes_AS_STRING(columns[6]);
    const char *last = NULL;  /* the previous line's channel (its line is kept by the list) */
    Py_ssize_t last_len = 0;
    for (Py_ssize_t i = 0; i < count; i++) {
        PyObject *line = PyList_GET_ITEM(lines, i);
        if (!PyUnicode_Check(line) || !PyUnicode_IS_ASCII(line)) {
            result = Py_None;
            goto done;
        }
        const char *channel;
        Py_ssize_t channel_len;
        if (!candump_line((const char *)PyUnicode_1BYTE_DATA(line), PyUnicode_GET_LENGTH(line),
                          &stamps[i], &ids[i], &extended[i], &rx[i], &dlc[i], payloads + 8 * i,
                          &channel, &channel_len)) {
            result = Py_None;
            goto done;
        }
        if (i && channel_len == last_len && memcmp(channel, last, (size_t)channel_len) == 0) {
            which[i] = which[i - 1];  /* the channel of the line before: most lines */
            continue;
        }
        last = channel;
        last_len = channel_len;
        PyObject *name = PyUnicode_FromStringAndSize(channel, channel_len);
        if (name == NULL) goto done;
        PyObject *index = PyDict_GetItemWithError(names, name);
        if (index == NULL) {
            if (PyErr_Occurred()) { Py_DECREF(name); goto done; }
            index = PyLong_FromSsize_t(PyList_GET_SIZE(channels));
            if (index == NULL || PyDict_SetItem(names, name, index) < 0
                || PyList_Append(channels, name) < 0) {
                Py_XDECREF(index);
                Py_DECREF(name);
                goto done;
            }
            Py_DECREF(index);
            index = PyDict_GetItemWithError(names, name);
        }
        Py_DECREF(name);
        which[i] = PyLong_AsLongLong(index);
    }
    result = Py_BuildValue("(OOOOOOOO)", columns[0], columns[1], columns[2], columns[3],
                           columns[4], columns[5], columns[6], channels);
done:
    if (result == Py_None)
        Py_INCREF(Py_None);
    for (int k = 0; k < 7; k++)
        Py_XDECREF(columns[k]);
    Py_XDECREF(names);
    Py_XDECREF(channels);
    return result;
}

static PyMethodDef methods[] = {
    {"float_texts", float_texts, METH_VARARGS,
     "float_texts(values, mode): each float64 as text; mode 0 repr(round(v, 9)), 1 repr(v), "
     "2 '{:12.6f}', 3 '{:.6f}'."},
    {"int_texts", int_texts, METH_VARARGS,
     "int_texts(values): str(v) of each int64 or uint64 value."},
    {"rows_text", rows_text, METH_VARARGS,
     "rows_text(count, blocks): the rows of every block, in their positions, as one str."},
    {"candump", candump, METH_VARARGS,
     "candump(lines): plain candump lines as columns, or None if any line is not plain."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_speedups", NULL, -1, methods};

PyMODINIT_FUNC PyInit__speedups(void) { return PyModule_Create(&module); }
