/* PALEXO Eq. 36, the asymmetric Stribeck friction model: one implementation, included by
 * the extension that gives it to Python (firmware_emulators/_friction.c: the firmware's
 * compensation, the host's fits) and by the PALExo plant's physics (its cylinders' true
 * friction). The order of the operations is Python's, so a result is the same to the bit as
 * the expression in firmware_emulators/stribeck.py's docstring evaluated by Python.
 *
 * params: fc+, fs+, alpha+, vs+, fc-, fs-, alpha-, vs- (motor torque units, r/min). */
#ifndef HIL_STRIBECK_H
#define HIL_STRIBECK_H

#include <math.h>

/* Python's x ** 2 calls the C library's pow(x, 2.0), which is not always x * x to the last
 * bit; a compiler folds pow(x, 2.0) into x * x unless the call goes through a pointer. */
static double (*volatile const py_pow)(double, double) = pow;

static inline double stribeck_value(const double params[8], double speed) {
    const double *side;
    double sign;
    if (speed > 0) {
        side = params;
        sign = 1.0;
    } else if (speed < 0) {
        side = params + 4;
        sign = -1.0;
    } else {
        return 0.0;
    }
    double fc = side[0], fs = side[1], alpha = side[2], vs = side[3];
    return (fc + (fs - fc) * exp(-py_pow(speed / vs, 2.0))) * sign + alpha * speed;
}

#endif
