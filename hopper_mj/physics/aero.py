"""Aerodynamic suction and horizontal drag on the base: an ``mjcb_passive`` callback.

The paper's 2D model (Sec. 4, Eqs. ddotz, az, x, ax; alternative cutoff Eq. z3) has, per
unit mass, a damping -alpha_z omega v_z c(z/A) normal to the bed and -alpha_x omega v_x
c(z/A) along it, with c the cutoff law (:func:`hopper_core.suction.suction_cutoff`). On the
whole 3D mechanism of mass M that is the force

    F = -M omega c(gap / A) (alpha_z v_n n + alpha_x v_t),   v_n = v . n,   v_t = v - v_n n

with n the bed's upward normal (its large-scale shape: (0, 0, 1) on a level bed, where
v_n = v_z) and the gap measured along n. Here the base's underside is split into an n x n
grid of patches; patch k carries the weight w_k (its area fraction, sum 1), its own gap
and normal (:func:`hopper_mj.physics.surface.height_above_bed_m`, ``bed_normal``) and its
own velocity v + w x r_k, and the force acts at the patch point, so a tilted or rocking
platform feels a torque. For a platform parallel to a flat bed and not rotating, the patch
forces sum exactly to the 2D model's force.

The same callback carries the granular bed's contact where the model asks for it
(HopperParams.contact = "winkler"; MuJoCo's own contact with the bed is then off): m x m
points on the underside, point j of area weight w_j pushed up by its penetration e_j below
the plane and its downward speed, N_j = max(w_j (k e_j - c de_j/dt), 0) for e_j > 0 (a
Winkler bed whose whole-base heave is Lysmer's spring k and dashpot c,
:mod:`hopper_mj.physics.compliance`), and held along the bed by its horizontal dashpot
(Hall's c_t, shared alike) up to Coulomb's limit, F_j = -min(w_j c_t |v_t|, mu N_j) v_t / |v_t|
(:meth:`AeroLaw.bed_forces`).

Parameters live in the model itself, in the custom numeric field ``hopper_aero`` written
by the builder, so any number of models in one process each get their own law, and a
native (C) implementation can read the same numbers. Layout (version 5), a flat array:

    [0]  version (= 4)
    [1]  body id of the platform (the body the forces act on)
    [2]  geom id of the bed (-1: no bed, no force)
    [3]  n_patch (number of patches)
    [4]  M, total mechanism mass (kg)
    [5]  omega, motor angular frequency (rad/s)
    [6]  alpha_z (Eq. az)
    [7]  alpha_x (Eq. ax)
    [8]  A, recoil amplitude (m): the length unit of the cutoff
    [9]  cutoff law: 0 = exp(-z/h) (Eq. az), 1 = 1 / (1 + (z/h)^3) (Eq. z3)
    [10] h, the cutoff height in units of A (h_m, or h_PP / A for the cubic law)
    [11] geom id of the bed's large-scale shape, a heightfield whose normal is n (-1: level)
    [12] the bed's contact here: 0 = none (MuJoCo's contact), 1 = the Winkler bed
    [13] m_point, its number of points
    [14] k, its heave spring on the whole base (N/m)
    [15] c, its heave dashpot on the whole base (N s/m)
    [16] mu, Coulomb's friction coefficient
    [17] c_t, its horizontal dashpot on the whole base (N s/m)
    [18] [19] the points' largest |x| and |y|, [20] [21] their lowest and highest z (m,
         platform frame; 0 without points): the bound by which the C law skips the
         points when none can reach the bed (:func:`point_extent`)
    [22] the suction's normal part: 0 = the local law (Eq. z3 patch by patch), 1 = the
         pressure field (:mod:`hopper_mj.physics.pressure_field`; the cubic law only)
    [23] the field's patch grid side n (n x n = n_patch patches, in patch_grid's order; 0
         for the local law), [24] its film scale r_1 (0 for the local law)
    [25 + 4k .. 28 + 4k] patch k: x, y, z in the platform body frame (m), weight w_k
    then [25 + 4 n_patch + 4j ..] point j: x, y, z in the platform body frame (m), weight w_j
    then, for the field, C_bed (n_patch x n_patch, row by row)

With the field, the patches' pressures along the bed's normal solve (C_bed + r_1 L(s)) p =
v_n (v_n their speeds into the bed along n, s_k = (gap_k / (h A))^3, L the film operator)
and patch k takes -alpha_z M omega w_k p_k n; the drag along the bed stays local.

:mod:`hopper_mj.physics.callback` installs this law (or its C twin) as ``mjcb_passive``.
"""

from __future__ import annotations

import dataclasses
import weakref
from dataclasses import dataclass, field

import mujoco
import numpy as np

from hopper_core.suction import suction_cutoff
from hopper_mj.physics import pressure_field
from hopper_mj.physics.surface import BedSurface, bed_normal, height_above_bed_m

NUMERIC_NAME = "hopper_aero"
LAYOUT_VERSION = 5
HEADER_SIZE = 25
PATCH_STRIDE = 4
CUTOFF_CODES = {"exp": 0, "cubic": 1}
SUCTION_MODEL_CODES = {"local": 0, "field": 1}
BED_LAW_CODES = {"none": 0, "winkler": 1}


def patch_grid(length_m: float, width_m: float, thickness_m: float, n: int) -> np.ndarray:
    """Centres and weights of an n x n grid on the base underside, shape (n*n, 4).

    Columns: x, y, z in the platform frame (origin at the base box centre, z up, so the
    underside is z = -thickness/2), and the area weight 1/n^2.
    """
    xs = (np.arange(n) + 0.5) / n * length_m - 0.5 * length_m
    ys = (np.arange(n) + 0.5) / n * width_m - 0.5 * width_m
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    out = np.empty((n * n, 4))
    out[:, 0] = gx.ravel()
    out[:, 1] = gy.ravel()
    out[:, 2] = -0.5 * thickness_m
    out[:, 3] = 1.0 / (n * n)
    return out


@dataclass(frozen=True)
class WinklerBed:
    """The bed's contact carried by the law (module docstring): the whole base's heave
    spring (N/m) and dashpot (N s/m), Coulomb's mu, the whole base's horizontal dashpot
    (N s/m) and the points (m, 4): x, y, z in the platform frame and area weight."""

    stiffness_n_m: float
    damping_n_s_m: float
    mu: float
    shear_damping_n_s_m: float
    points: np.ndarray


def pack(*, body_id: int, bed_geom_id: int, mass_kg: float, omega_rad_s: float, alpha_z: float,
         alpha_x: float, amplitude_m: float, cutoff: str, h: float,
         patches: np.ndarray, shape_geom_id: int = -1,
         winkler: WinklerBed | None = None, suction_model: str = "local") -> np.ndarray:
    """The ``hopper_aero`` numeric array (the layout of the module docstring); the field
    needs the cubic cutoff and patches on a square grid (patch_grid's)."""
    patches = np.asarray(patches, dtype=float).reshape(-1, PATCH_STRIDE)
    side = int(round(np.sqrt(len(patches))))
    field_rows = np.zeros(0)
    if suction_model == "field":
        if cutoff != "cubic" or side * side != len(patches):
            raise ValueError(f"suction_model='field' needs cutoff='cubic' and n x n patches "
                             f"(got cutoff={cutoff!r}, {len(patches)} patches)")
        field_rows = pressure_field.bed_conductance(side).ravel()
        field_head = [SUCTION_MODEL_CODES["field"], side, pressure_field.film_scale(side)]
    else:
        field_head = [SUCTION_MODEL_CODES[suction_model], 0, 0.0]
    points = (np.zeros((0, PATCH_STRIDE)) if winkler is None
              else np.asarray(winkler.points, dtype=float).reshape(-1, PATCH_STRIDE))
    bed = ([0, 0, 0.0, 0.0, 0.0, 0.0] if winkler is None else
           [BED_LAW_CODES["winkler"], len(points), winkler.stiffness_n_m,
            winkler.damping_n_s_m, winkler.mu, winkler.shear_damping_n_s_m])
    header = [LAYOUT_VERSION, body_id, bed_geom_id, len(patches), mass_kg, omega_rad_s,
              alpha_z, alpha_x, amplitude_m, CUTOFF_CODES[cutoff], h, shape_geom_id, *bed,
              *point_extent(points), *field_head]
    return np.concatenate([np.asarray(header, dtype=float), patches.ravel(), points.ravel(),
                           field_rows])


def point_extent(points: np.ndarray) -> np.ndarray:
    """(largest |x|, largest |y|, lowest z, highest z) of points (m, >= 3) in the platform
    frame; zeros for none. In any attitude R, every point's height R p_j above the frame
    origin is at least min(R_zz z_lo, R_zz z_hi) - |R_zx| x_max - |R_zy| y_max."""
    pts = np.asarray(points, dtype=float)
    if len(pts) == 0:
        return np.zeros(4)
    return np.array([np.abs(pts[:, 0]).max(), np.abs(pts[:, 1]).max(), pts[:, 2].min(),
                     pts[:, 2].max()])


def numeric_size(n_patch: int, n_point: int, field: bool = False) -> int:
    """The ``hopper_aero`` numeric's length for these counts (``field``: with C_bed)."""
    return HEADER_SIZE + PATCH_STRIDE * (n_patch + n_point) + (n_patch**2 if field else 0)


@dataclass(frozen=True)
class AeroLaw:
    """The unpacked ``hopper_aero`` parameters of one model (cached per model)."""

    body_id: int
    bed: BedSurface
    mass_kg: float
    omega_rad_s: float
    alpha_z: float
    alpha_x: float
    amplitude_m: float
    cutoff: str
    h: float
    patch_pos_m: np.ndarray  # (n, 3), platform frame
    patch_weight: np.ndarray  # (n,)
    winkler: WinklerBed | None = None  # the bed's contact, if the law carries it
    field_conductance: np.ndarray | None = None  # C_bed of the pressure field (None: local)
    film_scale: float = 0.0  # the field's r_1
    # Derived in __post_init__; not constructor arguments, not part of repr, ==, hash.
    _k: np.ndarray = field(init=False, repr=False, compare=False)
    _pt: np.ndarray = field(init=False, repr=False, compare=False)
    _extent: np.ndarray = field(init=False, repr=False, compare=False)

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> AeroLaw | None:
        """Read the law from ``model``'s numeric field; None if the model has none."""
        nid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, NUMERIC_NAME)
        if nid < 0:
            return None
        adr, size = int(model.numeric_adr[nid]), int(model.numeric_size[nid])
        data = np.array(model.numeric_data[adr : adr + size])
        if size < HEADER_SIZE or int(data[0]) != LAYOUT_VERSION:
            raise ValueError(
                f"numeric {NUMERIC_NAME!r} has layout version {data[0] if size else None}; "
                f"this code reads version {LAYOUT_VERSION} (rebuild the model)"
            )
        n, n_point, field = int(data[3]), int(data[13]), int(data[22]) == 1
        if size != numeric_size(n, n_point, field):
            raise ValueError(f"numeric {NUMERIC_NAME!r} has size {size}, expected "
                             f"{numeric_size(n, n_point, field)} for {n} patches and {n_point} "
                             f"bed points{' and the field' if field else ''}")
        end = HEADER_SIZE + PATCH_STRIDE * (n + n_point)
        rows = data[HEADER_SIZE:end].reshape(n + n_point, PATCH_STRIDE)
        if field and (int(data[23]) ** 2 != n or int(data[9]) != CUTOFF_CODES["cubic"]):
            raise ValueError(f"numeric {NUMERIC_NAME!r}: the field needs {int(data[23])}^2 = "
                             f"{n} patches and the cubic cutoff (rebuild the model)")
        patches = rows[:n]
        extent = point_extent(rows[n:])
        if not np.array_equal(data[18:22], extent):  # the C law skips points by these
            raise ValueError(f"numeric {NUMERIC_NAME!r} gives the bed points' extent "
                             f"{data[18:22].tolist()}, but its points span {extent.tolist()} "
                             "(rebuild the model)")
        winkler = None
        if int(data[12]) == BED_LAW_CODES["winkler"]:
            winkler = WinklerBed(stiffness_n_m=data[14], damping_n_s_m=data[15], mu=data[16],
                                 shear_damping_n_s_m=data[17], points=rows[n:].copy())
        codes = {v: k for k, v in CUTOFF_CODES.items()}
        bed_id, shape_id = int(data[2]), int(data[11])
        bed = BedSurface("none") if bed_id < 0 else BedSurface.from_model(model, bed_id)
        if bed_id >= 0:  # the numeric names the shape (the C law reads it there too)
            shape = None if shape_id < 0 else BedSurface.from_model(model, shape_id)
            bed = dataclasses.replace(bed, shape=shape)
        return cls(
            body_id=int(data[1]), bed=bed, mass_kg=data[4], omega_rad_s=data[5],
            alpha_z=data[6], alpha_x=data[7], amplitude_m=data[8], cutoff=codes[int(data[9])],
            h=data[10], patch_pos_m=patches[:, :3].copy(), patch_weight=patches[:, 3].copy(),
            winkler=winkler,
            field_conductance=data[end:].reshape(n, n).copy() if field else None,
            film_scale=float(data[24]),
        )

    @property
    def acts(self) -> bool:
        """Whether the law applies anything on a bed (a suction coefficient or the bed)."""
        return self.alpha_z != 0 or self.alpha_x != 0 or self.winkler is not None

    def __post_init__(self) -> None:
        # Per-model constants of the hot path (the law itself is :meth:`patch_forces`).
        object.__setattr__(self, "_k", self.mass_kg * self.omega_rad_s * self.patch_weight)
        object.__setattr__(self, "_pt", np.ascontiguousarray(self.patch_pos_m.T))  # (3, n)
        object.__setattr__(self, "_extent", point_extent(
            np.zeros((0, 3)) if self.winkler is None else self.winkler.points))


    def patch_forces(self, xpos: np.ndarray, xmat: np.ndarray, lin_vel: np.ndarray,
                     ang_vel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lever arms (3, n) and forces (3, n) on the patches, world coordinates.

        ``xpos`` (3,) and ``xmat`` (3, 3) are the platform frame in world coordinates;
        ``lin_vel`` (3,) the velocity of the frame origin and ``ang_vel`` (3,) the angular
        velocity, both world. Patch k at lever r_k = R p_k moves at v_k = v + w x r_k and
        feels F_k = -w_k M omega c(gap_k / A) (alpha_z v_n n + alpha_x v_t) with the bed's
        normal n there, v_n = v_k . n and v_t = v_k - v_n n: Eqs. (az), (ax) with the
        cutoff of :func:`hopper_core.suction.suction_cutoff`, normal and tangential to the
        bed. With the pressure field the normal part is -w_k M omega alpha_z p_k n, p the
        field's pressures for the patches' v_n (module docstring).
        """
        r = xmat @ self._pt  # (3, n) lever arms
        wx, wy, wz = ang_vel
        skew = np.array([[0.0, -wz, wy], [wz, 0.0, -wx], [-wy, wx, 0.0]])
        vel = skew @ r
        vel += lin_vel[:, None]
        points = (r + xpos[:, None]).T
        gap_a = height_above_bed_m(self.bed, points) / self.amplitude_m
        kc = self._k * suction_cutoff(gap_a, law=self.cutoff, h=self.h)
        n = bed_normal(self.bed, points[:, :2]).T  # (3, n); (-0, -0, 1) on a level bed
        vn = vel[0] * n[0] + vel[1] * n[1] + vel[2] * n[2]
        tangential = -self.alpha_x * (kc * (vel - vn * n))
        if self.field_conductance is None:
            return r, tangential + (-self.alpha_z * (kc * vn)) * n
        side = int(round(np.sqrt(vn.size)))
        p = pressure_field.field_pressures(self.field_conductance, self.film_scale, side,
                                           np.maximum(gap_a, 0.0) / self.h, vn)
        return r, tangential + (-self.alpha_z * (self._k * p)) * n

    def bed_forces(self, xpos: np.ndarray, xmat: np.ndarray, lin_vel: np.ndarray,
                   ang_vel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lever arms (..., m, 3) and forces (..., m, 3) of the Winkler bed on its points,
        world coordinates, for platform frames ``xpos`` (..., 3), ``xmat`` (..., 3, 3) moving
        at ``lin_vel`` (..., 3) (the frame origin) and ``ang_vel`` (..., 3): point j at
        lever r_j = R p_j, depth e_j = z_bed - z_j below the level plane, moving at v_j,
        takes N_j = max(w_j (k e_j - c v_jz), 0) where e_j > 0, and the friction
        -min(w_j c_t |v_jt|, mu N_j) v_jt / |v_jt| on its horizontal velocity v_jt (a
        point that bears and does not slide takes none). Zero without the bed."""
        bed = self.winkler
        lead = np.shape(xpos)[:-1]
        if bed is None:
            return np.zeros((*lead, 0, 3)), np.zeros((*lead, 0, 3))
        r = np.swapaxes(np.asarray(xmat) @ bed.points[:, :3].T, -1, -2)
        w = np.asarray(ang_vel)[..., None, :]
        vel = np.asarray(lin_vel)[..., None, :] + np.cross(w, r)
        depth = self.bed.height_m - (np.asarray(xpos)[..., None, 2] + r[..., 2])
        weight = bed.points[:, 3]
        push = (weight * bed.stiffness_n_m) * depth - (weight * bed.damping_n_s_m) * vel[..., 2]
        normal = np.where(depth > 0.0, np.maximum(push, 0.0), 0.0)
        slip = np.sqrt(vel[..., 0] ** 2 + vel[..., 1] ** 2)
        drag = np.broadcast_to(weight * bed.shear_damping_n_s_m, slip.shape)
        limit = bed.mu * normal
        capped = drag * slip > limit
        hold = -np.where(capped, limit / np.where(capped, slip, 1.0), drag)
        return r, np.stack([hold * vel[..., 0], hold * vel[..., 1], normal], axis=-1)

    def bed_net_force_n(self, pos: np.ndarray, quat: np.ndarray, lin_vel: np.ndarray,
                        ang_vel: np.ndarray) -> np.ndarray:
        """The Winkler bed's net force (n, 3) on the platform (N, world) for poses ``pos``
        (n, 3), ``quat`` (n, 4) and velocities (n, 3) each (what a run records)."""
        pos = np.asarray(pos, dtype=float)
        out = np.zeros((len(pos), 3))
        if self.winkler is None:
            return out
        quat = np.asarray(quat, dtype=float)
        x_max, y_max, z_lo, z_hi = self._extent
        zx, zy, zz = quat_z_row(quat).T  # first the extent's bound (point_extent), 1 nm wide
        low = np.minimum(zz * z_lo, zz * z_hi) - np.abs(zx) * x_max - np.abs(zy) * y_max
        near = np.flatnonzero(pos[:, 2] + low < self.bed.height_m + 1e-9)
        xmat = quat_to_mat(quat[near])
        lowest = pos[near, 2] + (xmat[:, 2, :] @ self.winkler.points[:, :3].T).min(axis=1)
        touch = lowest < self.bed.height_m  # the others touch nothing
        rows = near[touch]
        _, f = self.bed_forces(pos[rows], xmat[touch], np.asarray(lin_vel)[rows],
                               np.asarray(ang_vel)[rows])
        out[rows] = f.sum(axis=-2)
        return out

    def wrench(self, model: mujoco.MjModel, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """Total force and torque about the platform origin (world coordinates) now: the
        suction's and, where the law carries it, the bed's."""
        b = self.body_id
        vel6 = np.empty(6)
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_XBODY, b, vel6, 0)
        xmat = data.xmat[b].reshape(3, 3)
        r, f = self.patch_forces(data.xpos[b], xmat, vel6[3:], vel6[:3])
        rb, fb = self.bed_forces(data.xpos[b], xmat, vel6[3:], vel6[:3])
        r, f = np.concatenate([r, rb.T], axis=1), np.concatenate([f, fb.T], axis=1)
        rf = r @ f.T  # sum_k r_i F_j
        torque = np.array([rf[1, 2] - rf[2, 1], rf[2, 0] - rf[0, 2], rf[0, 1] - rf[1, 0]])
        return f.sum(axis=1), torque


def quat_z_row(quat: np.ndarray) -> np.ndarray:
    """The third rows (n, 3) of the rotation matrices of unit quaternions (n, 4), (w, x, y,
    z): the world z of the frame's axes."""
    w, x, y, z = np.asarray(quat, dtype=float).T
    return np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)


def quat_z_axis(quat: np.ndarray) -> np.ndarray:
    """The third columns (n, 3) of the rotation matrices of unit quaternions (n, 4), (w, x,
    y, z): the frame's z axis in world coordinates (quat_to_mat's [..., 2], the same bits)."""
    w, x, y, z = np.asarray(quat, dtype=float).T
    return np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], -1)


def quat_to_mat(quat: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) of unit quaternions (n, 4), (w, x, y, z)."""
    w, x, y, z = np.asarray(quat, dtype=float).T
    ez = quat_z_axis(quat)  # the third column; the third row is quat_z_row
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), ez[..., 0]], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), ez[..., 1]], -1),
        quat_z_row(quat),
    ], -2)


_registry: weakref.WeakKeyDictionary[mujoco.MjModel, AeroLaw | None] = (
    weakref.WeakKeyDictionary())  # the laws read so far; never keeps a model alive


def law_of(model: mujoco.MjModel) -> AeroLaw | None:
    """The law of ``model`` (read once per model object)."""
    if model not in _registry:
        _registry[model] = AeroLaw.from_model(model)
    return _registry[model]


def is_cached(model: mujoco.MjModel) -> bool:
    """Whether the law of ``model`` has been read and is kept (:func:`law_of`)."""
    return model in _registry


def forget(model: mujoco.MjModel) -> None:
    """Drop the cached law of ``model`` (read again on next use)."""
    _registry.pop(model, None)


def passive_callback(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """The ``mjcb_passive`` callback: add the suction/drag wrench to ``qfrc_passive``.

    Models without a ``hopper_aero`` numeric field are left untouched.
    """
    law = _acting_law(model)
    if law is not None:
        force, torque = law.wrench(model, data)
        body = law.body_id
        mujoco.mj_applyFT(model, data, force, torque, data.xpos[body], body, data.qfrc_passive)


def _acting_law(model: mujoco.MjModel) -> AeroLaw | None:
    """The law of ``model`` if it applies anything (a bed, a nonzero coefficient), else None."""
    law = law_of(model)
    if law is None or law.bed.kind == "none" or not law.acts:
        return None
    return law


def reference_wrench(model: mujoco.MjModel, data: mujoco.MjData
                     ) -> tuple[np.ndarray, np.ndarray] | None:
    """The Python law's (force, torque) now, or None where it applies nothing."""
    law = _acting_law(model)
    return None if law is None else law.wrench(model, data)
