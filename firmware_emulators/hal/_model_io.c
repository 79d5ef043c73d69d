/* The binding's SPI, ADC and SCI: an encoder's frames and the cost of a transfer, a
 * conversion's code and what an input fault makes of its voltage, a UART's FIFOs, from the
 * board model (model_spi.c, model_adc.c, model_sci.c), for the Python HAL's SpiMaster,
 * AbsoluteEncoder, Adc and Sci (spi.py, encoder.py, adc.py, sci.py). */
#include "_model.h"

/* encoder_next(angle_deg, zero_counts, fault, last) -> the 18-bit frame it sends next */
PyObject *model_encoder_next(PyObject *module, PyObject *args)
{
    (void)module;
    double angle;
    int zero, fault;
    unsigned long last;
    if (!PyArg_ParseTuple(args, "diik", &angle, &zero, &fault, &last)) return NULL;
    if (fault < ENCODER_OK || fault > ENCODER_CORDIC)
        return PyErr_Format(PyExc_ValueError, "encoder fault %d", fault);
    if (!isfinite(angle)) return PyErr_Format(PyExc_ValueError, "an angle of %R deg",
                                              PyTuple_GET_ITEM(args, 0));
    return PyLong_FromUnsignedLong(hil_encoder_next(angle, zero, fault, (uint32_t)last));
}

/* encode_frame(counts, status) -> the frame of a position and its status bits */
PyObject *model_encode_frame(PyObject *module, PyObject *args)
{
    (void)module;
    unsigned long counts, status;
    if (!PyArg_ParseTuple(args, "kk", &counts, &status)) return NULL;
    return PyLong_FromUnsignedLong(hil_encoder_encode((uint32_t)counts, (uint32_t)status));
}

/* spi_config(k, bit_rate, width); spi_charge(k, bits): a transfer's time to the running ISR */
PyObject *Model_spi_config(ModelObject *self, PyObject *args)
{
    int k, width;
    long long rate;
    if (!PyArg_ParseTuple(args, "iLi", &k, &rate, &width)) return NULL;
    if (k < 0 || k >= N_SPI || rate <= 0 || width < 1 || width > 16)
        return PyErr_Format(PyExc_ValueError, "SPI %d at %lld bit/s, %d-bit words", k, rate, width);
    hil_spi_config(&self->board, k, rate, width);
    Py_RETURN_NONE;
}

PyObject *Model_spi_charge(ModelObject *self, PyObject *args)
{
    int k, bits;
    if (!PyArg_ParseTuple(args, "ii", &k, &bits)) return NULL;
    if (k < 0 || k >= N_SPI || bits < 0) return PyErr_Format(PyExc_ValueError, "SPI %d", k);
    hil_spi_charge(&self->board, k, bits);
    Py_RETURN_NONE;
}

/* adc_code(volts) -> the 12-bit code; adc_fault_volts(mode, rate, since, now, volts) -> what
 * an input fault makes of volts (NaN: stuck), for the Python HAL's Adc (adc.py) */
PyObject *model_adc_code(PyObject *module, PyObject *arg)
{
    (void)module;
    double volts = PyFloat_AsDouble(arg);
    if (volts == -1.0 && PyErr_Occurred()) return NULL;
    return PyLong_FromLong(hil_adc_code(volts));
}

PyObject *model_adc_fault_volts(PyObject *module, PyObject *args)
{
    (void)module;
    int mode;
    double rate, volts;
    long long since, now;
    if (!PyArg_ParseTuple(args, "idLLd", &mode, &rate, &since, &now, &volts)) return NULL;
    return PyFloat_FromDouble(hil_adc_fault_volts(mode, rate, since, now, volts));
}

static int sci_module(int k)
{
    if (k >= 0 && k < N_SCI) return 0;
    PyErr_Format(PyExc_ValueError, "SCI %d (0..%d)", k, N_SCI - 1);
    return -1;
}

/* sci_attach(k, line, link_baud): its bytes go out as the host's send(line, ...) */
PyObject *Model_sci_attach(ModelObject *self, PyObject *args)
{
    int k, line;
    long long baud;
    if (!PyArg_ParseTuple(args, "iiL", &k, &line, &baud) || sci_module(k) < 0) return NULL;
    if (baud <= 0) return PyErr_Format(PyExc_ValueError, "a link at %lld baud", baud);
    hil_sci_attach(&self->board, k, line, baud);
    Py_RETURN_NONE;
}

PyObject *Model_sci_config(ModelObject *self, PyObject *args)
{
    int k;
    long long baud;
    if (!PyArg_ParseTuple(args, "iL", &k, &baud) || sci_module(k) < 0) return NULL;
    hil_sci_config(&self->board, k, baud);
    Py_RETURN_NONE;
}

/* sci_write(k, data, now) -> how many bytes fitted in the transmit FIFO */
PyObject *Model_sci_write(ModelObject *self, PyObject *args)
{
    int k;
    Py_buffer data;
    long long now;
    if (!PyArg_ParseTuple(args, "iy*L", &k, &data, &now)) return NULL;
    if (sci_module(k) < 0) {
        PyBuffer_Release(&data);
        return NULL;
    }
    if (!self->board.in_isr) self->board.now = now;
    int n = data.len > SCI_FIFO ? SCI_FIFO : (int)data.len;
    int accepted = hil_sci_write(&self->board, k, data.buf, n);
    PyBuffer_Release(&data);
    return model_done(self, PyLong_FromLong(accepted));
}

/* sci_levels(k, now) -> (transmit FIFO level, receive FIFO level) */
PyObject *Model_sci_levels(ModelObject *self, PyObject *args)
{
    int k;
    long long now;
    if (!PyArg_ParseTuple(args, "iL", &k, &now) || sci_module(k) < 0) return NULL;
    if (!self->board.in_isr) self->board.now = now;
    return Py_BuildValue("(ii)", hil_sci_tx_level(&self->board, k), self->board.sci[k].rx_n);
}

/* sci_read(k, limit) -> the bytes taken from the receive FIFO */
PyObject *Model_sci_read(ModelObject *self, PyObject *args)
{
    int k, limit;
    if (!PyArg_ParseTuple(args, "ii", &k, &limit) || sci_module(k) < 0) return NULL;
    uint8_t out[SCI_FIFO];
    int n = hil_sci_read(&self->board, k, out, limit < 0 ? 0 : limit > SCI_FIFO ? SCI_FIFO : limit);
    return PyBytes_FromStringAndSize((const char *)out, n);
}

/* sci_byte(k, byte): one received */
PyObject *Model_sci_byte(ModelObject *self, PyObject *args)
{
    int k, byte;
    if (!PyArg_ParseTuple(args, "ii", &k, &byte) || sci_module(k) < 0) return NULL;
    hil_sci_byte(&self->board, k, (uint8_t)byte);
    Py_RETURN_NONE;
}

/* sci_report(k) -> {"received", "overruns", "framing_errors"} */
PyObject *Model_sci_report(ModelObject *self, PyObject *arg)
{
    int k = (int)PyLong_AsLong(arg);
    if ((k == -1 && PyErr_Occurred()) || sci_module(k) < 0) return NULL;
    SciModule *s = &self->board.sci[k];
    return Py_BuildValue("{sKsKsK}", "received", (unsigned long long)s->received, "overruns",
                         (unsigned long long)s->overruns, "framing_errors",
                         (unsigned long long)s->framing_errors);
}
