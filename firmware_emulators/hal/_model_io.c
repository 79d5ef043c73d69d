/* The binding's SPI and ADC: an encoder's frames and the cost of a transfer, a conversion's
 * code and what an input fault makes of its voltage, from the board model (model_spi.c,
 * model_adc.c), for the Python HAL's SpiMaster, AbsoluteEncoder and Adc (spi.py, encoder.py,
 * adc.py). */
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
