"""The bed under the hopper: how it is built into a scene, and the height above it.

:func:`height_above_bed_m` is the one place where "height above the bed" is computed: the
suction callback (:mod:`hopper_mj.aero`) uses it for every base patch and the recorder
(:mod:`hopper_mj.simulate`) for the base-centre gap. Only the flat plane exists today; a
heightfield bed adds a branch to :func:`bed_height_m` and nothing else changes.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from reduced import paper

BED_GEOM = "bed"
BED_HALF_SIZE_M = 2.0  # the plane's visual half-extent; a plane is infinite for contact


@dataclass(frozen=True)
class BedSurface:
    """What the height function needs about the bed, read once from a compiled model.

    ``kind`` is "plane" or "none" (free space: everything is infinitely high).
    ``height_m`` is the plane's world z (planes are built horizontal).
    """

    kind: str
    height_m: float = 0.0
    geom_id: int = -1

    @classmethod
    def from_model(cls, model: mujoco.MjModel, geom_id: int | None = None) -> BedSurface:
        """The bed of ``model`` (the geom named "bed", or ``geom_id``); kind "none" if absent."""
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, BED_GEOM) if geom_id is None \
            else int(geom_id)
        if gid < 0:
            return cls("none")
        gtype = model.geom_type[gid]
        if gtype != mujoco.mjtGeom.mjGEOM_PLANE:
            raise ValueError(f"bed geom {gid} has type {gtype}; only planes are supported")
        if model.geom_bodyid[gid] != 0:
            raise ValueError("the bed plane must be static (a child of the world body)")
        quat = model.geom_quat[gid]
        if not np.allclose(np.abs(quat), [1, 0, 0, 0], atol=1e-12):
            raise ValueError("the bed plane must be horizontal (geom quat = 1 0 0 0)")
        return cls("plane", float(model.geom_pos[gid, 2]), gid)


def bed_height_m(bed: BedSurface, xy: np.ndarray) -> np.ndarray:
    """World z of the bed surface below each point ``xy`` (shape (..., 2)), in m."""
    xy = np.asarray(xy, dtype=float)
    if bed.kind == "plane":
        return np.full(xy.shape[:-1], bed.height_m)
    if bed.kind == "none":
        return np.full(xy.shape[:-1], -np.inf)
    raise ValueError(f"unknown bed kind {bed.kind!r}")


def height_above_bed_m(bed: BedSurface, points: np.ndarray, *, clip: bool = True) -> np.ndarray:
    """Height (m) of world ``points`` (shape (..., 3)) above the bed surface below them.

    The gap of the suction law (Eqs. az, ax, z3, in units of A there). ``clip=True`` clips
    it at 0 (a point pressed into the soft contact counts as touching); ``clip=False`` keeps
    the sign, so penetration shows as a negative height.
    """
    points = np.asarray(points, dtype=float)
    gap = points[..., 2] - bed_height_m(bed, points[..., :2])
    return np.maximum(gap, 0.0) if clip else gap


def add_bed(spec: mujoco.MjSpec, *, kind: str, substrate: str, mu: float,
            solref: tuple[float, float], height_m: float = 0.0) -> mujoco.MjsGeom:
    """Add the bed geom "bed" to ``spec``'s world body (a horizontal plane at ``height_m``).

    Friction (``mu``, condim 3) and ``solref`` are set on the bed as on the base, so the
    combination rules (max friction, mean solref) return exactly these values.
    """
    if kind != "plane":
        raise ValueError(f"bed={kind!r} is not one of 'plane'")
    sub = paper.substrate(substrate)
    material = spec.add_material(name="bed_" + sub.name, rgba=[*sub.color_rgb, 1.0])
    return spec.worldbody.add_geom(
        name=BED_GEOM,
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[BED_HALF_SIZE_M, BED_HALF_SIZE_M, 0.01],
        pos=[0.0, 0.0, height_m],
        friction=[mu, 0.0, 0.0],
        condim=3,
        solref=list(solref),
        material=material.name,
    )
