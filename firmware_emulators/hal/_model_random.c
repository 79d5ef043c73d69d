/* The binding's Random: a board's seeded generator (model_random.c) for the Python HAL, whose
 * Board.rng puts random.Random's methods on it (hal/noise.py), and its noisy ADC conversion. */
#include "_model.h"

typedef struct {
    PyObject_HEAD
    HilRandom rng;
} RandomObject;

/* Random(key): seeded as random.seed(n) seeds, ``key`` the 32-bit words of n, least
 * significant first, as little-endian bytes */
static int Random_init(RandomObject *self, PyObject *args, PyObject *kwds)
{
    Py_buffer key;
    static char *names[] = {"key", NULL};
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "y*:Random", names, &key)) return -1;
    if (key.len % 4) {
        PyBuffer_Release(&key);
        PyErr_SetString(PyExc_ValueError, "a seed key is whole 32-bit words");
        return -1;
    }
    size_t n = (size_t)key.len / 4;
    uint32_t *words = PyMem_Malloc((n ? n : 1) * sizeof *words);
    if (words == NULL) {
        PyBuffer_Release(&key);
        PyErr_NoMemory();
        return -1;
    }
    const uint8_t *bytes = key.buf;
    for (size_t i = 0; i < n; i++)
        words[i] = (uint32_t)bytes[4 * i] | (uint32_t)bytes[4 * i + 1] << 8 |
                   (uint32_t)bytes[4 * i + 2] << 16 | (uint32_t)bytes[4 * i + 3] << 24;
    hil_random_seed(&self->rng, words, n);
    PyMem_Free(words);
    PyBuffer_Release(&key);
    return 0;
}

static PyObject *Random_u32(RandomObject *self, PyObject *unused)
{
    (void)unused;
    return PyLong_FromUnsignedLong(hil_random_u32(&self->rng));
}

static PyObject *Random_random(RandomObject *self, PyObject *unused)
{
    (void)unused;
    return PyFloat_FromDouble(hil_random_double(&self->rng));
}

static PyObject *Random_gauss(RandomObject *self, PyObject *args)
{
    double mu, sigma;
    if (!PyArg_ParseTuple(args, "dd:gauss", &mu, &sigma)) return NULL;
    return PyFloat_FromDouble(hil_random_gauss(&self->rng, mu, sigma));
}

static PyObject *Random_adc_code(RandomObject *self, PyObject *args)
{
    double volts, noise;
    if (!PyArg_ParseTuple(args, "dd:adc_code", &volts, &noise)) return NULL;
    return PyLong_FromLong(hil_adc_noisy_code(&self->rng, volts, noise));
}

static PyMethodDef Random_methods[] = {
    {"u32", (PyCFunction)Random_u32, METH_NOARGS, "the next 32 bits (getrandbits(32))"},
    {"random", (PyCFunction)Random_random, METH_NOARGS, "random.random()"},
    {"gauss", (PyCFunction)Random_gauss, METH_VARARGS, "gauss(mu, sigma): random.gauss()"},
    {"adc_code", (PyCFunction)Random_adc_code, METH_VARARGS,
     "adc_code(volts, noise_v): a conversion's code with its noise"},
    {NULL, NULL, 0, NULL},
};

PyTypeObject RandomType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "firmware_emulators.hal._model.Random",
    .tp_basicsize = sizeof(RandomObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Random(key): a board's seeded generator (c_board/src/model_random.c)",
    .tp_methods = Random_methods,
    .tp_init = (initproc)Random_init,
    .tp_new = PyType_GenericNew,
};
