"""A platform that flexes along the travel (issue 12: a trial, not the model)

    .venv/bin/python benchmarks/flexible_platform_trial.py [--duration-s 2] [--out FILE.md]

Does flexure make the centred motor the fastest? The model's foam platform is rigid, and
in it a motor moved off-centre along the travel is faster than the centred one
(docs/validation.md, "O9 across the motor's placement"), against the paper's "the fastest
mechanisms have stiff platforms, and motors mounted low and centered on the platform", where
it also says "if the platform is too thin, it flexes and this can prevent locomotion if the
corners vibrate and dig into the medium" (Sec. 2). A centred motor leaves two short
overhangs of foam; moved 1 cm along the travel it leaves one of 2.5 cm, and a cantilever's
first frequency goes as 1 / length^2.

The trial splits the foam along the travel into three rigid pieces: a strip under the motor
as wide as the motor's case (which stiffens the foam it is taped to) and the two overhangs,
each a rigid wing on a hinge about y at the strip's edge, at the foam's mid-plane. The hinge
spring matches the wing's first bending frequency as a uniform cantilever of length l,
f_1 = (1.875^2 / 2 pi) sqrt(E I / (m' l^4)): a rigid bar of the same mass on a hinge
spring k has f = (1 / 2 pi) sqrt(3 k / (m' l^3)), so k = (1.875^4 / 3) E I / l, with
I = W t^3 / 12 (Timoshenko, Vibration Problems in Engineering, 4th ed. (1974), Sec. 5.3).
The hinge's dashpot gives the foam's loss factor eta at the motor's frequency, c = eta k / omega.

E, the foam's Young's modulus, is scanned: a closed-cell foam of relative density
rho / rho_s = 20.8 / 920 = 0.023 (polyethylene) has E / E_s = phi^2 (rho / rho_s)^2 +
(1 - phi) rho / rho_s (Gibson & Ashby, Cellular Solids, 2nd ed. (1997), Eq. 5.12), i.e.
0.5-5 MPa for E_s 0.2-1 GPa and a face share phi 0.6-0.9; expanded polystyrene of the same
density is quoted at 3-7 MPa. A foam's loss coefficient is about its solid's (Gibson &
Ashby, Sec. 5.7): ~0.1 for polyethylene, a few 0.01 for polystyrene (Ashby, Materials
Selection in Mechanical Design, 4th ed. (2011), Fig. 4.9, the loss-coefficient chart); the
trial takes 0.1 and reruns the softest foam at 0.03 and 0.3. Flexure about x (across the
travel) is left out.

The suction and the Winkler bed are the model's own law (hopper_mj.physics.aero.AeroLaw), its
8 x 8 patches and 8 x 8 points each assigned to the piece it lies under and applied to that
piece's body, in a Python ``mjcb_passive`` that replaces the model's. The reference, "rigid",
is the same three pieces welded (no hinges): the same discretisation. The timestep is the
model's or smaller, so that a wing's explicit bed dashpot and spring stay resolved (the wings
are light: 60-160 mg). Poppy seeds at 5.5 V, free joint, seed 0, the model's alpha_x (0) and
bed (V_s 12.6 m/s); the gait is measured as the other trials do (events from contact).

With --tilt-shares the centred platform runs (seeds 0-2, the model's seeded start) with the
air's tilt share beta in place of the local law's 1 (benchmarks/tilt_film_trial.py): the
suction each patch feels from its velocity relative to the strip's frame origin (the
platform's tilt and the foam's bending together) is scaled by beta, evaluated at each step's
start and held through its RK4 stages as qfrc_applied, as tilt_film_trial.py does. Two
shares: the incompressible bed's 8/15, and the compressible bed's at the motor's frequency
with its weaker heave (alpha_z x Re F / F(0), the share against that heave;
benchmarks/bed_share_trial.py); the local law's 1 from the same seeds beside. The bending
gets the tilt's share: a bent base's own share is not computed, so the trial asks whether
the foam's bending and its loss keep the platform flat where the rigid one rocks, not how
flat.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any

import bed_share_trial
import mujoco
import numpy as np
import tilt_film_trial
from tilt_film_trial import BETA_BED
from trial_common import (
    LOCAL_LAW,
    command_line,
    finish,
    parse_args,
    per_seed_cells,
    run_parallel,
    step_gait,
)

from hopper_core.validate import check_real
from hopper_mj.engine.stepper import base_gap_m, start_data
from hopper_mj.engine.trajectory import TRANSIENT_TAU, attitude_rad
from hopper_mj.physics import aero, native
from hopper_mj.physics import bed as hbed
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams
from hopper_mj.physics.surface import BedSurface

CANTILEVER_ROOT = 1.875104  # the first root of 1 + cos x cosh x = 0 (clamped-free beam)
FOAM_MODULI_PA = (1e6, 3e6, 8e6)  # across the range of the docstring
LOSS_FACTOR = 0.1
LOSS_FACTORS_SENSITIVITY = (0.03, 0.3)  # polystyrene's to a lossy polyethylene's (docstring)
SENSITIVITY_MODULUS_PA = 1e6  # the softest foam, where the loss factor matters most
SENSITIVITY_OFFSETS_M = (0.0, -10e-3)  # centred, and the offset whose overhang resonates
SHARE_SEEDS = (0, 1, 2)  # --tilt-shares: the seeded starts of the other trials
OFFSETS_ALONG_M = (0.0, -10e-3, -5e-3, 5e-3, 10e-3)  # as docs/validation.md's O9 scan
PATCHES = 8  # suction patches and bed points a side: 5 mm cells, whole cells on each piece
WINGS = ("wing_rear", "wing_front")
STABLE_RATE = 1.0  # largest (explicit rate) x dt kept on a wing (RK4's bound is ~2.8)
RIGID_FREQUENCY_RATIO = 10.0  # an overhang this much stiffer than the motor is fast: welded


def hinge_stiffness_n_m_rad(modulus_pa: float, p: HopperParams, length_m: float) -> float:
    """k = (1.875^4 / 3) E I / l, I = W t^3 / 12: the hinge spring of a rigid wing of length
    l with the first frequency of the uniform foam cantilever it stands for."""
    inertia = p.platform_width_m * p.platform_thickness_m**3 / 12.0
    return CANTILEVER_ROOT**4 / 3.0 * modulus_pa * inertia / length_m


def cantilever_frequency_hz(modulus_pa: float, p: HopperParams, length_m: float) -> float:
    """f_1 = (1.875^2 / 2 pi) sqrt(E I / (m' l^4)) of a uniform foam overhang of length l."""
    inertia = p.platform_width_m * p.platform_thickness_m**3 / 12.0
    per_length = p.foam_density_kg_m3 * p.platform_width_m * p.platform_thickness_m
    return (CANTILEVER_ROOT**2 / (2.0 * math.pi)
            * math.sqrt(modulus_pa * inertia / (per_length * length_m**4)))


def bending_pitch_dashpot_n_m_s(modulus_pa: float, p: HopperParams, length_m: float,
                                 hinge_x_m: float, loss_factor: float) -> float:
    """The pitch dashpot (N m s/rad) that one overhang's bending loss puts on the rigid
    platform pitching at the motor's omega: the wing (I_w = m l^2 / 3 about its hinge, spring
    k, dashpot c = eta k / omega) driven by the pitch, I_w phi'' + c phi' + k phi =
    -(I_w + m (l / 2) x_h) theta'' (x_h the hinge's lever about the pitch axis), takes
    c |phi|^2 omega^2 / 2 a cycle's mean, the dashpot D = c |phi / theta|^2's."""
    omega = p.omega_rad_s
    mass = p.foam_density_kg_m3 * p.platform_width_m * p.platform_thickness_m * length_m
    inertia = mass * length_m**2 / 3.0
    k = hinge_stiffness_n_m_rad(modulus_pa, p, length_m)
    c = loss_factor * k / omega
    drive = (inertia + 0.5 * mass * length_m * abs(hinge_x_m)) * omega**2
    return c * drive**2 / ((k - inertia * omega**2) ** 2 + (c * omega) ** 2)


class Pieces:
    """The split platform: its model, the law on each piece, the start state."""

    def __init__(self, p: HopperParams, modulus_pa: float | None, loss_factor: float, *,
                 seed: int | None = None, tilt_share: float = 1.0):
        check_real("tilt_share", tilt_share, lo=0.0, lo_open=True, hi=1.0)
        self.tilt_share = tilt_share
        spec = hm.build_spec(p)
        start = hbed.compile_spec(spec)
        key = start.key(hm.KEYFRAME)
        d0, _ = start_data(start, p, seed)  # the keyframe, jittered by the seed
        joint_qpos = {n: d0.qpos[q] for n, (q, _) in _joint_slices(start).items()}
        joint_qvel = {n: d0.qvel[v] for n, (_, v) in _joint_slices(start).items()}
        spec.delete(spec.key(hm.KEYFRAME))
        half_l, half_w, half_t = 0.5 * p.platform_length_m, 0.5 * p.platform_width_m, \
            0.5 * p.platform_thickness_m
        strip_x = float(spec.body(hm.MOTOR).pos[0])
        x_lo, x_hi = strip_x - 0.5 * p.motor_diameter_m, strip_x + 0.5 * p.motor_diameter_m
        if not (-half_l < x_lo and x_hi < half_l):
            raise ValueError(f"motor_offset_m {p.motor_offset_m}: the motor's strip "
                             f"[{x_lo:g}, {x_hi:g}] m must lie inside the base")
        density = p.platform_mass_kg / (p.platform_length_m * p.platform_width_m
                                        * p.platform_thickness_m)
        base = spec.geom(hm.BASE)
        base.size = [0.5 * (x_hi - x_lo), half_w, half_t]
        base.pos = [strip_x, 0.0, 0.0]
        base.mass = density * (x_hi - x_lo) * 2 * half_w * 2 * half_t
        platform = spec.body(hm.PLATFORM)
        omega = p.omega_rad_s
        self.wing_length_m: dict[str, float] = {}
        for name, root, sign in (("wing_rear", x_lo, -1.0), ("wing_front", x_hi, 1.0)):
            length = (root + half_l) if sign < 0 else (half_l - root)
            self.wing_length_m[name] = length
            wing = platform.add_body(name=name, pos=[root, 0.0, 0.0])
            stiff = (modulus_pa is None or cantilever_frequency_hz(modulus_pa, p, length)
                     > RIGID_FREQUENCY_RATIO * p.resolved_frequency_hz)
            if not stiff:
                k = hinge_stiffness_n_m_rad(modulus_pa, p, length)
                wing.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0],
                               stiffness=k, damping=loss_factor * k / omega)
            wing.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX,
                          size=[0.5 * length, half_w, half_t],
                          pos=[sign * 0.5 * length, 0.0, 0.0],
                          mass=density * length * 2 * half_w * 2 * half_t,
                          contype=0, conaffinity=0, material="foam")
        self.model = hbed.compile_spec(spec)
        m = self.model
        self.data = mujoco.MjData(m)
        for name, (q, v) in _joint_slices(m).items():
            if name in joint_qpos:  # the wings' hinges start straight and at rest
                self.data.qpos[q], self.data.qvel[v] = joint_qpos[name], joint_qvel[name]
        self.data.act[:] = key.act
        self.data.ctrl[:] = key.ctrl
        # per piece: its body, its frame's offset from the platform's, the x range it covers
        self._cuts = [(m.body(hm.PLATFORM).id, 0.0, (x_lo, x_hi)),
                      (m.body("wing_rear").id, x_lo, (-math.inf, x_lo)),
                      (m.body("wing_front").id, x_hi, (x_hi, math.inf))]
        self.laws = self._split(aero.AeroLaw.from_model(m))
        self.numerics = self._numerics()
        nid = m.numeric(aero.NUMERIC_NAME).id
        self._slot = slice(int(m.numeric_adr[nid]), int(m.numeric_adr[nid] + m.numeric_size[nid]))

    def _split(self, law: aero.AeroLaw | None) -> list[aero.AeroLaw]:
        """The model's law cut into one per piece, positions in each piece's body frame."""
        if law is None or law.winkler is None:
            raise ValueError("the trial needs the Winkler bed (a granular plane bed)")
        out = []
        for body, origin_x, span in self._cuts:
            shift = np.array([origin_x, 0.0, 0.0])
            pk = _within(law.patch_pos_m[:, 0], span)
            pts = _within(law.winkler.points[:, 0], span)
            points = law.winkler.points[pts].copy()
            points[:, :3] -= shift
            out.append(dataclasses.replace(
                law, body_id=body, patch_pos_m=law.patch_pos_m[pk] - shift,
                patch_weight=law.patch_weight[pk],
                winkler=dataclasses.replace(law.winkler, points=points)))
        return out

    def _numerics(self) -> list[np.ndarray]:
        """Per piece, the model's ``hopper_aero`` numeric with the piece's body, positions
        in its frame and the other pieces' patches and points weighed 0: the model's own C
        law (native.wrench) then gives the piece's share (tests/test_flexible_platform_trial.py
        checks it against the Python law of :meth:`_split`)."""
        m = self.model
        nid = m.numeric(aero.NUMERIC_NAME).id
        base = np.array(m.numeric_data[m.numeric_adr[nid]:m.numeric_adr[nid]
                                       + m.numeric_size[nid]])
        n_patch, n_point = int(base[3]), int(base[13])
        rows = base[aero.HEADER_SIZE:aero.HEADER_SIZE + aero.PATCH_STRIDE * (n_patch + n_point)
                    ].reshape(n_patch + n_point, aero.PATCH_STRIDE)
        out = []
        for body, origin_x, span in self._cuts:
            r = rows.copy()
            r[~_within(rows[:, 0], span), 3] = 0.0
            r[:, 0] -= origin_x
            data = base.copy()
            data[1] = body
            data[18:22] = aero.point_extent(r[n_patch:])
            data[aero.HEADER_SIZE:aero.HEADER_SIZE + r.size] = r.ravel()
            out.append(data)
        return out

    def __call__(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """The model's C law on each piece in turn: its suction on the piece's patches and
        its bed on the piece's points, applied to the piece's body."""
        for law, numeric in zip(self.laws, self.numerics, strict=True):
            m.numeric_data[self._slot] = numeric
            status, f, t = native.wrench(m, d)
            if status < 0:
                raise RuntimeError("the native law found a bed it cannot read")
            mujoco.mj_applyFT(m, d, f, t, d.xpos[law.body_id], law.body_id, d.qfrc_passive)

    def scale_rotation_part(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """Set qfrc_applied to (tilt_share - 1) x each piece's suction at its patches'
        velocities relative to the strip's frame origin (the law is linear in the velocity),
        from ``d``'s positions and velocities; held through the step's RK4 stages, as in
        tilt_film_trial.scale_rotation_part."""
        d.qfrc_applied[:] = 0.0
        vel6 = np.empty(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, self.laws[0].body_id, vel6, 0)
        origin_vel = vel6[3:].copy()
        for law in self.laws:
            b = law.body_id
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, b, vel6, 0)
            r, f = law.patch_forces(d.xpos[b], d.xmat[b].reshape(3, 3), vel6[3:] - origin_vel,
                                    vel6[:3])
            f *= self.tilt_share - 1.0
            mujoco.mj_applyFT(m, d, f.sum(axis=1), np.cross(r.T, f.T).sum(axis=0), d.xpos[b],
                              b, d.qfrc_applied)

    def touching(self) -> bool:
        """Whether any point of any piece is below the bed (positions of the last step)."""
        d = self.data
        for law in self.laws:
            assert law.winkler is not None
            z = d.xpos[law.body_id, 2] + law.winkler.points[:, :3] @ d.xmat[law.body_id, 6:9]
            if (z < law.bed.height_m).any():
                return True
        return False

    def stable_timestep_s(self) -> float:
        """The model's timestep, or less so that each wing's explicit rates times dt stay
        below STABLE_RATE: its bed dashpot and hinge damping over its inertia about the
        hinge, and its bed spring's and hinge spring's frequency."""
        m, dt = self.model, self.model.opt.timestep
        for law in self.laws[1:]:
            assert law.winkler is not None
            if m.body_jntadr[law.body_id] < 0:
                continue  # welded: the platform's timestep holds
            wb = law.winkler
            lever2 = (wb.points[:, 0] ** 2) @ wb.points[:, 3]  # sum w_j x_j^2 (hinge frame)
            b = law.body_id  # about the hinge: a bar about its end (the thickness's share left
            inertia = m.body_mass[b] * (2.0 * abs(m.body_ipos[b, 0])) ** 2 / 3.0  # out: safer)
            jid = m.body_jntadr[b]
            k_h, c_h = m.jnt_stiffness[jid], m.dof_damping[m.jnt_dofadr[jid]]
            rate = (wb.damping_n_s_m * lever2 + c_h) / inertia
            freq = math.sqrt((wb.stiffness_n_m * lever2 + k_h) / inertia)
            dt = min(dt, STABLE_RATE / rate, STABLE_RATE / freq)
        return float(dt)


def _within(x_m: np.ndarray, span: tuple[float, float]) -> np.ndarray:
    """Which positions x (platform frame) lie in the piece's span: the strip's closed, the
    wings' open at the strip's edge (each patch and point on exactly one piece)."""
    lo, hi = span
    if math.isinf(lo) or math.isinf(hi):
        return (x_m > lo) & (x_m < hi)
    return (x_m >= lo) & (x_m <= hi)


def _joint_slices(m: mujoco.MjModel) -> dict[str, tuple[slice, slice]]:
    """Each joint's name: its qpos and qvel slices (from the next joint's addresses)."""
    qpos = [*m.jnt_qposadr, m.nq]
    qvel = [*m.jnt_dofadr, m.nv]
    return {m.joint(j).name: (slice(qpos[j], qpos[j + 1]), slice(qvel[j], qvel[j + 1]))
            for j in range(m.njnt)}


def run_case(offset_m: float, modulus_pa: float | None, *, duration_s: float,
             loss_factor: float = LOSS_FACTOR, seed: int | None = None,
             tilt_share: float = 1.0, alpha_z_factor: float = 1.0) -> dict[str, Any]:
    """One run: the gait, the wings' flexure (RMS hinge angle, deg) and the timestep; from
    the keyframe (``seed`` None) or the seeded start, the tilt's suction scaled by
    ``tilt_share`` and alpha_z by ``alpha_z_factor``."""
    check_real("loss_factor", loss_factor, lo=0.0, hi=1.0)
    check_real("alpha_z_factor", alpha_z_factor, lo=0.0, lo_open=True, hi=1.0)
    p = HopperParams(substrate="poppy", voltage_v=5.5, motor_offset_m=(offset_m, 0.0),
                     **{**LOCAL_LAW, "aero_patches": PATCHES}, winkler_points=PATCHES)
    if alpha_z_factor != 1.0:
        p = dataclasses.replace(p, alpha_z=alpha_z_factor * p.resolved_alpha_z)
    pieces = Pieces(p, modulus_pa, loss_factor, seed=seed, tilt_share=tilt_share)
    m, d = pieces.model, pieces.data
    m.opt.timestep = pieces.stable_timestep_s()
    n = int(round(duration_s / m.opt.timestep))
    t, pose = np.empty(n), np.empty((n, 7))
    contact = np.empty(n, dtype=bool)
    slices = _joint_slices(m)
    hinges = [slices[w][0].start if w in slices else -1 for w in WINGS]
    bend = np.zeros((n, 2))
    scaled = tilt_share != 1.0
    if scaled:
        mujoco.mj_forward(m, d)
    mujoco.set_mjcb_passive(pieces)
    try:
        for i in range(n):
            if scaled:
                pieces.scale_rotation_part(m, d)
            mujoco.mj_step(m, d)
            if not np.isfinite(d.qpos).all():
                raise RuntimeError(f"offset {offset_m:g} m, E {modulus_pa}: the state went "
                                   f"non-finite at t = {d.time:.4f} s; lower the timestep")
            mujoco.mj_kinematics(m, d)
            if scaled:  # the velocities of the new state, for the next step's scaling
                mujoco.mj_comPos(m, d)
                mujoco.mj_comVel(m, d)
            t[i], pose[i] = d.time, d.qpos[:7]
            contact[i] = pieces.touching()
            for k, adr in enumerate(hinges):
                if adr >= 0:
                    bend[i, k] = d.qpos[adr]
    finally:
        mujoco.set_mjcb_passive(None)
    omega, a = p.omega_rad_s, p.amplitude_m
    tau = omega * t
    gap = base_gap_m(BedSurface.from_model(m), 0.5 * p.platform_thickness_m, pose[:, :3],
                     pose[:, 3:])
    _, pitch, _ = attitude_rad(pose[:, 3:])
    late = tau > TRANSIENT_TAU
    rms = np.degrees(np.sqrt(np.mean(bend[late] ** 2, axis=0)))
    freq = {w: (cantilever_frequency_hz(modulus_pa, p, pieces.wing_length_m[w])
                if modulus_pa is not None else math.inf) for w in WINGS}
    return {"offset_m": offset_m, "modulus_pa": modulus_pa, "loss_factor": loss_factor,
            "seed": seed, "tilt_share": tilt_share, "alpha_z_factor": alpha_z_factor,
            "dt": m.opt.timestep,
            "rear_m": pieces.wing_length_m["wing_rear"],
            "front_m": pieces.wing_length_m["wing_front"],
            "f_rear_hz": freq["wing_rear"], "f_front_hz": freq["wing_front"],
            "motor_hz": p.resolved_frequency_hz,
            "bend_rear_deg": float(rms[0]), "bend_front_deg": float(rms[1]),
            **step_gait(tau, gap / a, pose[:, 0], pitch, contact, omega)}


HEAD = ("| offset (mm) | E (MPa) | loss factor | overhangs (mm) | f_1 rear / front (Hz) | "
        "motor (Hz) | bend rear / front (deg) | dt (s) | speed (cm/s) | / centred | "
        "hops per period | one-period run | tilt (deg) |\n" + "|---" * 13 + "|")


def _row(r: dict[str, Any], centred_cm_s: float) -> str:
    e = "rigid" if r["modulus_pa"] is None else f"{r['modulus_pa'] / 1e6:g}"
    f = "-" if r["modulus_pa"] is None else f"{r['f_rear_hz']:.0f} / {r['f_front_hz']:.0f}"
    return (f"| {1e3 * r['offset_m']:+g} | {e} | {r['loss_factor']:g} | {1e3 * r['rear_m']:g} / "
            f"{1e3 * r['front_m']:g} | {f} | {r['motor_hz']:.0f} | "
            f"{r['bend_rear_deg']:.2f} / {r['bend_front_deg']:.2f} | {r['dt']:.3g} | "
            f"{r['speed_cm_s']:.1f} | {r['speed_cm_s'] / centred_cm_s:.2f} | "
            f"{r['hops_per_period']:.2f} | {r['period1_periods']} | {r['tilt_deg']:.2f} |")


def markdown(rows: list[dict[str, Any]], duration_s: float, command: str) -> str:
    def key(r: dict[str, Any]) -> tuple[float | None, float]:
        return r["modulus_pa"], r["loss_factor"]

    centred = {key(r): r["speed_cm_s"] for r in rows if r["offset_m"] == 0.0}
    main = [r for r in rows if r["loss_factor"] == LOSS_FACTOR]
    lossy = [r for r in rows if r["modulus_pa"] == SENSITIVITY_MODULUS_PA
             and r["offset_m"] in SENSITIVITY_OFFSETS_M]
    out = [f"# A platform that flexes along the travel: a trial\n\nGenerated by `{command}` "
           "(method in its docstring); the reading is in docs/validation_reading.md.\n",
           f"{duration_s:g} s runs, poppy seeds at 5.5 V, free joint. Per run: the motor's "
           "offset along the travel (mm), the foam's Young's modulus E (rigid: the pieces "
           "welded) and loss factor, the rear and front overhangs (mm) and their first bending "
           "frequencies (Hz) against the motor's, the RMS bend of each hinge (deg), timestep, "
           "speed (cm/s) and its ratio to the centred motor's at the same E and loss factor, "
           "hops per period, the longest one-period run, tilt amplitude (deg).\n",
           f"## Across the motor's offset and the foam's modulus, loss factor {LOSS_FACTOR:g}\n",
           HEAD, *(_row(r, centred[key(r)]) for r in main)]
    fastest = {}
    for e in dict.fromkeys(r["modulus_pa"] for r in main):
        at = [r for r in main if r["modulus_pa"] == e]
        fastest[e] = max(at, key=lambda r: r["speed_cm_s"])["offset_m"]
    out += ["", "- The fastest offset at each E: " + "; ".join(
        f"{'rigid' if e is None else f'{e / 1e6:g} MPa'}: {1e3 * x:+g} mm"
        for e, x in fastest.items()) + ".", "",
            f"## Across the loss factor, E {SENSITIVITY_MODULUS_PA / 1e6:g} MPa\n", HEAD,
            *(_row(r, centred[key(r)])
              for r in sorted(lossy, key=lambda r: (r["loss_factor"], abs(r["offset_m"])))),
            ""]
    return "\n".join(out)


def share_run(case: tuple[float | None, float, float, int, float]) -> dict[str, Any]:
    """--tilt-shares: one centred run (modulus or None, tilt share, alpha_z factor, seed,
    duration)."""
    modulus_pa, share, alpha_z_factor, seed, duration_s = case
    return run_case(0.0, modulus_pa, duration_s=duration_s, seed=seed, tilt_share=share,
                    alpha_z_factor=alpha_z_factor)


def share_markdown(rows: list[dict[str, Any]], factors: dict[str, float], duration_s: float,
                   command: str) -> str:
    """--tilt-shares: the centred platform per foam modulus and share, per seed."""
    p = HopperParams(substrate="poppy", voltage_v=5.5)
    overhang_m = 0.5 * (p.platform_length_m - p.motor_diameter_m)
    hinge_x_m = 0.5 * p.motor_diameter_m
    dashpots = {e: 2.0 * bending_pitch_dashpot_n_m_s(e, p, overhang_m, hinge_x_m, LOSS_FACTOR)
                for e in FOAM_MODULI_PA}
    d_law = tilt_film_trial.pitch_dashpots("poppy", 5.5)[0]
    out = [f"# A platform that flexes, with the air's tilt shares: a trial\n\nGenerated by "
           f"`{command}` (method in its docstring); the reading is in "
           "docs/validation_reading.md.\n",
           f"{duration_s:g} s runs, poppy seeds at 5.5 V, free joint, the motor centred, loss "
           f"factor {LOSS_FACTOR:g}, seeds {', '.join(map(str, SHARE_SEEDS))} (per seed, "
           "separated by /). Share 1 is the local law (the model's); 8/15 the incompressible "
           "bed's; the compressible bed's at the motor's frequency (benchmarks/"
           f"bed_share_trial.py: omega L^2 / D {factors['omega_l2_over_d']:.2f}) is "
           f"{factors['share_dynamic']:.3f} with alpha_z x {factors['heave']:.3f}. Bend: the "
           "RMS hinge angle of the rear / front overhang, per seed.\n",
           "The bending's loss as a pitch dashpot on the rigid platform at the motor's "
           "frequency (both overhangs, bending_pitch_dashpot_n_m_s): "
           + "; ".join(f"E {e / 1e6:g} MPa: {d:.2g} N m s/rad" for e, d in dashpots.items())
           + f"; the local law's at contact D_law = {d_law:.2g} "
           "(benchmarks/tilt_film_trial.py).\n",
           "| E (MPa) | f_1 (Hz) | tilt share | alpha_z x | speed (cm/s) | one-period run "
           "(periods) | its highest hop (A) | two-period run | hops per period | tilt (deg) | "
           "bend (deg) |", "|---" * 11 + "|"]
    groups: dict[tuple[float | None, float], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["modulus_pa"], r["tilt_share"]), []).append(r)
    for (e, share), runs in groups.items():
        f = "-" if e is None else f"{runs[0]['f_front_hz']:.0f}"
        bends = "/".join(f"{r['bend_rear_deg']:.2f} {r['bend_front_deg']:.2f}" for r in runs)
        out.append(f"| {'rigid' if e is None else f'{e / 1e6:g}'} | {f} | {share:.3f} | "
                   f"{runs[0]['alpha_z_factor']:.3f} | {per_seed_cells(runs)} | {bends} |")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> None:
    args = parse_args(__doc__, argv, {"--tilt-shares": "the centred platform with the air's "
                                      "tilt shares, seeds 0-2 (the docstring)"})
    if args.tilt_shares:
        k = bed_share_trial.bed_factors("poppy", 5.5)
        shares = ((1.0, 1.0), (BETA_BED, 1.0), (k["share_dynamic"], k["heave"]))
        cases = [(e, share, heave, seed, args.duration_s) for e in (None, *FOAM_MODULI_PA)
                 for share, heave in shares for seed in SHARE_SEEDS]
        rows = run_parallel(share_run, cases)
        command = command_line("flexible_platform_trial", args.out, "--tilt-shares")
        finish(share_markdown(rows, k, args.duration_s, command), args.out)
        return
    runs = [(x, e, LOSS_FACTOR) for e in (None, *FOAM_MODULI_PA) for x in OFFSETS_ALONG_M]
    runs += [(x, SENSITIVITY_MODULUS_PA, eta) for eta in LOSS_FACTORS_SENSITIVITY
             for x in SENSITIVITY_OFFSETS_M]
    rows = []
    for x, e, eta in runs:
        t0 = time.perf_counter()
        r = run_case(x, e, duration_s=args.duration_s, loss_factor=eta)
        rows.append(r)
        print(f"  offset {1e3 * x:+g} mm, E {e}, loss factor {eta:g}: {r['speed_cm_s']:.1f} "
              f"cm/s, dt {r['dt']:.2g}, {time.perf_counter() - t0:.0f} s", flush=True)
    command = command_line("flexible_platform_trial", args.out)
    finish(markdown(rows, args.duration_s, command), args.out)


if __name__ == "__main__":
    main()
