"""A bed that yields under an edge and not under the whole base (issue 12: a trial, not the model)

    .venv/bin/python benchmarks/yielding_bed_trial.py [--duration-s 2] [--out FILE.md]

docs/contact_distribution.md finds that O2's once-a-period gallop holds exactly on the runs in
which the base lies flat on the bed for part of every period, and that MuJoCo's contact cannot
yield: its impedance holds most of a sustained load rigidly whatever the spring and dashpot
are. A loose granular bed does yield. By Terzaghi's bearing capacity a footing of width b at
depth D fails at the pressure

    q_u = gamma (b N_gamma / 2 + D N_q),
    N_q = exp(pi tan phi) tan^2(45 deg + phi / 2),  N_gamma = 2 (N_q + 1) tan phi

(Terzaghi, Theoretical Soil Mechanics (1943), Ch. 8; the factors are Vesic's, J. Soil Mech.
Found. Div. 99, 45 (1973); phi the friction angle, 34 deg from the paper's angle of repose;
gamma = rho g the bed's unit weight). The whole 4 cm base holds ~7.7 N before the bed fails,
far above the motor's ~1.35 N peak, so a flat base stays elastic (the paper's barely disturbed
bed); a 5 mm strip along an edge holds ~0.2 N, so a landing edge pushes grains aside until
more of the base bears.

The trial replaces MuJoCo's contact of the plane bed with this law, in ``mjcb_control``
(called at every stage of the RK4 step after the velocities and before the constraint solve;
it writes ``qfrc_applied``), and disables the MuJoCo contact (the bed geom's contype and
conaffinity set to 0). The base's underside is n x n points, each the bearing of an area
a = L W / n^2:
- elastic: Lysmer's heave spring and dashpot (hopper_mj/physics/compliance.py) shared equally,
  k / n^2 and c / n^2 on each point's penetration below the local bed surface, the force
  clipped at 0 (no tension). With no yield this is a Winkler bed whose heave is Lysmer's
  exactly, and which has no impedance: all of a sustained load reaches the spring.
- yield: each point's force at most q_u a, with b the contact's effective width (its area over
  its longest side, the footing's B' = A / L': a row along an edge has b = L / n, the whole
  base b = L) and D the local surface's depth below the undisturbed bed. The bed is a plastic
  slider in series with the spring and dashpot: where their force reaches the cap, the
  spring-dashpot takes only the rate (cap - k e) / c and the surface sinks at the rest of the
  penetration's rate (applied after each step). The surface is a bed-fixed grid of 1 mm cells,
  so a dent stays where it was made and the base, moving on, meets fresh bed at its leading
  edge.
- friction: Coulomb's mu N on each point, regularised as -mu N v / sqrt(v^2 + v_eps^2),
  v_eps = 3 cm/s (explicit in RK4: mu N dt / (M v_eps) must stay below ~2.8; scanned 1-10
  cm/s).
- the timestep: the base's rocking dashpot is explicit too, so dt ~ 1 / V_s
  (:func:`timestep_for`).
The grains' inertia (rho v^2 ~ 150 Pa at the 0.5 m/s landings, against q_u ~ 800 Pa under an
edge) and the air in the dents are left out. Free joint, seed 0, the suction by the engine
plugin "hopper.suction". The gait is measured as the other trials do (events from contact).
The last table moves the motor along the travel (docs/validation.md's O9 scan) at the
model's alpha_x 0, with and without the yield: does a yielding edge make the centred motor
the fastest, as the paper finds?

With --tilt-shares the trial asks instead whether the yield supplies the tilt damping that the
air lacks (docs/tilt_film.md: the flat gallop needs 0.6-0.7 of the local law's, the air's bed
path gives 8/15). It runs the two 5.5 V gallops at seeds 0-2 on the model's own settings
(alpha_x 0, 8 x 8 suction patches, Hall's dashpot c_t up to Coulomb's limit in place of the
regularised friction: with no yield and the law's tilt damping this is the default model),
with and without the yield, the rotation's part of the suction scaled by tilt_film_trial's
shares (at every RK4 stage here).
"""

from __future__ import annotations

import math
import time
from typing import Any, NamedTuple

import mujoco
import numpy as np
from tilt_film_trial import BETA_BED, beta_label, film_share, scale_rotation_part
from trial_common import (
    GAIT_COLUMNS,
    SOFT_CONTACT,
    command_line,
    finish,
    parse_args,
    per_seed_cells,
    run_parallel,
    step_gait,
)

import hopper_mj
from hopper_core.validate import check_int, check_real
from hopper_mj.engine.stepper import base_gap_m
from hopper_mj.engine.trajectory import TRANSIENT_TAU, attitude_rad
from hopper_mj.experiments.observe import o2_holds
from hopper_mj.physics import aero, compliance, native
from hopper_mj.physics import bed as hbed
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import DEFAULT_MAX_TIMESTEP_S, HopperParams
from hopper_mj.physics.surface import BedSurface

GRAVITY_M_S2 = 9.81
FRICTION_ANGLE_DEG = 34.0  # the angle of repose the paper quotes (Sec. 2: mu_s ~ 0.7)
CELL_M = 1e-3  # the bed surface's grid: finer than the points' 5 mm, coarser than a grain
SURFACE_SPAN_M = ((-0.5, 1.5), (-0.5, 0.5))  # x, y about the start: 2 s at 30 cm/s fits
POINTS_PER_SIDE = 8
FRICTION_SPEED_M_S = 0.03  # regularised Coulomb (the model uses Hall's dashpot instead)
ALPHA_X_TUNED = SOFT_CONTACT["alpha_x"]  # the model's when this trial ran (trial_common)


def bearing_factors(friction_angle_deg: float) -> tuple[float, float]:
    """Terzaghi's (N_q, N_gamma) with Vesic's N_gamma = 2 (N_q + 1) tan phi."""
    phi = math.radians(check_real("friction_angle_deg", friction_angle_deg, lo=0,
                                  lo_open=True, hi=60))
    n_q = math.exp(math.pi * math.tan(phi)) * math.tan(math.pi / 4 + phi / 2) ** 2
    return n_q, 2.0 * (n_q + 1.0) * math.tan(phi)


def effective_width(touching: np.ndarray, spacing_m: tuple[float, float]) -> float:
    """B' = A / L' of the contact: the touching points' area over the longer side of their
    bounding box (``touching``: an n x n mask, first index along x; spacing (dx, dy) m)."""
    ix, iy = np.nonzero(touching)
    if ix.size == 0:
        return 0.0
    dx, dy = spacing_m
    longest = max((ix.max() - ix.min() + 1) * dx, (iy.max() - iy.min() + 1) * dy)
    return ix.size * dx * dy / longest


class LeftTheGrid(RuntimeError):
    """The base has left the bed surface's grid (SURFACE_SPAN_M about the start)."""


class Last(NamedTuple):
    """What the last call computed, for the yield after the step and the record."""

    cell: tuple[np.ndarray, np.ndarray]
    penetration_m: np.ndarray
    rate_m_s: np.ndarray  # the penetration's rate
    cap_n: np.ndarray
    normal_n: np.ndarray


class YieldingBed:
    """The bed's force law on the base of ``model`` (an ``mjcb_control``; see the module
    docstring). ``friction_angle_deg=None``: no yield (the elastic Winkler bed)."""

    def __init__(self, model: mujoco.MjModel, p: HopperParams, start_xy_m: np.ndarray, *,
                 friction_angle_deg: float | None = FRICTION_ANGLE_DEG,
                 points_per_side: int = POINTS_PER_SIDE,
                 friction_speed_m_s: float = FRICTION_SPEED_M_S, hall_dashpot: bool = False,
                 tilt_share: float | tuple[float, float] = 1.0):
        n = check_int("points_per_side", points_per_side, lo=2, hi=64)
        self.v_eps = check_real("friction_speed_m_s", friction_speed_m_s, lo=0, lo_open=True,
                                hi=1.0)
        self.yields = friction_angle_deg is not None
        self.n_q, self.n_gamma = (bearing_factors(friction_angle_deg) if self.yields
                                  else (math.inf, math.inf))
        self.geom = model.geom("base").id
        self.body = int(model.geom_bodyid[self.geom])
        hx, hy, hz = model.geom_size[self.geom]
        self.spacing = (2 * hx / n, 2 * hy / n)
        gx = -hx + (np.arange(n) + 0.5) * self.spacing[0]
        gy = -hy + (np.arange(n) + 0.5) * self.spacing[1]
        self.shape = (n, n)
        self.local = np.stack([np.repeat(gx, n), np.tile(gy, n), np.full(n * n, -hz)], axis=1)
        self.reach = (float(gx[-1]), float(gy[-1]))  # the outer points' |x|, |y|
        lys = compliance.lysmer_contact(length_m=p.platform_length_m,
                                        width_m=p.platform_width_m, mass_kg=p.mass_kg,
                                        shear_wave_speed_m_s=p.bed_shear_wave_speed_m_s)
        self.k_point, self.c_point = lys.stiffness_n_m / n**2, lys.damping_n_s_m / n**2
        # the model's friction: Hall's dashpot up to Coulomb's limit (else regularised Coulomb)
        self.ct_point = lys.shear_damping_n_s_m / n**2 if hall_dashpot else None
        for share in tilt_share if isinstance(tilt_share, tuple) else (tilt_share,):
            check_real("tilt_share", share, lo=0, lo_open=True, hi=1.0)
        self.tilt_share = tilt_share
        self.law = aero.law_of(model) if tilt_share != 1.0 else None
        self.area_point = p.platform_length_m * p.platform_width_m / n**2
        self.unit_weight = compliance.BED_BULK_DENSITY_KG_M3 * GRAVITY_M_S2
        self.mu = p.mu
        self.bed_z = BedSurface.from_model(model).height_m
        (x0, x1), (y0, y1) = SURFACE_SPAN_M
        self.origin = np.array([start_xy_m[0] + x0, start_xy_m[1] + y0])
        self.depth = np.zeros((int((x1 - x0) / CELL_M), int((y1 - y0) / CELL_M)))
        self.off_grid = False
        self.deepest_m = 0.0  # the deepest dent: a point above bed_z + this touches nothing
        self.last: Last | None = None

    def cells(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The grid cells under ``points``; off the grid: the nearest, and ``off_grid`` set
        (an exception raised inside MuJoCo's callback would not reach the caller)."""
        ij = np.floor((points[:, :2] - self.origin) / CELL_M).astype(int)
        if (ij < 0).any() or (ij >= self.depth.shape).any():
            self.off_grid = True
            ij = np.clip(ij, 0, np.array(self.depth.shape) - 1)
        return ij[:, 0], ij[:, 1]

    def lowest_z_m(self, xmat: np.ndarray, centre: np.ndarray) -> float:
        """World z of the points' lowest (one of the grid's corners: the base is flat), the
        base geom at ``centre`` with rotation ``xmat`` (9, row-major)."""
        return float(centre[2] + self.local[0, 2] * xmat[8]
                     - self.reach[0] * abs(xmat[6]) - self.reach[1] * abs(xmat[7]))

    def __call__(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        xmat = d.geom_xmat[self.geom]
        c = d.geom_xpos[self.geom]
        self.last = None
        d.qfrc_applied[:] = 0.0
        if self.law is not None:
            scale_rotation_part(self.law, m, d, self.tilt_share)
        if self.lowest_z_m(xmat, c) >= self.bed_z - self.deepest_m:  # in flight: nothing touches
            return
        pts = c + self.local @ xmat.reshape(3, 3).T
        com = d.subtree_com[m.body_rootid[self.body]]
        r = pts - com
        w, v = d.cvel[self.body, :3], d.cvel[self.body, 3:]
        vel = v + r @ np.array([[0.0, w[2], -w[1]], [-w[2], 0.0, w[0]], [w[1], -w[0], 0.0]])
        cell = self.cells(pts)
        depth = self.depth[cell]
        pen = (self.bed_z - depth) - pts[:, 2]
        touching = pen > 0.0
        normal = np.where(touching, np.maximum(self.k_point * pen - self.c_point * vel[:, 2],
                                               0.0), 0.0)
        cap = np.full(pen.shape, math.inf)
        if self.yields and touching.any():
            b = effective_width(touching.reshape(self.shape), self.spacing)
            cap = self.unit_weight * (0.5 * b * self.n_gamma + depth * self.n_q) * self.area_point
            normal = np.minimum(normal, cap)
        vt = vel[:, :2]
        force = np.empty_like(pts)
        if self.ct_point is None:
            slip = np.sqrt((vt**2).sum(axis=1) + self.v_eps**2)
            force[:, :2] = -(self.mu * normal / slip)[:, None] * vt
        else:  # -min(c_t |v|, mu N) v / |v|, as aero.AeroLaw.bed_forces
            slip = np.sqrt((vt**2).sum(axis=1))
            hold = np.where(touching, np.minimum(self.ct_point, self.mu * normal
                                                 / np.maximum(slip, 1e-300)), 0.0)
            force[:, :2] = -hold[:, None] * vt
        force[:, 2] = normal
        torque = (r[:, [1, 2, 0]] * force[:, [2, 0, 1]]
                  - r[:, [2, 0, 1]] * force[:, [1, 2, 0]]).sum(axis=0)
        mujoco.mj_applyFT(m, d, force.sum(axis=0), torque, com, self.body, d.qfrc_applied)
        self.last = Last(cell, pen, -vel[:, 2], cap, normal)

    def give_way(self, timestep_s: float) -> None:
        """After a step (the last call at the new state), the bed's plastic slider in series
        with the spring and dashpot: where their force k e + c de/dt reaches the cap, the
        spring-dashpot takes only de/dt = (cap - k e) / c and the surface under the point
        sinks at the rest of the penetration's rate over the step; where k e alone exceeds
        the cap, the surface is lowered until it does not. Raises once the base has left
        the surface's grid."""
        if self.off_grid:
            raise LeftTheGrid(f"the base left the bed's grid ({SURFACE_SPAN_M} m about the "
                               "start): shorten --duration-s")
        last = self.last
        if last is None or not self.yields:
            return
        spring = self.k_point * last.penetration_m
        capped = (last.penetration_m > 0.0) & (spring + self.c_point * last.rate_m_s
                                               >= last.cap_n)
        if not capped.any():
            return
        elastic_rate = np.maximum(last.cap_n - spring, 0.0) / self.c_point
        sink = np.maximum(last.rate_m_s - elastic_rate, 0.0) * timestep_s
        sink = np.maximum(sink, last.penetration_m - last.cap_n / self.k_point)
        cell = (last.cell[0][capped], last.cell[1][capped])
        self.depth[cell] += np.minimum(sink[capped], last.penetration_m[capped])
        self.deepest_m = max(self.deepest_m, float(self.depth[cell].max()))


def yielding_hopper(substrate: str, voltage_v: float, v_s: float, seed: int | None = 0, *,
                    alpha_x: float = ALPHA_X_TUNED,
                    motor_offset_m: tuple[float, float] = (0.0, 0.0),
                    aero_patches: int = SOFT_CONTACT["aero_patches"], **law: Any
                    ) -> tuple[hopper_mj.Hopper, YieldingBed]:
    """A Hopper whose model carries the suction plugin and no MuJoCo bed contact, and the
    force law (``law``: YieldingBed's keywords) that takes its place."""
    native.load_plugin()
    p = HopperParams(substrate=substrate, voltage_v=voltage_v, bed_shear_wave_speed_m_s=v_s,
                     alpha_x=alpha_x, motor_offset_m=motor_offset_m,
                     contact="soft",  # its contact switched off below
                     aero_patches=aero_patches, suction_model="local")
    model = hbed.compile_spec(hm.build_spec(p, suction_plugin=True))
    bed = model.geom("bed").id
    model.geom_contype[bed] = model.geom_conaffinity[bed] = 0
    hop = hopper_mj.Hopper(p, seed=seed, model=model)
    return hop, YieldingBed(model, p, hop.data.qpos[:2].copy(), **law)


def run_case(substrate: str, voltage_v: float, v_s: float, *, duration_s: float,
             seed: int = 0, timestep_s: float | None = None, alpha_x: float = ALPHA_X_TUNED,
             motor_offset_m: tuple[float, float] = (0.0, 0.0),
             aero_patches: int = SOFT_CONTACT["aero_patches"], stop_off_grid: bool = False,
             **law: Any) -> dict[str, Any]:
    """One 3D run on the force law: the gait, the bed's dents and the flat share; with
    ``stop_off_grid`` a base that leaves the bed's grid (tumbling, or running away) ends the
    run there ("ran_s") instead of raising."""
    hop, bed = yielding_hopper(substrate, voltage_v, v_s, seed, alpha_x=alpha_x,
                               motor_offset_m=motor_offset_m, aero_patches=aero_patches,
                               **law)
    m, d, p = hop.model, hop.data, hop.params
    if timestep_s is not None:
        m.opt.timestep = timestep_s
    n = int(round(duration_s / m.opt.timestep))
    omega, a = p.omega_rad_s, p.amplitude_m
    t, pose = np.empty(n), np.empty((n, 7))
    contact, flat = np.empty(n, dtype=bool), np.empty(n, dtype=bool)
    ran = n
    mujoco.set_mjcb_control(bed)
    try:
        with hop.suction():  # the plugin applies the suction: the callback stands down
            for i in range(n):
                hop.step()  # raises SimulationDiverged, naming the time, if it goes unstable
                mujoco.mj_forward(m, d)  # the law's last call at the new state
                try:
                    bed.give_way(m.opt.timestep)
                except LeftTheGrid:
                    if not stop_off_grid:
                        raise
                    ran = i
                    break
                t[i], pose[i] = d.time, d.qpos[:7]
                contact[i] = bed.last is not None and bool((bed.last.normal_n > 0.0).any())
                flat[i] = bed.last is not None and bool((bed.last.normal_n > 0.0).all())
    finally:
        mujoco.set_mjcb_control(None)
    t, pose, contact, flat = t[:ran], pose[:ran], contact[:ran], flat[:ran]
    tau = omega * t
    gap = base_gap_m(BedSurface.from_model(m), 0.5 * p.platform_thickness_m, pose[:, :3],
                     pose[:, 3:])
    _, pitch, _ = attitude_rad(pose[:, 3:])
    late = tau > TRANSIENT_TAU
    return {"substrate": substrate, "voltage_v": voltage_v, "v_s": v_s, "seed": seed,
            "alpha_x": alpha_x, "motor_offset_m": motor_offset_m,
            "phi": law.get("friction_angle_deg", FRICTION_ANGLE_DEG),
            "tilt_share": law.get("tilt_share", 1.0),
            "n": law.get("points_per_side", POINTS_PER_SIDE),
            "v_eps": law.get("friction_speed_m_s", FRICTION_SPEED_M_S),
            "dt": m.opt.timestep, "ran_s": ran * m.opt.timestep,
            "contact_share": float(contact[late].mean()),
            "flat_share": float(flat[late].mean()), "dent_max_a": float(bed.depth.max() / a),
            **step_gait(tau, gap / a, pose[:, 0], pitch, contact, omega)}


def timestep_for(v_s: float) -> float:
    """The RK4 timestep the law needs at V_s: the base's rocking dashpot (rate ~ 6.7e4 1/s at
    V_s 12.6 m/s, ~ V_s) is explicit here, so dt ~ 1 / V_s: 2e-5 s at 12.6 m/s (h lambda
    1.3; at 4e-5 s, 2.7, RK4 holds a spurious rocking cycle at rest), capped at the model's
    4e-5 s."""
    return min(DEFAULT_MAX_TIMESTEP_S, 2.5e-4 / v_s)


def _run_row(r: dict[str, Any]) -> str:
    phi = "none" if r["phi"] is None else f"{r['phi']:g}"
    return (f"| {r['substrate']} | {r['voltage_v']:g} | {r['seed']} | {r['v_s']:g} | {phi} | "
            f"{r['n']} | "
            f"{100 * r['v_eps']:g} | {r['dt']:.3g} | {r['contact_share']:.3f} | "
            f"{r['flat_share']:.3f} | {r['dent_max_a']:.3f} | {r['speed_cm_s']:.1f} | "
            f"{r['period1_periods']} | {r['period1_max_apex_a']:.2f} | {r['period2_periods']} | "
            f"{r['hops_per_period']:.2f} | {r['apex_max_a']:.2f} | {r['tilt_deg']:.2f} | "
            f"{'yes' if o2_holds(r) else 'no'} ({r['period1_within_periods']}) |")


HEAD = ("| bed | V | seed | V_s (m/s) | phi (deg) | n | v_eps (cm/s) | dt (s) | in contact | "
        "flat | deepest dent (A) | speed (cm/s) | one-period run (periods) | its highest hop (A) | "
        "two-period run | hops per period | highest hop (A) | tilt (deg) | O2 |\n"
        + "|---" * 19 + "|")

TITLES = ("The law across the bed's stiffness, 5.5 V",
          "Its parts, at the default bed (V_s 12.6 m/s), 5.5 V",
          "3 V, cornmeal and the other seeds, at the default bed",
          "The motor off-centre along the travel (O9), alpha_x 0, at the default bed")
PLACEMENT_TABLE = 3
OFFSETS_ALONG_M = (0.0, -10e-3, -5e-3, 5e-3, 10e-3)  # docs/validation.md's O9 scan
O1_SPEED_CM_S = 30.0  # the paper's speed on poppy seeds at 5.5 V (O1)
STIFF_TIMECONST_S = 2.5e-5  # issue 12's stability target: flat down to this bed time constant


def cases() -> list[tuple[int, str, float, float, int, dict[str, Any]]]:
    """(table, substrate, voltage, V_s, seed, law) of every run."""
    centre = compliance.SHEAR_WAVE_SPEED_M_S
    lo, hi = compliance.SHEAR_WAVE_SPEED_RANGE_M_S
    out: list[tuple[int, str, float, float, int, dict[str, Any]]] = []
    for sub in ("poppy", "millet"):
        out += [(0, sub, 5.5, v, 0, {}) for v in (lo, centre, hi)]
        out += [(1, sub, 5.5, centre, 0, law) for law in (
            {"friction_angle_deg": None}, {"friction_angle_deg": 26.0},
            {"points_per_side": 2}, {"points_per_side": 16},
            {"timestep_s": 1e-5}, {"friction_speed_m_s": 0.01, "timestep_s": 1e-5},
            {"friction_speed_m_s": 0.1})]
    out += [(2, sub, 3.0, centre, 0, {}) for sub in ("poppy", "cornmeal", "millet")]
    out += [(2, "cornmeal", 5.5, centre, 0, {})]
    out += [(2, "poppy", 5.5, v, seed, {}) for v in (centre, hi) for seed in (1, 2)]
    out += [(2, "poppy", 5.5, stiffest_v_s(), seed, {}) for seed in (0, 1, 2)]
    out += [(PLACEMENT_TABLE, "poppy", 5.5, centre, 0,
             {"alpha_x": 0.0, "motor_offset_m": (x, 0.0), "friction_angle_deg": phi})
            for x in OFFSETS_ALONG_M for phi in (None, FRICTION_ANGLE_DEG)]
    return out


def stiffest_v_s() -> float:
    """The V_s whose Lysmer solref time constant is issue 12's stiffest, STIFF_TIMECONST_S
    (the time constant goes as 1 / V_s)."""
    p = HopperParams()
    tc = compliance.lysmer_contact(length_m=p.platform_length_m, width_m=p.platform_width_m,
                                   mass_kg=p.mass_kg).timeconst_s
    return round(compliance.SHEAR_WAVE_SPEED_M_S * tc / STIFF_TIMECONST_S, 1)


def alpha_x_for_o1(at_default: dict[str, Any], duration_s: float) -> list[dict[str, Any]]:
    """The speed on poppy seeds at 5.5 V, default bed, at alpha_x = 0 and at the secant's
    alpha_x for O1_SPEED_CM_S through that and ``at_default`` (alpha_x = ALPHA_X_TUNED)."""
    v_s = at_default["v_s"]
    kw = {"duration_s": duration_s, "timestep_s": timestep_for(v_s)}
    free = run_case("poppy", 5.5, v_s, alpha_x=0.0, **kw)
    rows = [free]
    if free["speed_cm_s"] > O1_SPEED_CM_S:
        slope = (at_default["speed_cm_s"] - free["speed_cm_s"]) / ALPHA_X_TUNED
        rows.append(run_case("poppy", 5.5, v_s, alpha_x=(O1_SPEED_CM_S - free["speed_cm_s"])
                             / slope, **kw))
    return rows


def markdown(tables: list[list[dict[str, Any]]], fits: list[dict[str, Any]],
             duration_s: float, command: str) -> str:
    n_q, n_gamma = bearing_factors(FRICTION_ANGLE_DEG)
    out = [f"# A yielding granular bed as a force law: a trial\n\nGenerated by `{command}` "
           "(method in its docstring); the reading is in docs/validation_reading.md.\n",
           f"{duration_s:g} s runs, free joint, MuJoCo's bed contact replaced by the law. "
           f"Defaults: phi {FRICTION_ANGLE_DEG:g} deg (N_q {n_q:.2f}, N_gamma {n_gamma:.2f}), "
           f"n = {POINTS_PER_SIDE} points a side, v_eps {100 * FRICTION_SPEED_M_S:g} cm/s, "
           "dt from timestep_for(V_s). phi none: no yield (the elastic Winkler bed). In "
           "contact / flat: shares of the steps after the transient with any / all points "
           "bearing; deepest dent: the bed surface's largest plastic depth at the end. O2: "
           "its criterion on the run (a one-period run of >= 10 periods with every hop "
           "within 2 A; in brackets that run's length).\n"]
    for title, rows in zip(TITLES[:PLACEMENT_TABLE], tables[:PLACEMENT_TABLE], strict=True):
        out += [f"## {title}\n", HEAD, *(_run_row(r) for r in rows), ""]
    out += [f"## {TITLES[PLACEMENT_TABLE]}\n", "Poppy seeds at 5.5 V, the motor moved along "
            "the travel, with and without the yield; the speed's ratio to the centred motor's "
            "at the same phi.\n", "| motor offset (mm) | phi (deg) | speed (cm/s) | / centred | "
            "tilt (deg) | hops per period | one-period run (periods) | deepest dent (A) |",
            "|---" * 8 + "|"]
    rows = tables[PLACEMENT_TABLE]
    centred = {r["phi"]: r["speed_cm_s"] for r in rows if r["motor_offset_m"][0] == 0.0}
    for r in rows:
        phi = "none" if r["phi"] is None else f"{r['phi']:g}"
        out.append(f"| {1e3 * r['motor_offset_m'][0]:+g} | {phi} | {r['speed_cm_s']:.1f} | "
                   f"{r['speed_cm_s'] / centred[r['phi']]:.2f} | {r['tilt_deg']:.2f} | "
                   f"{r['hops_per_period']:.2f} | {r['period1_periods']} | "
                   f"{r['dent_max_a']:.3f} |")
    out.append("")
    out += ["## alpha_x for O1 on the law\n",
            f"Poppy seeds at 5.5 V, the default bed: the speed at alpha_x = {ALPHA_X_TUNED:g} "
            "(the model's, fitted on MuJoCo's contact; first table), at 0, and at the secant's "
            f"alpha_x for {O1_SPEED_CM_S:g} cm/s through those two.\n",
            "| alpha_x | speed (cm/s) | one-period run (periods) | its highest hop (A) | "
            "tilt (deg) | O2 |", "|---" * 6 + "|"]
    for r in [tables[0][1], *fits]:
        out.append(f"| {r['alpha_x']:.4g} | {r['speed_cm_s']:.1f} | {r['period1_periods']} | "
                   f"{r['period1_max_apex_a']:.2f} | {r['tilt_deg']:.2f} | "
                   f"{'yes' if o2_holds(r) else 'no'} ({r['period1_within_periods']}) |")
    if len(fits) == 1:
        within = abs(fits[0]["speed_cm_s"] / O1_SPEED_CM_S - 1.0) <= 0.1
        out.append(f"\nAt alpha_x = 0 the law is slower than {O1_SPEED_CM_S:g} cm/s, so no "
                   "alpha_x >= 0 reaches it; O1's criterion (within 10 %) "
                   + ("holds" if within else "fails") + " at alpha_x = 0.")
    out.append("")
    seeds = [r for r in tables[0] + tables[2] if r["substrate"] == "poppy"
             and r["voltage_v"] == 5.5 and r["v_s"] >= compliance.SHEAR_WAVE_SPEED_M_S]
    out.append(f"Poppy seeds at 5.5 V, seeds 0-2, from the default bed to V_s {stiffest_v_s():g} "
               f"m/s (Lysmer's solref time constant {STIFF_TIMECONST_S:g} s), tilt amplitude "
               "(deg): "
               + "; ".join(f"V_s {r['v_s']:g} seed {r['seed']}: {r['tilt_deg']:.2f}"
                           for r in sorted(seeds, key=lambda r: (r["v_s"], r["seed"]))) + ".")
    return "\n".join(out) + "\n"


def tilt_cases() -> list[tuple[float | None, float | tuple[float, float]]]:
    """(phi, tilt share): the model; the yield alone; the air's bed share without and with
    the yield; each path its own share with the yield."""
    phi = FRICTION_ANGLE_DEG
    return [(None, 1.0), (phi, 1.0), (None, BETA_BED), (phi, BETA_BED),
            (phi, (BETA_BED, film_share()))]


TILT_SEEDS = (0, 1, 2)
MODEL_SETTINGS: dict[str, Any] = {"alpha_x": 0.0, "aero_patches": 8, "hall_dashpot": True}


def tilt_run(case: tuple[str, int, float | None, float | tuple[float, float], float]
             ) -> dict[str, Any]:
    """One --tilt-shares run: (substrate, seed, phi, share, duration), 5.5 V, default bed."""
    sub, seed, phi, share, duration_s = case
    v_s = compliance.SHEAR_WAVE_SPEED_M_S
    return run_case(sub, 5.5, v_s, duration_s=duration_s, seed=seed,
                    timestep_s=timestep_for(v_s), friction_angle_deg=phi, tilt_share=share,
                    stop_off_grid=True, **MODEL_SETTINGS)


def tilt_markdown(rows: list[dict[str, Any]], duration_s: float, command: str) -> str:
    """The --tilt-shares document: one row per bed, yield and share, seeds separated by /."""
    out = ["# The bed's yield and the air's tilt shares: a trial\n",
           f"Generated by `{command}` (method in its docstring); the reading is in "
           "docs/validation_reading.md.\n",
           f"{duration_s:g} s, 5.5 V, free joint, V_s {compliance.SHEAR_WAVE_SPEED_M_S:g} m/s, "
           f"dt {timestep_for(compliance.SHEAR_WAVE_SPEED_M_S):.3g} s, the model's alpha_x 0, "
           "8 x 8 suction patches and Hall's dashpot; seeds "
           + ", ".join(map(str, TILT_SEEDS)) + " (per seed, separated by /). phi none: no "
           f"yield; phi {FRICTION_ANGLE_DEG:g} deg: Terzaghi's. Share: the rotation's part of "
           f"the suction, 1 the local law (phi none and share 1 is the default model), "
           f"{BETA_BED:.3f} the air's bed path, by path each path its own "
           f"(tilt_film_trial.path_factor, film {film_share():.3f}). Tilt: sqrt 2 x RMS pitch. "
           "Ran: the run's length, shorter where the base left the bed's grid "
           f"({SURFACE_SPAN_M} m about the start) and the run ended there.\n",
           "| bed | phi (deg) | share | ran (s) | speed (cm/s) | one-period run (periods) | "
           "its highest hop (A) | two-period run | hops per period | tilt (deg) | "
           "deepest dent (A) |",
           "|---" * 11 + "|"]
    columns = (("ran_s", ".2f"), *GAIT_COLUMNS, ("dent_max_a", ".2f"))
    for sub in ("poppy", "millet"):
        for phi, share in tilt_cases():
            runs = [r for r in rows if r["substrate"] == sub and r["phi"] == phi
                    and r["tilt_share"] == share]
            label = "by path" if isinstance(share, tuple) else beta_label(share)
            out.append(f"| {sub} | {'none' if phi is None else f'{phi:g}'} | {label} | "
                       + per_seed_cells(runs, columns) + " |")
    return "\n".join(out) + "\n"


def tilt_main(duration_s: float, out: str | None) -> None:
    cases = [(sub, seed, phi, share, duration_s) for sub in ("poppy", "millet")
             for phi, share in tilt_cases() for seed in TILT_SEEDS]
    rows = run_parallel(tilt_run, cases)
    command = command_line("yielding_bed_trial", out, "--tilt-shares")
    finish(tilt_markdown(rows, duration_s, command), out)


def main(argv: list[str] | None = None) -> None:
    args = parse_args(__doc__, argv, {"--tilt-shares": "the yield with the air's tilt shares "
                                      "on the model's settings (docstring)"})
    if args.tilt_shares:
        tilt_main(args.duration_s, args.out)
        return
    tables: list[list[dict[str, Any]]] = [[] for _ in TITLES]
    for table, sub, volts, v_s, seed, law in cases():
        kw = {"timestep_s": timestep_for(v_s)} | law
        t0 = time.perf_counter()
        r = run_case(sub, volts, v_s, duration_s=args.duration_s, seed=seed, **kw)
        tables[table].append(r)
        print(f"  {sub} {volts:g} V, V_s {v_s:g}, seed {seed}, {law or 'defaults'}: "
              f"{r['period1_periods']} one-period, {time.perf_counter() - t0:.1f} s", flush=True)
    fits = alpha_x_for_o1(tables[0][1], args.duration_s)
    command = command_line("yielding_bed_trial", args.out)
    finish(markdown(tables, fits, args.duration_s, command), args.out)


if __name__ == "__main__":
    main()
