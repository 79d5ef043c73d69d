/* The PALExo plant's physics in C: the wearer's motions, the legs' chain geometry, the four
 * chains (electric cylinder with Eq. 36 friction and Karnopp stiction, gas spring, three-stage
 * SEM, the far end's compliance) and what the sensors and the truth see.
 *
 * Why C: stepped every millisecond with four substeps, the same model in Python cost 0.12 CPU s
 * per bus second (docs/performance.md), most of the plant's process. The model is described in
 * firmware_emulators/plant/palexo/physics.py (the Python face: every number comes from
 * params.py and motions.py through configure()). Each expression keeps Python's order of
 * operations and calls the C library's functions that Python's math module calls, and
 * math.hypot is Python's own: the bus log and the truth are the same to the bit as the
 * Python model's were (compiled with -ffp-contract=off: no fused multiply-adds). */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdbool.h>

#include "../../stribeck.h"

enum { SWING, FRICTION, IDENTIFY, SQUAT, WALK, MOTIONS };
enum { CHAINS = 4, SEM_STAGES = 3, MAX_SUBSTEPS = 64 };
#define RECORD_VALUES 18
#define SENSOR_VALUES 29

typedef struct {
    double rod_mass, rod_damping, stroke_low, stroke_high, lead_m, newton_per_friction_unit,
        force_per_amp, current_limit, current_time_constant, friction_ripple,
        friction_ripple_period, rheostat_range, gas_spring_force, gas_spring_slope, thigh,
        shank, chain_fixed_length, exo_upper_mass, wearer_mass, g, swing_hz, swing_hip,
        squat_hz, squat_lean, gait_s, stance_fraction, friction_amplitude,
        friction_peak_speed, substep, stick_speed, adc_full_scale, rig_centre, identify_start;
    double friction[8];
    double sem_limit[SEM_STAGES], sem_stiffness[SEM_STAGES];
    double top[2][2], shoe[2][2];
} Constants;

static Constants K;
static bool configured = false;
static PyObject *py_hypot = NULL; /* math.hypot: Python's own, correctly rounded */

typedef struct {
    double hip, knee, ankle, abduction;
    bool on_ground;
} Leg;

typedef struct {
    Leg left, right;
    double back, upper_accel, hand;
} Pose;

typedef struct {
    double extension, inclination;
} Space;

static const Leg STAND = {0.0, 0.0, 0.0, 0.0, true};

/* Python's float % (the sign of the divisor) */
static double py_mod(double x, double y) {
    double mod = fmod(x, y);
    if (mod) {
        if ((y < 0) != (mod < 0)) {
            mod += y;
        }
    } else {
        mod = copysign(0.0, y);
    }
    return mod;
}

static double radians(double deg) { return deg * (Py_MATH_PI / 180.0); }

/* Python's min(a, b) and max(a, b): the first argument unless the second is smaller/larger */
static double py_min(double a, double b) { return b < a ? b : a; }
static double py_max(double a, double b) { return b > a ? b : a; }

/* ---- motions.py's motions ---- */

static Leg gait_leg(double phase) {
    Leg leg;
    if (phase < K.stance_fraction) {
        double u = phase / K.stance_fraction;
        leg.hip = 15.0 - 30.0 * u;
        leg.knee = 5.0 + 10.0 * sin(Py_MATH_PI * u);
        leg.ankle = leg.knee - leg.hip;
        leg.abduction = 2.0;
        leg.on_ground = true;
        return leg;
    }
    double u = (phase - K.stance_fraction) / (1 - K.stance_fraction);
    leg.hip = -15.0 + 30.0 * (1 - cos(Py_MATH_PI * u)) / 2;
    leg.knee = 5.0 + 50.0 * sin(Py_MATH_PI * u);
    leg.ankle = leg.knee - leg.hip - 10.0 * sin(Py_MATH_PI * u);
    leg.abduction = -2.0;
    leg.on_ground = false;
    return leg;
}

static Pose pose_at(int motion, double t) {
    Pose pose = {STAND, STAND, 0.0, 0.0, 0.0};
    switch (motion) {
    case SWING: {
        double w = 2 * Py_MATH_PI * K.swing_hz;
        double hip = K.swing_hip * sin(w * t);
        double knee = K.swing_hip / 2 * (1 - cos(w * t));
        pose.left = (Leg){hip, knee, knee - hip, 0.0, false};
        break;
    }
    case FRICTION: {
        double w = K.friction_peak_speed / K.friction_amplitude;
        pose.hand = K.friction_amplitude * sin(w * t);
        break;
    }
    case SQUAT: {
        double w = 2 * Py_MATH_PI * K.squat_hz;
        double lean = K.squat_lean * (1 - cos(w * t)) / 2;
        double beta = radians(lean);
        Leg leg = {lean, 2 * lean, lean, 0.0, true};
        double dbeta = radians(K.squat_lean) / 2 * w * sin(w * t);
        double ddbeta = radians(K.squat_lean) / 2 * w * w * cos(w * t);
        pose.left = pose.right = leg;
        pose.upper_accel = -0.9 * (cos(beta) * py_pow(dbeta, 2.0) + sin(beta) * ddbeta);
        break;
    }
    case WALK: {
        double phase = py_mod(t / K.gait_s, 1.0);
        double w = 4 * Py_MATH_PI / K.gait_s;
        pose.left = gait_leg(phase);
        pose.right = gait_leg(py_mod(phase + 0.5, 1.0));
        pose.back = 5.0;
        pose.upper_accel = -0.015 * w * w * cos(w * t);
        break;
    }
    default: /* IDENTIFY: nothing moves */
        break;
    }
    return pose;
}

/* ---- geometry.py's chains ---- */

static int hypot_py(double dx, double dy, double *out) {
    PyObject *args[2] = {PyFloat_FromDouble(dx), PyFloat_FromDouble(dy)};
    PyObject *result = NULL;
    if (args[0] != NULL && args[1] != NULL) {
        result = PyObject_Vectorcall(py_hypot, args, 2, NULL);
    }
    Py_XDECREF(args[0]);
    Py_XDECREF(args[1]);
    if (result == NULL) {
        return -1;
    }
    *out = PyFloat_AsDouble(result);
    Py_DECREF(result);
    return 0;
}

/* (relaxed extension, inclination) of a leg's front and rear chain */
static int leg_chains(double hip_deg, double knee_deg, double ankle_deg, Space out[2]) {
    double hip = radians(hip_deg), knee = radians(knee_deg);
    double ax = K.thigh * sin(hip) + K.shank * sin(hip - knee);
    double ay = -(K.thigh * cos(hip) + K.shank * cos(hip - knee));
    double foot = radians(hip_deg - knee_deg + ankle_deg);
    for (int k = 0; k < 2; k++) {
        double tx = K.top[k][0], ty = K.top[k][1], sx = K.shoe[k][0], sy = K.shoe[k][1];
        double bx = ax + sx * cos(foot) - sy * sin(foot);
        double by = ay + sx * sin(foot) + sy * cos(foot);
        double dx = bx - tx, dy = by - ty, length;
        if (hypot_py(dx, dy, &length) < 0) {
            return -1;
        }
        out[k].extension = length - K.chain_fixed_length;
        out[k].inclination = atan2(dx, -dy);
    }
    return 0;
}

static int spaces_at(int motion, const Pose *pose, Space out[CHAINS]) {
    if (motion == FRICTION || motion == IDENTIFY) {
        for (int k = 0; k < CHAINS; k++) {
            out[k] = (Space){K.rig_centre, 0.0};
        }
        out[0].extension = motion == FRICTION ? K.rig_centre + pose->hand : K.identify_start;
        return 0;
    }
    if (leg_chains(pose->left.hip, pose->left.knee, pose->left.ankle, out) < 0) {
        return -1;
    }
    return leg_chains(pose->right.hip, pose->right.knee, pose->right.ankle, out + 2);
}

/* ---- params.py's SEM ---- */

static double sem_force(double compression) {
    double sign = compression >= 0 ? 1.0 : -1.0;
    double left = fabs(compression), force = 0.0, start = 0.0;
    for (int k = 0; k < SEM_STAGES; k++) {
        double span = py_min(left, K.sem_limit[k] - start);
        force += span * K.sem_stiffness[k];
        left -= span;
        start = K.sem_limit[k];
        if (left <= 0) {
            break;
        }
    }
    return sign * force;
}

static double sem_compression(double force) {
    double sign = force >= 0 ? 1.0 : -1.0;
    double left = fabs(force), compression = 0.0, start = 0.0;
    for (int k = 0; k < SEM_STAGES; k++) {
        double stage_force = (K.sem_limit[k] - start) * K.sem_stiffness[k];
        if (left <= stage_force) {
            return sign * (compression + left / K.sem_stiffness[k]);
        }
        compression += K.sem_limit[k] - start;
        left -= stage_force;
        start = K.sem_limit[k];
    }
    return sign * compression;
}

/* ---- chain.py's chain ---- */

typedef struct {
    double x, v, current, z;
    bool has_z, gas_spring;
    double far_stiffness, far_damping;
} Chain;

static double ripple(double position) {
    return 1.0 + K.friction_ripple * sin(2 * Py_MATH_PI * position / K.friction_ripple_period);
}

static double chain_friction(const Chain *c, double speed) {
    double rpm = speed / K.lead_m * 60.0;
    return stribeck_value(K.friction, rpm) * K.newton_per_friction_unit * ripple(c->x);
}

static double breakaway(const Chain *c, double direction) {
    double level = direction > 0 ? K.friction[1] : K.friction[5];
    return level * K.newton_per_friction_unit * ripple(c->x);
}

static double gas_force(const Chain *c) {
    return c->gas_spring ? K.gas_spring_force - K.gas_spring_slope * (c->x - 0.1) : 0.0;
}

static double far_end(const Chain *c, double space) {
    return !c->has_z || !c->far_damping ? space : c->z;
}

static double move_far_end(Chain *c, double h, double space, double space_rate) {
    if (!c->far_damping) {
        return space;
    }
    double z = c->has_z ? c->z : space;
    double rate = space_rate + (sem_force(c->x - z) - c->far_stiffness * (z - space)) /
                                   c->far_damping;
    c->z = z + rate * h;
    c->has_z = true;
    return c->z;
}

/* substeps of h seconds; spaces[0] the far end's relaxed extension at the start, spaces[i]
 * at the end of substep i */
static void chain_advance(Chain *c, double h, double current_cmd, const double *spaces,
                          int substeps) {
    double cmd = py_max(-K.current_limit, py_min(K.current_limit, current_cmd));
    double lag = exp(-h / K.current_time_constant);
    for (int i = 1; i <= substeps; i++) {
        c->current = cmd + (c->current - cmd) * lag;
        double space = spaces[i];
        double far = move_far_end(c, h, space, (space - spaces[i - 1]) / h);
        double drive = K.force_per_amp * c->current + gas_force(c) - sem_force(c->x - far) -
                       K.rod_damping * c->v;
        if (fabs(c->v) < K.stick_speed && fabs(drive) <= breakaway(c, drive)) {
            c->v = 0.0;
        } else {
            double direction, friction;
            if (fabs(c->v) >= K.stick_speed) {
                direction = c->v;
                friction = fabs(chain_friction(c, c->v));
            } else { /* breaking away */
                direction = drive;
                friction = breakaway(c, drive);
            }
            double accel = (drive - copysign(friction, direction)) / K.rod_mass;
            double new_v = c->v + accel * h;
            if (c->v && new_v * c->v < 0) { /* friction cannot reverse the motion */
                new_v = 0.0;
            }
            c->v = new_v;
        }
        c->x += c->v * h;
        if (!(K.stroke_low <= c->x && c->x <= K.stroke_high)) { /* the end stops */
            c->x = py_min(py_max(c->x, K.stroke_low), K.stroke_high);
            c->v = 0.0;
        }
    }
}

/* ---- plant.py's plant ---- */

typedef struct {
    PyObject_HEAD
    int motion;
    double load, t;
    Chain chains[CHAINS];
    Pose pose;          /* at t */
    Space spaces[CHAINS]; /* at t */
} PlantObject;

static int need_configured(void) {
    if (!configured) {
        PyErr_SetString(PyExc_RuntimeError,
                        "_physics.configure() has not been called (import physics.py)");
        return -1;
    }
    return 0;
}

static int plant_init(PlantObject *self, PyObject *args, PyObject *kwargs) {
    static char *names[] = {"motion", "load", "far_stiffness", "far_damping", NULL};
    double stiffness, damping;
    if (need_configured() < 0 ||
        !PyArg_ParseTupleAndKeywords(args, kwargs, "iddd", names, &self->motion, &self->load,
                                     &stiffness, &damping)) {
        return -1;
    }
    if (self->motion < 0 || self->motion >= MOTIONS) {
        PyErr_Format(PyExc_ValueError, "motion %d: give 0..%d", self->motion, MOTIONS - 1);
        return -1;
    }
    bool rig = self->motion == FRICTION || self->motion == IDENTIFY;
    self->t = 0.0;
    self->pose = pose_at(self->motion, 0.0);
    if (spaces_at(self->motion, &self->pose, self->spaces) < 0) {
        return -1;
    }
    for (int k = 0; k < CHAINS; k++) {
        self->chains[k] = (Chain){self->spaces[k].extension, 0.0, 0.0, 0.0, false, !rig,
                                  stiffness, damping};
    }
    return 0;
}

static PyObject *float_tuple(const double *values, int count) {
    PyObject *out = PyTuple_New(count);
    for (int k = 0; out != NULL && k < count; k++) {
        PyObject *value = PyFloat_FromDouble(values[k]);
        if (value == NULL) {
            Py_CLEAR(out);
            break;
        }
        PyTuple_SET_ITEM(out, k, value);
    }
    return out;
}

static PyObject *plant_record(PlantObject *self) {
    const Pose *pose = &self->pose;
    double forces[CHAINS];
    for (int k = 0; k < CHAINS; k++) {
        const Chain *c = &self->chains[k];
        forces[k] = sem_force(c->x - far_end(c, self->spaces[k].extension));
    }
    double support = 0.0;
    const Leg *legs[CHAINS] = {&pose->left, &pose->left, &pose->right, &pose->right};
    for (int n = 0; n < CHAINS; n++) {
        if (legs[n]->on_ground && (self->motion == SQUAT || self->motion == WALK)) {
            support += forces[n] * cos(self->spaces[n].inclination);
        }
    }
    double upper = K.exo_upper_mass + self->load;
    double human = upper * (K.g + pose->upper_accel) - support;
    double on_feet = K.wearer_mass * (K.g + pose->upper_accel) + human;
    double right = !pose->left.on_ground ? 1.0 : !pose->right.on_ground ? 0.0 : 0.5;
    double values[RECORD_VALUES] = {
        self->t, human, on_feet / K.g, on_feet * right / K.g,
        pose->left.on_ground ? 1.0 : 0.0, pose->right.on_ground ? 1.0 : 0.0,
        forces[0], forces[1], forces[2], forces[3],
        pose->left.hip, pose->left.abduction, pose->left.knee, pose->left.ankle,
        pose->right.hip, pose->right.abduction, pose->right.knee, pose->right.ankle};
    return float_tuple(values, RECORD_VALUES);
}

/* advance(dt, currents): dt seconds on the four motors' commanded currents; the truth's
 * values at the new instant (plant_record) */
static PyObject *plant_advance(PlantObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "advance(dt, currents)");
        return NULL;
    }
    double dt = PyFloat_AsDouble(args[0]);
    if (dt == -1.0 && PyErr_Occurred()) {
        return NULL;
    }
    PyObject *seq = PySequence_Fast(args[1], "currents: a sequence of four numbers");
    if (seq == NULL) {
        return NULL;
    }
    double currents[CHAINS];
    int bad = PySequence_Fast_GET_SIZE(seq) != CHAINS;
    for (int k = 0; !bad && k < CHAINS; k++) {
        currents[k] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, k));
        bad = currents[k] == -1.0 && PyErr_Occurred();
    }
    Py_DECREF(seq);
    if (bad) {
        if (!PyErr_Occurred()) {
            PyErr_SetString(PyExc_ValueError, "currents: give one per motor (four)");
        }
        return NULL;
    }
    double t0 = self->t;
    double steps_f = py_max(1.0, rint(dt / K.substep));
    if (!(steps_f <= MAX_SUBSTEPS)) {
        PyErr_Format(PyExc_ValueError, "advance: %g s is more than %d substeps", dt,
                     MAX_SUBSTEPS);
        return NULL;
    }
    int steps = (int)steps_f;
    double h = dt / steps;
    Pose pose = self->pose;
    double series[CHAINS][MAX_SUBSTEPS + 1];
    for (int k = 0; k < CHAINS; k++) {
        series[k][0] = self->spaces[k].extension;
    }
    Space spaces[CHAINS];
    for (int i = 1; i <= steps; i++) {
        pose = pose_at(self->motion, i < steps ? t0 + i * h : t0 + dt);
        if (spaces_at(self->motion, &pose, spaces) < 0) {
            return NULL;
        }
        for (int k = 0; k < CHAINS; k++) {
            series[k][i] = spaces[k].extension;
        }
    }
    for (int k = 0; k < CHAINS; k++) {
        chain_advance(&self->chains[k], h, currents[k], series[k], steps);
    }
    self->t = t0 + dt;
    self->pose = pose;
    memcpy(self->spaces, spaces, sizeof spaces);
    return plant_record(self);
}

static double rheostat_volts(double compression) {
    double ratio = 0.5 + compression / (2 * K.rheostat_range);
    return K.adc_full_scale * py_min(1.0, py_max(0.0, ratio));
}

/* sensors(): what each board's pins see now, in physics.SENSORS' order */
static PyObject *plant_sensors(PlantObject *self, PyObject *unused) {
    (void)unused;
    double values[SENSOR_VALUES];
    int n = 0;
    for (int k = 0; k < CHAINS; k++) {
        values[n++] = self->chains[k].x;
        values[n++] = self->chains[k].v;
        values[n++] = self->chains[k].current;
    }
    for (int side = 0; side < 2; side++) {
        const Leg *leg = side == 0 ? &self->pose.left : &self->pose.right;
        for (int k = 2 * side; k < 2 * side + 2; k++) {
            const Chain *c = &self->chains[k];
            values[n++] = rheostat_volts(c->x - far_end(c, self->spaces[k].extension));
        }
        values[n++] = 1.0;
        values[n++] = leg->on_ground ? 1.0 : 0.0;
        values[n++] = leg->hip;
        values[n++] = leg->abduction;
        values[n++] = leg->knee;
        values[n++] = leg->ankle;
    }
    values[n++] = self->pose.back;
    return float_tuple(values, SENSOR_VALUES);
}

static PyObject *plant_get_t(PlantObject *self, void *closure) {
    (void)closure;
    return PyFloat_FromDouble(self->t);
}

static PyMethodDef plant_methods[] = {
    {"advance", (PyCFunction)(void (*)(void))plant_advance, METH_FASTCALL,
     "advance(dt, currents): step dt seconds; the truth's values at the new instant"},
    {"sensors", (PyCFunction)plant_sensors, METH_NOARGS, "the sensors' values now"},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef plant_getset[] = {
    {"t", (getter)plant_get_t, NULL, "bus time of the state, s", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject PlantType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "firmware_emulators.plant.palexo._physics.Plant",
    .tp_basicsize = sizeof(PlantObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Plant(motion, load, far_stiffness, far_damping): the four chains and the wearer",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)plant_init,
    .tp_methods = plant_methods,
    .tp_getset = plant_getset,
};

/* ---- module functions ---- */

static PyObject *space_pair(const Space *space) {
    return Py_BuildValue("(dd)", space->extension, space->inclination);
}

static PyObject *mod_chains(PyObject *module, PyObject *args) {
    (void)module;
    double hip, knee, ankle;
    Space out[2];
    if (need_configured() < 0 || !PyArg_ParseTuple(args, "ddd", &hip, &knee, &ankle) ||
        leg_chains(hip, knee, ankle, out) < 0) {
        return NULL;
    }
    PyObject *front = space_pair(&out[0]), *rear = space_pair(&out[1]);
    PyObject *list = front && rear ? PyList_New(2) : NULL;
    if (list == NULL) {
        Py_XDECREF(front);
        Py_XDECREF(rear);
        return NULL;
    }
    PyList_SET_ITEM(list, 0, front);
    PyList_SET_ITEM(list, 1, rear);
    return list;
}

static PyObject *mod_pose(PyObject *module, PyObject *args) {
    (void)module;
    int motion;
    double t;
    if (need_configured() < 0 || !PyArg_ParseTuple(args, "id", &motion, &t)) {
        return NULL;
    }
    if (motion < 0 || motion >= MOTIONS) {
        PyErr_Format(PyExc_ValueError, "motion %d: give 0..%d", motion, MOTIONS - 1);
        return NULL;
    }
    Pose p = pose_at(motion, t);
    return Py_BuildValue("(ddddO)(ddddO)ddd", p.left.hip, p.left.knee, p.left.ankle,
                         p.left.abduction, p.left.on_ground ? Py_True : Py_False, p.right.hip,
                         p.right.knee, p.right.ankle, p.right.abduction,
                         p.right.on_ground ? Py_True : Py_False, p.back, p.upper_accel, p.hand);
}

static PyObject *mod_sem_force(PyObject *module, PyObject *arg) {
    (void)module;
    double q = PyFloat_AsDouble(arg);
    if ((q == -1.0 && PyErr_Occurred()) || need_configured() < 0) {
        return NULL;
    }
    return PyFloat_FromDouble(sem_force(q));
}

static PyObject *mod_sem_compression(PyObject *module, PyObject *arg) {
    (void)module;
    double f = PyFloat_AsDouble(arg);
    if ((f == -1.0 && PyErr_Occurred()) || need_configured() < 0) {
        return NULL;
    }
    return PyFloat_FromDouble(sem_compression(f));
}

/* configure(**constants): every number of the model, by its name in lower case */
typedef struct {
    const char *name;
    double *into;
    int count; /* 1: a number; n: a flat sequence of n numbers */
} Field;

static int take_numbers(PyObject *value, double *into, int count, const char *name) {
    if (count == 1) {
        *into = PyFloat_AsDouble(value);
        return *into == -1.0 && PyErr_Occurred() ? -1 : 0;
    }
    PyObject *seq = PySequence_Fast(value, name);
    if (seq == NULL) {
        return -1;
    }
    int status = PySequence_Fast_GET_SIZE(seq) == count ? 0 : -1;
    for (int k = 0; status == 0 && k < count; k++) {
        into[k] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, k));
        status = into[k] == -1.0 && PyErr_Occurred() ? -1 : 0;
    }
    Py_DECREF(seq);
    if (status < 0 && !PyErr_Occurred()) {
        PyErr_Format(PyExc_ValueError, "configure: %s takes %d numbers", name, count);
    }
    return status;
}

static PyObject *mod_configure(PyObject *module, PyObject *args, PyObject *kwargs) {
    (void)module;
    Constants k = K;
    const Field fields[] = {
        {"rod_mass", &k.rod_mass, 1}, {"rod_damping", &k.rod_damping, 1},
        {"stroke_low", &k.stroke_low, 1}, {"stroke_high", &k.stroke_high, 1},
        {"lead_m", &k.lead_m, 1},
        {"newton_per_friction_unit", &k.newton_per_friction_unit, 1},
        {"force_per_amp", &k.force_per_amp, 1}, {"current_limit", &k.current_limit, 1},
        {"current_time_constant", &k.current_time_constant, 1},
        {"friction_ripple", &k.friction_ripple, 1},
        {"friction_ripple_period", &k.friction_ripple_period, 1},
        {"rheostat_range", &k.rheostat_range, 1},
        {"gas_spring_force", &k.gas_spring_force, 1},
        {"gas_spring_slope", &k.gas_spring_slope, 1}, {"thigh", &k.thigh, 1},
        {"shank", &k.shank, 1}, {"chain_fixed_length", &k.chain_fixed_length, 1},
        {"exo_upper_mass", &k.exo_upper_mass, 1}, {"wearer_mass", &k.wearer_mass, 1},
        {"g", &k.g, 1}, {"swing_hz", &k.swing_hz, 1}, {"swing_hip", &k.swing_hip, 1},
        {"squat_hz", &k.squat_hz, 1}, {"squat_lean", &k.squat_lean, 1},
        {"gait_s", &k.gait_s, 1}, {"stance_fraction", &k.stance_fraction, 1},
        {"friction_amplitude", &k.friction_amplitude, 1},
        {"friction_peak_speed", &k.friction_peak_speed, 1}, {"substep", &k.substep, 1},
        {"stick_speed", &k.stick_speed, 1}, {"adc_full_scale", &k.adc_full_scale, 1},
        {"rig_centre", &k.rig_centre, 1}, {"identify_start", &k.identify_start, 1},
        {"friction", k.friction, 8}, {"sem_limits", k.sem_limit, SEM_STAGES},
        {"sem_stiffnesses", k.sem_stiffness, SEM_STAGES}, {"top_anchors", &k.top[0][0], 4},
        {"shoe_anchors", &k.shoe[0][0], 4},
    };
    const int count = (int)(sizeof fields / sizeof fields[0]);
    if (PyTuple_GET_SIZE(args) != 0 || kwargs == NULL || PyDict_GET_SIZE(kwargs) != count) {
        PyErr_Format(PyExc_TypeError, "configure: give the model's %d constants by name",
                     count);
        return NULL;
    }
    for (int n = 0; n < count; n++) {
        PyObject *value = PyDict_GetItemString(kwargs, fields[n].name);
        if (value == NULL) {
            PyErr_Format(PyExc_TypeError, "configure: %s is missing", fields[n].name);
            return NULL;
        }
        if (take_numbers(value, fields[n].into, fields[n].count, fields[n].name) < 0) {
            return NULL;
        }
    }
    K = k;
    configured = true;
    Py_RETURN_NONE;
}

static PyMethodDef physics_methods[] = {
    {"configure", (PyCFunction)(void (*)(void))mod_configure, METH_VARARGS | METH_KEYWORDS,
     "configure(**constants): the model's numbers (physics.py gives them)"},
    {"chains", mod_chains, METH_VARARGS,
     "chains(hip, knee, ankle): (relaxed extension m, inclination rad) of the front and rear "
     "chain"},
    {"pose", mod_pose, METH_VARARGS,
     "pose(motion, t): (left leg), (right leg), back, upper_accel, hand"},
    {"sem_force", mod_sem_force, METH_O, "the SEM's force (N) at a compression (m)"},
    {"sem_compression", mod_sem_compression, METH_O, "the inverse of sem_force"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef physics_module = {
    PyModuleDef_HEAD_INIT, "_physics", "The PALExo plant's physics in C (physics.py).", -1,
    physics_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__physics(void) {
    if (PyType_Ready(&PlantType) < 0) {
        return NULL;
    }
    PyObject *math = PyImport_ImportModule("math");
    if (math == NULL) {
        return NULL;
    }
    py_hypot = PyObject_GetAttrString(math, "hypot");
    Py_DECREF(math);
    if (py_hypot == NULL) {
        return NULL;
    }
    PyObject *module = PyModule_Create(&physics_module);
    if (module == NULL) {
        return NULL;
    }
    Py_INCREF(&PlantType);
    if (PyModule_AddObject(module, "Plant", (PyObject *)&PlantType) < 0) {
        Py_DECREF(&PlantType);
        Py_DECREF(module);
        return NULL;
    }
    return module;
}
