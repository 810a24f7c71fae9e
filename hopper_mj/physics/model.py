"""Build the MuJoCo hopper with MjSpec from :class:`~hopper_mj.physics.params.HopperParams`.

(Over 500 lines because the mechanism is built in one place, part by part in build order:
bodies, contacts of the three kinds, drive, sensors, the suction's numeric, the keyframe.)

The builder is the single source of truth; the canonical files in ``models/`` are written
from it by :func:`write_canonical` (a test checks they match). Frames (SI, radians):

- world: z up, gravity -z; +x is the reduced model's forward direction; the camera looks
  along +y (it sees the x-z plane of the recoil circle, as in the paper's photographs).
- body ``platform`` (joint ``root``: free, or ``root_x``/``root_z`` slides for
  ``joint="planar"``): origin at the centre of the foam box geom ``base``.
- body ``motor``: welded to the platform, origin on the motor axis, which is along y.
- body ``rotor``: hinge ``rotor_hinge`` about +y through the motor axis; the eccentric mass
  sits at (0, 0, r_e) in the rotor frame, so at hinge angle q it is at r_e (sin q, 0, cos q)
  from the axis and, in free space, the platform accelerates as A omega^2 (sin q, 0, cos q):
  q = tau + phi0 reproduces the forcing cos(tau + phi0) in z and sin(tau + phi0) in x of
  Eqs. (ddotz) and (x).
- site ``led`` at the pinhole of the LED geom ``led_lamp``, facing the camera (-y).
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import scipy.linalg

from hopper_core import paper
from hopper_mj.io import atomic_write_bytes
from hopper_mj.physics import aero, native
from hopper_mj.physics import bed as hbed
from hopper_mj.physics.bed import (
    add_bed,
    bed_layers,
    contact_cell_m,
    contact_elevation,
    shape_layer,
)
from hopper_mj.physics.params import HopperParams
from hopper_mj.physics.surface import BED_GEOM, CONTACT_BED_GEOM, BedSurface, bed_normal

MODELS_DIR = Path(__file__).resolve().parents[2] / "models"
CANONICAL_FILES = {"hopper.xml": False, "scene_plane.xml": True}  # file -> with the bed

# Names the renderer and the recorder rely on.
PLATFORM, ROOT, BASE, MOTOR, ROTOR = "platform", "root", "base", "motor", "rotor"
HINGE, ACTUATOR, LED_SITE, LED_GEOM = "rotor_hinge", "rotor_drive", "led", "led_lamp"
KEYFRAME = "start"
IMPRATIO = 10.0  # frictional-to-normal impedance ratio (see build_spec)
CONTACT_SENSOR = "bed_contact"
CONTACT_SPHERE = "contact_{}"  # base_contact="spheres": contact_0 ... contact_{n*n-1}

# The constant-speed drive (the paper's fixed omega): a flywheel armature on the hinge plus a
# gentle phase-locked servo, because RK4 is explicit (why: models/README.md, "Drive").
DRIVE_FLYWHEEL_RATIO = 1.0e4  # flywheel inertia / rotor inertia
DRIVE_SPEED_TIME_S = 0.01  # the speed error relaxes in this time
DRIVE_PHASE_RATE_1_S = 50.0  # kp = DRIVE_PHASE_RATE_1_S kv
ACT_RANGE_RAD = 1.0e9  # the integrated phase reference; ~5e5 s of running at 285 Hz

MOUNT_THICKNESS_M = 2.0e-3  # foam block + tape beside each flat motor face (our estimate)
LED_RADIUS_M = 1.5e-3  # a 3 mm LED (Sec. 2: "small clear blue LED")
LED_HALF_LENGTH_M = 2.0e-3


@dataclass(frozen=True)
class Layout:
    """Where the parts sit, in the platform frame (derived from the params)."""

    motor_axis_m: tuple[float, float, float]
    mount_y_m: float  # |y| of the mounting-block centres relative to the motor axis
    mount_half_m: tuple[float, float, float]
    led_pos_m: tuple[float, float, float]
    led_site_m: tuple[float, float, float]
    rotor_geom_radius_m: float
    rotor_geom_half_length_m: float
    mount_mass_kg: tuple[float, float]  # (+y block, -y block)

    @classmethod
    def of(cls, p: HopperParams) -> Layout:
        top = 0.5 * p.platform_thickness_m
        ox, oy = p.motor_offset_m
        axis = (ox, oy, top + p.motor_height_m)
        mount_half = (0.4 * p.motor_diameter_m, 0.5 * MOUNT_THICKNESS_M,
                      0.4 * p.motor_diameter_m)
        mount_y = 0.5 * p.motor_thickness_m + 0.5 * MOUNT_THICKNESS_M
        led_y = oy - (0.5 * p.motor_thickness_m + MOUNT_THICKNESS_M + LED_HALF_LENGTH_M + 0.5e-3)
        led = (ox, led_y, top + LED_RADIUS_M)
        site = (ox, led_y - LED_HALF_LENGTH_M, top + LED_RADIUS_M)
        r_g = 0.6 * min(p.rotor_radius_m, 0.5 * p.motor_diameter_m - p.rotor_radius_m)
        # The fixings are split between the two blocks so that, with the LED in front
        # (-y), the centre of mass stays in the rotor's plane (no roll/yaw forcing from the
        # recoil); if the LED is too heavy for that, the -y block gets nothing.
        moment = p.led_mass_kg * (oy - led_y)  # LED moment about the rotor plane, kg m
        diff = min(moment / mount_y, p.fixings_mass_kg)
        masses = (0.5 * (p.fixings_mass_kg + diff), 0.5 * (p.fixings_mass_kg - diff))
        return cls(axis, mount_y, mount_half, led, site, r_g, 0.3 * p.motor_thickness_m, masses)


def rotor_inertia_kg_m2(p: HopperParams) -> float:
    """Moment of inertia of the eccentric rotor about the hinge (a small y-cylinder at r_e)."""
    lay = Layout.of(p)
    return p.rotor_mass_kg * (p.rotor_radius_m**2 + 0.5 * lay.rotor_geom_radius_m**2)


def drive_armature_kg_m2(p: HopperParams) -> float:
    """The flywheel inertia (hinge armature) of the constant-speed drive; 0 for "dc"."""
    return DRIVE_FLYWHEEL_RATIO * rotor_inertia_kg_m2(p) if p.drive == "constant" else 0.0


def drive_gains(p: HopperParams) -> tuple[float, float]:
    """(kp N m/rad, kv N m s/rad) of the constant-speed drive for this rotor."""
    inertia = rotor_inertia_kg_m2(p) + drive_armature_kg_m2(p)
    kv = inertia / DRIVE_SPEED_TIME_S
    return DRIVE_PHASE_RATE_1_S * kv, kv


_Y_AXIS_QUAT = [math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0]  # turns a geom's z axis onto -y


def build_spec(params: HopperParams | None = None, *, scene: bool = True,
               suction_plugin: bool = False) -> mujoco.MjSpec:
    """The MjSpec of the hopper; ``scene=True`` adds the bed, light and camera.

    ``scene=False`` is the mechanism alone in free space (no bed; the suction field says
    "no bed", so the callback applies nothing). ``suction_plugin=True`` (with a scene) adds
    an instance of the engine plugin "hopper.suction" (:func:`add_suction_plugin`), which
    applies the suction inside any MuJoCo that has loaded the native library; the models
    :func:`build_model` makes for simulations leave it out (the callback applies it there).
    """
    p = HopperParams() if params is None else params
    spec = mujoco.MjSpec()
    spec.modelname = "hopper_scene" if scene else "hopper"
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    opt = spec.option
    opt.timestep = resolved_timestep_s(p)
    opt.integrator = mujoco.mjtIntegrator.mjINT_RK4  # conserves momentum; see the drive
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    # Friction as stiff as Coulomb's rule: with impratio 1 the soft granular-bed contact lets
    # the base slide under the motor's 285 Hz load at |F_t| = 0.60 N (mu = 0.7; MuJoCo issue
    # #2638's kind of slip); impratio 10 restores |F_t| = mu N exactly (tests/test_simulate).
    opt.impratio = IMPRATIO
    # Cold-started constraint solver: each step depends on the state alone, so a run split
    # into chunks (mujoco.rollout) or replayed from a saved state is bit-identical.
    opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_WARMSTART)
    opt.gravity = [0.0, 0.0, -p.gravity_m_s2]
    solref = (p.resolved_solref_timeconst_s, p.resolved_solref_dampratio)
    lay = Layout.of(p)

    spec.add_material(name="foam", rgba=[0.95, 0.55, 0.65, 1.0])
    spec.add_material(name="metal", rgba=[0.7, 0.7, 0.72, 1.0], specular=0.8)
    spec.add_material(name="brass", rgba=[0.8, 0.65, 0.3, 1.0])
    spec.add_material(name="tape", rgba=[0.85, 0.85, 0.8, 1.0])
    spec.add_material(name="led_glow", rgba=[0.2, 0.4, 1.0, 1.0], emission=1.0)

    contact_bed_geom = BED_GEOM  # the geom the mechanism collides with
    if scene:
        if p.bed == "plane":
            bed = add_bed(spec, kind="plane", substrate=p.substrate, mu=p.mu, solref=solref)
            if p.resolved_contact == "winkler":  # the law's force replaces MuJoCo's contact
                bed.contype = bed.conaffinity = 0
                # so no constraint is left (no other geom collides, no limit, equality or
                # friction loss): skipping the empty stage gives the same bits (bench_step.py)
                opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
        else:
            layers = bed_layers(p)
            grid, elev = layers.grid, layers.elevation
            touched = contact_elevation(p, layers)
            add_bed(spec, kind="heightfield", substrate=p.substrate, mu=p.mu, solref=solref,
                    height_m=-start_support_m(p, grid, elev if touched is None else touched),
                    grid=grid, elevation=elev, contact_elevation=touched,
                    shape=shape_layer(p))
            if touched is not None:
                contact_bed_geom = CONTACT_BED_GEOM
        spec.worldbody.add_light(name="sun", pos=[0, -0.3, 0.5], dir=[0, 0.5, -1],
                                 type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)

    z0 = 0.5 * p.platform_thickness_m + p.initial_gap_m
    platform = spec.worldbody.add_body(name=PLATFORM, pos=[0.0, 0.0, z0])
    if p.joint == "free":
        platform.add_freejoint(name=ROOT)
    else:
        for name, axis in ((ROOT + "_x", [1, 0, 0]), (ROOT + "_z", [0, 0, 1])):
            platform.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
    spheres = p.resolved_base_contact != "box"
    platform.add_geom(
        name=BASE, type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.5 * p.platform_length_m, 0.5 * p.platform_width_m, 0.5 * p.platform_thickness_m],
        mass=p.platform_mass_kg, friction=[p.mu, 0.0, 0.0], condim=3, solref=list(solref),
        material="foam", **({"contype": 0, "conaffinity": 0} if spheres else {}),
    )
    if spheres:
        # The base's contact with a rough bed: massless spheres whose bottoms are the
        # underside (docs/heightfield.md: box-vs-heightfield keeps 50 contacts row by row);
        # with "envelope" they touch the bed's upper envelope over their cell of the base
        radius = p.resolved_contact_sphere_radius_m
        for k, pos in enumerate(contact_sphere_positions(p)):
            platform.add_geom(
                name=CONTACT_SPHERE.format(k), type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[radius, 0, 0], pos=list(pos), mass=0.0, density=0.0,
                friction=[p.mu, 0.0, 0.0], condim=3, solref=list(solref), group=3,
                rgba=[0.9, 0.5, 0.6, 1.0],
            )
    ax, ay, az = lay.motor_axis_m
    for sign, name, mass in ((1, "mount_pos", lay.mount_mass_kg[0]),
                             (-1, "mount_neg", lay.mount_mass_kg[1])):
        platform.add_geom(
            name=name, type=mujoco.mjtGeom.mjGEOM_BOX, size=list(lay.mount_half_m),
            pos=[ax, ay + sign * lay.mount_y_m, 0.5 * p.platform_thickness_m
                 + lay.mount_half_m[2]],
            mass=mass, contype=0, conaffinity=0, material="tape",
        )
    platform.add_geom(
        name=LED_GEOM, type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[LED_RADIUS_M, LED_HALF_LENGTH_M, 0], pos=list(lay.led_pos_m), quat=_Y_AXIS_QUAT,
        mass=p.led_mass_kg, contype=0, conaffinity=0, material="led_glow",
    )
    platform.add_site(name=LED_SITE, pos=list(lay.led_site_m), size=[0.4e-3, 0, 0],
                      rgba=[0.6, 0.8, 1.0, 1.0])
    if scene:
        # looks along +y at the x-z plane of the recoil circle, following the platform
        platform.add_camera(name="side", pos=[0.0, -0.15, 0.0], xyaxes=[1, 0, 0, 0, 0, 1],
                            mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM)

    motor = platform.add_body(name=MOTOR, pos=[ax, ay, az])
    motor.add_geom(
        name="motor_case", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[0.5 * p.motor_diameter_m, 0.5 * p.motor_thickness_m, 0], quat=_Y_AXIS_QUAT,
        mass=p.motor_case_mass_kg, contype=0, conaffinity=0, material="metal",
    )
    rotor = motor.add_body(name=ROTOR)
    rotor.add_joint(name=HINGE, type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0],
                    armature=drive_armature_kg_m2(p))
    rotor.add_geom(
        name="eccentric", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[lay.rotor_geom_radius_m, lay.rotor_geom_half_length_m, 0],
        pos=[0.0, 0.0, p.rotor_radius_m], quat=_Y_AXIS_QUAT, mass=p.rotor_mass_kg,
        contype=0, conaffinity=0, material="brass",
    )

    act = spec.add_actuator(name=ACTUATOR, target=HINGE, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
    act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    if p.drive == "constant":
        # An integrated-velocity servo: act = integral of ctrl (= omega) is the phase
        # reference, force = kp (act - q) - kv qdot; act starts kv omega / kp ahead of q so
        # that at q = omega t + phi0 the servo torque is zero.
        kp, kv = drive_gains(p)
        act.dyntype = mujoco.mjtDyn.mjDYN_INTEGRATOR
        act.gainprm[0] = kp
        act.biasprm[:3] = [0.0, -kp, -kv]
        act.actlimited = True
        act.actrange = [-ACT_RANGE_RAD, ACT_RANGE_RAD]
    else:
        # DC motor: torque = stall (ctrl - qdot / omega_free), ctrl = 1 at the params'
        # voltage; up to the paper's highest voltage's free-running frequency ratio, so that
        # the voltage can be raised (hopper_mj.engine.stepper.Stepper.voltage_v).
        tau = p.stall_torque_n_m
        act.dyntype = mujoco.mjtDyn.mjDYN_NONE
        act.gainprm[0] = tau
        act.biasprm[:3] = [0.0, 0.0, -tau / p.omega_rad_s]
        act.ctrllimited = True
        top_hz = max(paper.FREQUENCY_AT_VOLTAGE_HZ.values())
        act.ctrlrange = [0.0, max(1.0, top_hz / p.resolved_frequency_hz)]

    if p.resolved_contact in ("rigid", "hard"):
        _rigid_contact(spec, p)
    size = aero.numeric_size(p.resolved_aero_patches**2, len(winkler_points(p)),
                             p.resolved_suction_model == "field")
    spec.add_numeric(name=aero.NUMERIC_NAME, size=size, data=[0.0] * size)
    # the trial compiles read ids and settle the start in free space: no bed surface needed
    with hbed.stand_in_hfields(spec):
        _fill_aero_numeric(spec, p, scene=scene)
        _add_sensors(spec, scene=scene, contact_bed_geom=contact_bed_geom)
        qpos, qvel, actv, ctrl = start_state(p, spec.compile())
    spec.add_key(name=KEYFRAME, qpos=qpos, qvel=qvel, act=actv, ctrl=ctrl)
    if suction_plugin and scene:
        add_suction_plugin(spec)  # after the start state: its free-space settling has none
    return spec


SUCTION_PLUGIN_INSTANCE = "suction"


def add_suction_plugin(spec: mujoco.MjSpec) -> None:
    """Add an instance of the engine plugin "hopper.suction" to ``spec``: the suction law
    of the ``hopper_aero`` numeric, applied by MuJoCo itself in every passive-force stage
    (the same C code as the callback, which stands down on such a model). Loads the native
    library, which registers the plugin (:func:`hopper_mj.physics.native.load_plugin`)."""
    native.library()
    spec.activate_plugin(native.SUCTION_PLUGIN)
    spec.add_plugin(name=SUCTION_PLUGIN_INSTANCE, plugin_name=native.SUCTION_PLUGIN, active=1)


# The velocity-level contacts (contact="rigid" or "hard"): the constraint damping b = 1/dt
# stops the approach in a step; a weak spring (overdamped, ratio 10) returns the one step's
# penetration within a motor period.
HARD_STIFFNESS_FRACTION = 0.01  # k = HARD_STIFFNESS_FRACTION b^2 / 4
HARD_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)  # impedance at MuJoCo's maximum everywhere
COULOMB_PLUGIN = "hopper.coulomb"
FRICTION_PLACEHOLDER_N = 1e-12  # makes MuJoCo build the x slide's friction-loss row


def _rigid_contact(spec: mujoco.MjSpec, p: HopperParams) -> None:
    """contact="hard": MuJoCo's velocity-level contact with its friction cone. "rigid": the
    same contact frictionless (condim 1), with Euler steps and Coulomb friction mu N of the
    previous step's normal force on the x slide (the "hopper.coulomb" plugin of the native
    library): MuJoCo's convex friction makes a sliding contact lift off at mu times the
    slip speed (docs/crosscheck/README.md), which the 2D model's Eq. (du) does not."""
    b = 1.0 / resolved_timestep_s(p)
    solref = [-HARD_STIFFNESS_FRACTION * b * b / 4, -b]
    for geom in (spec.geom(BASE), spec.geom(hbed.BED_GEOM)):
        geom.solref = solref
        geom.solimp = list(HARD_SOLIMP)
        if p.contact == "rigid":
            geom.condim = 1
    if p.contact != "rigid":
        return
    native.library()  # registers the plugin
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    slide = spec.joint(ROOT + "_x")
    slide.frictionloss = FRICTION_PLACEHOLDER_N
    slide.solref_friction = [-1.0, -b]
    slide.solimp_friction = list(HARD_SOLIMP)
    spec.activate_plugin(COULOMB_PLUGIN)
    plugin = spec.add_plugin(name="bed_friction", plugin_name=COULOMB_PLUGIN, active=1)
    plugin.config = {"friction_joint": ROOT + "_x", "normal_joint": ROOT + "_z",
                     "mu": repr(float(p.mu))}


def _add_sensors(spec: mujoco.MjSpec, *, scene: bool,
                 contact_bed_geom: str = BED_GEOM) -> None:
    """What a run records, as MuJoCo sensors (:data:`SENSORS`): computed inside every step
    for the state at its start, so mujoco.rollout returns them for every step at no Python
    cost. With a bed, the bed contact (with the geom ``contact_bed_geom`` the mechanism
    collides with): number of contacts found and their net force (world frame, from bed
    to mechanism)."""
    obj = mujoco.mjtObj
    sens = mujoco.mjtSensor
    for name, (stype, otype, oname) in {
        "platform_pos": (sens.mjSENS_FRAMEPOS, obj.mjOBJ_XBODY, PLATFORM),
        "platform_quat": (sens.mjSENS_FRAMEQUAT, obj.mjOBJ_XBODY, PLATFORM),
        "platform_linvel": (sens.mjSENS_FRAMELINVEL, obj.mjOBJ_XBODY, PLATFORM),
        "platform_angvel": (sens.mjSENS_FRAMEANGVEL, obj.mjOBJ_XBODY, PLATFORM),
        "led_pos": (sens.mjSENS_FRAMEPOS, obj.mjOBJ_SITE, LED_SITE),
        "rotor_phase": (sens.mjSENS_JOINTPOS, obj.mjOBJ_JOINT, HINGE),
        "rotor_rate": (sens.mjSENS_JOINTVEL, obj.mjOBJ_JOINT, HINGE),
    }.items():
        spec.add_sensor(name=name, type=stype, objtype=otype, objname=oname)
    if scene:
        spec.add_sensor(name=CONTACT_SENSOR, type=sens.mjSENS_CONTACT,
                        objtype=obj.mjOBJ_GEOM, objname=contact_bed_geom,
                        reftype=obj.mjOBJ_XBODY, refname=PLATFORM,
                        intprm=[3, 3, 1])  # data="found force", reduce="netforce", num=1


def contact_sphere_positions(p: HopperParams) -> np.ndarray:
    """Centres (n*n, 3), platform frame, of the base's contact spheres (n = contact_spheres),
    bottoms on the underside: for base_contact="envelope" at the centres of n x n equal
    cells of the base (see :func:`contact_cell_m`), for "spheres" an n x n grid inset by
    one radius from the edges."""
    r = p.resolved_contact_sphere_radius_m
    n = p.contact_spheres
    if p.resolved_base_contact == "envelope":
        cx, cy = contact_cell_m(p)
        xs = -0.5 * p.platform_length_m + cx * (np.arange(n) + 0.5)
        ys = -0.5 * p.platform_width_m + cy * (np.arange(n) + 0.5)
    else:
        xs = np.linspace(-0.5 * p.platform_length_m + r, 0.5 * p.platform_length_m - r, n)
        ys = np.linspace(-0.5 * p.platform_width_m + r, 0.5 * p.platform_width_m - r, n)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    return np.stack([gx.ravel(), gy.ravel(),
                     np.full(n * n, -0.5 * p.platform_thickness_m + r)], axis=1)


def start_support_m(p: HopperParams, grid: hbed.Grid, elev: np.ndarray) -> float:
    """Elevation (m) at which the level base, centred at x = y = 0, rests on the surface
    ``elev`` it collides with: the highest contact sphere's support, or for the box the
    highest vertex under it. The builder lowers the bed by this, so the base starts
    initial_gap_m above its rest."""
    if p.resolved_base_contact != "box":
        pos = contact_sphere_positions(p)
        r = p.resolved_contact_sphere_radius_m
        return float(np.max(hbed.sphere_support_m(grid, elev, pos[:, :2], r)))
    x, y = grid.x_m, grid.y_m
    cols = np.abs(x) <= 0.5 * p.platform_length_m
    rows = np.abs(y) <= 0.5 * p.platform_width_m
    return float(elev[np.ix_(rows, cols)].max())


def _fill_aero_numeric(spec: mujoco.MjSpec, p: HopperParams, *, scene: bool) -> None:
    """Write the suction law into the ``hopper_aero`` numeric (ids from a trial compile)."""
    model = spec.compile()
    body_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, PLATFORM)
    # the gaps are measured to the surface the base rests on (BedSurface.from_model)
    surface = BedSurface.from_model(model) if scene else BedSurface("none")
    shape_id = surface.shape.geom_id if surface.shape is not None else -1
    on = p.aero
    winkler = None
    if p.resolved_contact == "winkler":  # (no bed without a scene: then it applies nothing)
        lys = p.bed_contact
        winkler = aero.WinklerBed(stiffness_n_m=lys.stiffness_n_m,
                                  damping_n_s_m=lys.damping_n_s_m, mu=p.mu,
                                  shear_damping_n_s_m=lys.shear_damping_n_s_m,
                                  points=winkler_points(p))
    data = aero.pack(
        winkler=winkler,
        body_id=body_id, bed_geom_id=surface.geom_id, shape_geom_id=shape_id,
        mass_kg=p.mass_kg, omega_rad_s=p.omega_rad_s,
        alpha_z=p.resolved_alpha_z if on else 0.0, alpha_x=p.alpha_x if on else 0.0,
        amplitude_m=p.amplitude_m, cutoff=p.cutoff, h=p.resolved_h_m,
        patches=aero.patch_grid(p.platform_length_m, p.platform_width_m,
                                p.platform_thickness_m, p.resolved_aero_patches),
        suction_model=p.resolved_suction_model,
    )
    spec.numeric(aero.NUMERIC_NAME).data = data.tolist()


def winkler_points(p: HopperParams) -> np.ndarray:
    """The Winkler bed's points (m, 4) on the base underside (platform frame, area weights;
    none unless contact="winkler"): the centres of winkler_points x winkler_points equal
    cells, as the suction's patches."""
    if p.resolved_contact != "winkler":
        return np.zeros((0, aero.PATCH_STRIDE))
    return aero.patch_grid(p.platform_length_m, p.platform_width_m, p.platform_thickness_m,
                           p.winkler_points)


def start_state(p: HopperParams, model: mujoco.MjModel | None = None
                ) -> tuple[list[float], list[float], list[float], list[float]]:
    """(qpos, qvel, act, ctrl) of the start: ``initial_gap_m`` above the bed, level (the free
    platform on a sloped bed: parallel to its grade, the gap along the grade's normal), the
    rotor at phase phi0 and speed omega, and the platform on its free-space recoil orbit.

    The closed form puts the platform on the recoil circle, velocity -A omega (cos q, 0,
    -sin q), so the total momentum is zero (Eq. 1). A rotor whose axis is above the
    platform's centre of mass also rocks the platform; started from rest, that rocking
    (and the first-order error of one step at omega dt ~ 0.04) would add a constant
    spin and drift. With ``model`` given, one motor period is simulated in free space and
    the period-mean platform angular velocity and centre-of-mass velocity are subtracted
    (:func:`_settle_twist`), so the start is on the periodic free-space orbit.
    """
    q0 = p.phi0_rad
    w = p.omega_rad_s
    z0 = 0.5 * p.platform_thickness_m + p.initial_gap_m
    vx, vz = -p.amplitude_m * w * math.cos(q0), p.amplitude_m * w * math.sin(q0)
    if p.joint == "free":
        # rotated about y by -grade (uphill +x end up); the recoil velocity turns with it
        c, s = math.cos(math.radians(p.bed_slope_deg)), math.sin(math.radians(p.bed_slope_deg))
        half = math.radians(p.bed_slope_deg) / 2
        qpos = [0.0 - s * z0, 0.0, c * z0, math.cos(half), 0.0, 0.0 - math.sin(half), 0.0, q0]
        qvel = [c * vx - s * vz, 0.0, s * vx + c * vz, 0.0, 0.0, 0.0, w]
    else:
        # slide joints measure from the body's spec position z = T/2 + initial_gap_m
        qpos = [0.0, 0.0, q0]
        qvel = [vx, vz, w]
    if p.drive == "constant":
        kp, kv = drive_gains(p)
        act, ctrl = [q0 + kv * w / kp], [w]
    else:
        act, ctrl = [], [1.0]
    if model is not None:
        qvel = _settle_twist(p, model, qpos, qvel, act, ctrl)
    return qpos, qvel, act, ctrl


def _settle_twist(p: HopperParams, model: mujoco.MjModel, qpos: list[float],
                  qvel: list[float], act: list[float], ctrl: list[float]) -> list[float]:
    """Correct the platform twist so that its period means vanish in free space.

    The total momentum is conserved (RK4), so the centre-of-mass velocity is zeroed exactly
    at t = 0 after each correction of the platform's period-mean angular velocity (which
    is measured over one simulated period; three passes leave < 1e-6 of it).
    """
    m = copy.copy(model)
    m.opt.gravity[:] = 0.0
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    d = mujoco.MjData(m)
    n = max(1, round(2 * math.pi / (p.omega_rad_s * resolved_timestep_s(p))))
    v = np.array(qvel, dtype=float)
    lin = [0, 1, 2] if p.joint == "free" else [0, 1]
    com_axes = [0, 1, 2] if p.joint == "free" else [0, 2]

    def start() -> None:
        mujoco.mj_resetData(m, d)
        d.qpos[:], d.qvel[:], d.ctrl[:] = qpos, v, ctrl
        d.act[:] = act
        mujoco.mj_forward(m, d)

    def zero_com_velocity() -> None:
        start()
        mujoco.mj_subtreeVel(m, d)
        v[lin] -= d.subtree_linvel[0][com_axes]

    zero_com_velocity()
    if p.joint == "free":
        for _ in range(3):
            start()
            ang_vel = np.zeros(3)
            for _ in range(n):
                mujoco.mj_step(m, d)
                ang_vel += d.qvel[3:6] / n
            v[3:6] -= ang_vel
            zero_com_velocity()
    return v.tolist()


def build_model(params: HopperParams | None = None, *, scene: bool = True,
                **kwargs: Any) -> mujoco.MjModel:
    """The compiled MjModel of ``params`` (or of ``HopperParams(**kwargs)``)."""
    if params is not None and kwargs:
        raise ValueError("give either params or keyword parameters, not both")
    p = params if params is not None else HopperParams(**kwargs)
    model = hbed.compile_spec(build_spec(p, scene=scene))  # a sweep's bed is mounted once
    check_suction_stability(p, model)
    return model


RK4_STABILITY_LIMIT = 2.785
"""RK4 is stable for a decay rate lambda with lambda dt below this (its stability interval
on the negative real axis); the suction is an explicit force, so its fastest decay rate
must stay below it."""


def decay_rates_1_s(model: mujoco.MjModel) -> tuple[float, float]:
    """The fastest decay rates (1/s) the explicit dashpots can give the mechanism, (the
    suction's, the Winkler bed's with the suction beside it): the largest generalized
    eigenvalue of (D, M) at the start keyframe, with M the mass matrix and D the damping
    matrix of the suction at full strength (cutoff 1: the base touching the bed), plus on the
    bed its dashpots with every point touching: Lysmer's c along the normal and Hall's c_t
    along the bed (the friction below Coulomb's limit). 0 for what the model does not have."""
    law = aero.AeroLaw.from_model(model)
    if law is None or law.bed.kind == "none":
        return 0.0, 0.0
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key(KEYFRAME).id)
    mujoco.mj_forward(model, d)
    b = law.body_id
    rot = d.xmat[b].reshape(3, 3)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, d, mass)
    jac = np.zeros((3, model.nv))

    def damping(points: np.ndarray, gain: np.ndarray) -> np.ndarray:
        out = np.zeros((model.nv, model.nv))
        for pos, weight in zip(points[:, :3], points[:, 3], strict=True):
            mujoco.mj_jac(model, d, jac, None, d.xpos[b] + rot @ pos, b)
            out += weight * (jac.T @ gain @ jac)
        return out

    def rate(total: np.ndarray) -> float:
        return float(scipy.linalg.eigh(total, mass, eigvals_only=True).max())

    n = bed_normal(law.bed, d.xpos[b][None, :2])[0]
    normal, tangent = np.outer(n, n), np.eye(3) - np.outer(n, n)
    suction, suction_damping = 0.0, np.zeros((model.nv, model.nv))
    if law.alpha_z != 0 or law.alpha_x != 0:
        suction_damping = _suction_damping(model, d, law)
        suction = rate(suction_damping)
    bed = 0.0
    if law.winkler is not None:  # below Coulomb's limit the friction is Hall's dashpot c_t
        w = law.winkler
        bed = rate(damping(w.points, w.damping_n_s_m * normal + w.shear_damping_n_s_m * tangent)
                   + suction_damping)
    return suction, bed


def _suction_damping(model: mujoco.MjModel, d: mujoco.MjData, law: aero.AeroLaw) -> np.ndarray:
    """The suction's damping matrix (nv, nv) at full strength: -d(generalized force)/d(qvel)
    of the law itself (local or field) with the base at d's pose and every patch on the bed
    (gap 0), column by column; the law is linear in the velocity at fixed gaps."""
    b = law.body_id
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    mujoco.mj_jac(model, d, jacp, jacr, d.xpos[b], b)
    xmat = d.xmat[b].reshape(3, 3)
    lowest = float((xmat[2] @ law.patch_pos_m.T).min())  # the patches' lowest lever, z
    at = np.array([d.xpos[b][0], d.xpos[b][1], law.bed.height_m - lowest - 1e-3])
    out = np.zeros((model.nv, model.nv))
    for i in range(model.nv):
        r, f = law.patch_forces(at, xmat, jacp[:, i], jacr[:, i])
        out[:, i] = -(jacp.T @ f.sum(axis=1) + jacr.T @ np.cross(r.T, f.T).sum(axis=0))
    return 0.5 * (out + out.T)  # symmetric to rounding (the field's C_bed is)


WINKLER_RATE_FRACTION = 0.9
"""The default timestep puts the Winkler bed's decay rate (its dashpots and the suction's
together: :func:`decay_rates_1_s`) times dt at this fraction of :data:`RK4_STABILITY_LIMIT`.
Past the limit RK4 rocks a resting platform (benchmarks/rest_rocking.py on poppy seeds at
5.5 V: 2.99 and 3.52 rock, 2.55 does not); the rest is a margin for the rate's change with
the pose, which the start keyframe does not see (up to 2.9 %)."""


def resolved_timestep_s(p: HopperParams) -> float:
    """``p.timestep_s`` if given, else the largest step the rules allow: ``p.timestep_cap_s``
    (the motor, MuJoCo's soft contact) and on the Winkler bed the dashpots' rate x dt at
    :data:`WINKLER_RATE_FRACTION` of RK4's limit in this model, floored to 2 digits (so MJCF
    keeps it exact)."""
    return p.timestep_s if p.timestep_s is not None else _default_timestep_s(p)


@functools.lru_cache(maxsize=256)
def _default_timestep_s(p: HopperParams) -> float:
    def floored(dt: float) -> float:
        exponent = math.floor(math.log10(dt)) - 1
        return float(f"{math.floor(dt / 10.0**exponent)}e{exponent}")

    dt = p.timestep_cap_s
    if p.resolved_contact == "winkler":  # the rate does not depend on the step it is built at
        probe = hbed.compile_spec(build_spec(dataclasses.replace(p, timestep_s=floored(dt))))
        rate = decay_rates_1_s(probe)[1]
        if rate > 0:
            dt = min(dt, WINKLER_RATE_FRACTION * RK4_STABILITY_LIMIT / rate)
    return floored(dt)


def check_suction_stability(p: HopperParams, model: mujoco.MjModel) -> None:
    """ValueError unless the explicit dashpots' fastest decay rates times the timestep are
    inside RK4's stability interval, :data:`RK4_STABILITY_LIMIT` (an explicit force that
    strong would run away, or ring): the suction's, and the Winkler bed's with the suction
    beside it (:func:`decay_rates_1_s`)."""
    suction, bed = decay_rates_1_s(model)
    dt = resolved_timestep_s(p)
    if suction * dt >= RK4_STABILITY_LIMIT:  # the suction's own first: it names its cause
        raise ValueError(
            f"alpha_x={p.alpha_x:g}, alpha_z={p.resolved_alpha_z:g} give the suction a decay "
            f"rate of {suction:.3g} /s: with timestep_s={dt:g}, rate x timestep = "
            f"{suction * dt:.3g}, above RK4's stability limit {RK4_STABILITY_LIMIT} for this "
            f"explicit force; lower alpha_x/alpha_z about "
            f"{suction * dt / RK4_STABILITY_LIMIT:.3g}-fold, or use timestep_s < "
            f"{RK4_STABILITY_LIMIT / suction:.3g}")
    if bed * dt >= RK4_STABILITY_LIMIT:
        raise ValueError(
            f"timestep_s={dt:g} is too coarse for the Winkler bed's dashpots at "
            f"bed_shear_wave_speed_m_s={p.bed_shear_wave_speed_m_s:g}: their decay rate "
            f"{bed:.3g} /s (with the suction's) x timestep = {bed * dt:.3g}, above RK4's "
            f"stability limit {RK4_STABILITY_LIMIT}; use timestep_s < "
            f"{RK4_STABILITY_LIMIT / bed:.2g}, or leave it None")


def to_xml(params: HopperParams | None = None, *, scene: bool = True,
           suction_plugin: bool | None = None) -> str:
    """MJCF text of the model for MuJoCo tools (``MjModel.from_xml_string``, the viewer).

    ``suction_plugin`` (None: with the scene) carries the engine plugin "hopper.suction",
    so the file simulates the suction wherever the native library is loaded
    (:func:`hopper_mj.physics.native.load_plugin`); without it, plain MuJoCo runs the model
    with no suction at all.
    """
    with_plugin = scene if suction_plugin is None else suction_plugin
    spec = build_spec(params, scene=scene, suction_plugin=with_plugin)
    hbed.embed_hfield_data(spec)  # a heightfield's elevations into the text
    return spec.to_xml()


def write_canonical(directory: str | Path = MODELS_DIR) -> list[Path]:
    """Write the canonical default-parameter models (``hopper.xml``, ``scene_plane.xml``)."""
    out = []
    for name, scene in CANONICAL_FILES.items():
        path = Path(directory) / name
        atomic_write_bytes(path, to_xml(HopperParams(), scene=scene).encode())
        out.append(path)
    return out


def total_mass_kg(model: mujoco.MjModel) -> float:
    """Mass of everything that moves (all bodies but the world)."""
    return float(np.sum(model.body_mass[1:]))
