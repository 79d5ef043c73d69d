"""The PALExo plant's physics: the model, and its one implementation in C (``_physics.c``).

The model (unchanged from its Python form, which the C replaced; docs/palexo.md):

- **The wearer** moves as :mod:`motions` describes, as functions of time (a kinematic input:
  nothing the device does changes it).
- **The legs' geometry** (sagittal): the hip joint is the origin; the thigh and shank hang at
  the hip flexion angle and bend by the knee angle; the shoe is flat when the ankle angle
  equals ``knee - hip``. Each chain runs from its anchor on the back frame to its anchor on the
  shoe; its length minus the fixed part is the cylinder extension at which the SEM is relaxed.
  The master firmware uses the same :func:`chains` to infer each chain's inclination from its
  angle sensors.
- **A chain**: the electric cylinder (PALEXO Eq. 13, with the Eq. 36 friction of the unit the
  plant has, ``params.TRUE_FRICTION``, rippling +-5 % along the stroke), the parallel gas
  spring and the three-stage series elastic module (SEM) in series with it. ``x`` is the
  cylinder's extension, ``space`` the extension at which the SEM would be relaxed. The SEM's
  compression is ``x - far end``; a compressed SEM pushes the rod back and the far end away.
  The far end is held through a compliance (a hand, a strapped foot, the harness: stiffness
  and damping towards ``space``; no damping = rigid). Integration is semi-implicit Euler at
  :data:`SUBSTEP` with Karnopp's stiction (the rod stays stuck while the net force is below
  the breakaway friction), so the discontinuity of Eq. 36 at zero speed does not chatter; the
  driver's current loop is first order; the stroke's ends stop the rod.
- **What the sensors see** (:data:`SENSORS`) and **the truth** (:data:`TRUTH`): the rod's
  position, speed and current per motor; the SEM rheostats' volts; the shoe switches; the
  joint encoders; the upper body's support (the chains' forces along their inclination, feet
  on the ground), the wearer's force and the weight scale's reading.

Why C: stepped every millisecond in four substeps, the Python model cost 0.12 CPU s per bus
second, nearly all of the plant's process (docs/performance.md). Every number comes from
:mod:`params` and :mod:`motions` (:func:`configure`, at import); the C keeps Python's order of
operations and the C library's functions Python's ``math`` calls (``math.hypot`` is Python's
own), so the bus logs and the truth stayed the same to the bit.
"""

from __future__ import annotations

from firmware_emulators.plant.palexo import _physics
from firmware_emulators.plant.palexo import motions as M
from firmware_emulators.plant.palexo import params as P
from firmware_emulators.plant.palexo.motions import LegPose, Pose

SUBSTEP = 0.000_25  # s
STICK_SPEED = 1e-4  # m/s
ADC_FULL_SCALE = 3.0
RIG_CENTRE = 0.1  # m, the friction rig's mid-stroke
IDENTIFY_START = 0.02  # m: the identification's strokes go out from near the retracted end
MOTORS = ("MotorL1", "MotorL2", "MotorR1", "MotorR2")  # left front/rear, right front/rear
JOINTS = ("hip", "abduction", "knee", "ankle")

#: what each board's pins see, in the order of ``Plant.sensors()``
SENSORS: tuple[str, ...] = (
    *(f"{motor}.{what}" for motor in MOTORS for what in ("position", "speed", "current")),
    *(name for side in "LR" for name in (
        f"Info{side}.sem1", f"Info{side}.sem2", f"Info{side}.wearer_on_shoe",
        f"Info{side}.shoe_on_ground", *(f"Angle{side}{k}.angle0" for k in range(1, 5)))),
    "AngleBack.angle0")
#: the truth's columns, in the order of ``Plant.advance()``'s values
TRUTH: tuple[str, ...] = (
    "t", "human_force", "scale_kg", "right_foot_kg", "left_on_ground", "right_on_ground",
    *(f"{m}.sem_force" for m in MOTORS),
    *(f"{side}.{joint}" for side in ("left", "right") for joint in JOINTS))


def configure() -> None:
    """Give the C model its numbers (done once, at import)."""
    top, shoe = P.TOP_ANCHORS, P.SHOE_ANCHORS
    _physics.configure(
        rod_mass=P.ROD_MASS, rod_damping=P.ROD_DAMPING, stroke_low=P.STROKE[0],
        stroke_high=P.STROKE[1], lead_m=P.LEAD_M,
        newton_per_friction_unit=P.NEWTON_PER_FRICTION_UNIT, force_per_amp=P.FORCE_PER_AMP,
        current_limit=P.CURRENT_LIMIT, current_time_constant=P.CURRENT_TIME_CONSTANT,
        friction_ripple=P.FRICTION_RIPPLE, friction_ripple_period=P.FRICTION_RIPPLE_PERIOD,
        rheostat_range=P.RHEOSTAT_RANGE, gas_spring_force=P.GAS_SPRING_FORCE,
        gas_spring_slope=P.GAS_SPRING_SLOPE, thigh=P.THIGH, shank=P.SHANK,
        chain_fixed_length=P.CHAIN_FIXED_LENGTH, exo_upper_mass=P.EXO_UPPER_MASS,
        wearer_mass=P.WEARER_MASS, g=P.G, swing_hz=M.SWING_HZ, swing_hip=M.SWING_HIP,
        squat_hz=M.SQUAT_HZ, squat_lean=M.SQUAT_LEAN, gait_s=M.GAIT_S,
        stance_fraction=M.STANCE_FRACTION, friction_amplitude=M.FRICTION_AMPLITUDE,
        friction_peak_speed=M.FRICTION_PEAK_SPEED, substep=SUBSTEP, stick_speed=STICK_SPEED,
        adc_full_scale=ADC_FULL_SCALE, rig_centre=RIG_CENTRE, identify_start=IDENTIFY_START,
        friction=P.TRUE_FRICTION.as_list(),
        sem_limits=[limit for limit, _ in P.SEM_STAGES],
        sem_stiffnesses=[stiffness for _, stiffness in P.SEM_STAGES],
        top_anchors=[*top[0], *top[1]], shoe_anchors=[*shoe[0], *shoe[1]])


configure()
Plant = _physics.Plant


def sem_force(compression: float) -> float:
    """The SEM's force (N, positive when compressed) at ``compression`` (m)."""
    return _physics.sem_force(compression)


def sem_compression(force: float) -> float:
    """The inverse of :func:`sem_force`."""
    return _physics.sem_compression(force)


def chains(hip_deg: float, knee_deg: float, ankle_deg: float) -> list[tuple[float, float]]:
    """(relaxed extension m, inclination from vertical rad) of a leg's front and rear chain."""
    return _physics.chains(hip_deg, knee_deg, ankle_deg)


def pose_at(motion: str, t: float) -> Pose:
    """What the wearer (or the rig's hand) does in ``motion`` at ``t`` seconds."""
    left, right, back, upper_accel, hand = _physics.pose(M.MOTIONS.index(motion), t)
    return Pose(LegPose(*left), LegPose(*right), back, upper_accel, hand)
