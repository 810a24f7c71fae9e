"""Heightfield beds in MuJoCo: the height function against MuJoCo's own ray casts and
contacts, the native suction law against the Python one, the model, and the resting test."""

from __future__ import annotations

import contextlib
import dataclasses

import mujoco
import numpy as np
import pytest

from hopper_core import paper
from hopper_core.suction import suction_cutoff
from hopper_mj.engine.runner import run
from hopper_mj.physics import aero, callback, compliance, native
from hopper_mj.physics import bed as hbed
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams
from hopper_mj.physics.surface import BED_GEOM, CONTACT_BED_GEOM, BedSurface, bed_height_m

SHORT = dict(bed="heightfield", bed_length_m=0.12, bed_width_m=0.06, bed_behind_m=0.03)
SLOPED = HopperParams(substrate="poppy", bed_slope_deg=8.0, ripple_amplitude_m=0.5e-3,
                      ripple_wavelength_m=0.01, **SHORT)


@pytest.fixture(scope="module")
def sloped_model() -> mujoco.MjModel:
    return hm.build_model(SLOPED)


def _away(model: mujoco.MjModel) -> mujoco.MjData:
    """Data with the platform lifted far above the bed (rays and contacts see only the bed)."""
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, 0)
    d.qpos[2] = 1.0
    mujoco.mj_forward(model, d)
    return d


@pytest.mark.parametrize("geom", [BED_GEOM, CONTACT_BED_GEOM])
def test_height_function_matches_mujoco_ray_casts(sloped_model, geom):
    """Both hfields: the bed that is seen and sucks (group 0) and the upper envelope the
    base collides with (base_contact="envelope", invisible group 3)."""
    m = sloped_model
    d = _away(m)
    gid = m.geom(geom).id
    bed = BedSurface.from_model(m, gid)
    assert bed.kind == "heightfield"
    groups = np.zeros(6, np.uint8)
    groups[m.geom_group[gid]] = 1
    x0, x1, y0, y1 = bed.extent_m
    rng = np.random.default_rng(7)
    dx, dy = bed.cell_m
    pts = np.concatenate([
        np.stack([rng.uniform(x0, x1, 3000), rng.uniform(y0, y1, 3000)], axis=1),
        # on the cell diagonals and edges, where the two triangles meet
        np.stack([x0 + dx * (np.arange(300) + 0.5), y0 + dy * (np.arange(300) + 0.5)], 1),
        np.stack([x0 + dx * np.arange(1, 301), y0 + dy * (np.arange(300) + 0.3)], 1),
    ])
    want = bed_height_m(bed, pts)
    geomid = np.zeros(1, np.int32)
    top = 0.2
    got = np.empty(len(pts))
    for k, (x, y) in enumerate(pts):
        dist = mujoco.mj_ray(m, d, np.array([x, y, top]), np.array([0.0, 0.0, -1.0]),
                             groups, 1, -1, geomid)
        assert geomid[0] == gid
        got[k] = top - dist
    assert np.abs(got - want).max() < 1e-12


def _face_plane_heights_m(bed: BedSurface, xy: np.ndarray) -> np.ndarray:
    """World z at ``xy`` of the planes of the triangles of the cells within one cell of it
    (each cell split along its (r, c)-(r+1, c+1) diagonal, as MuJoCo triangulates it)."""
    nrow, ncol = bed.grid_shape
    dx, dy = bed.cell_m
    fc = (xy[0] - bed.origin_xy_m[0] + bed.half_size_m[0]) / dx
    fr = (xy[1] - bed.origin_xy_m[1] + bed.half_size_m[1]) / dy
    out = []
    for r in range(int(fr) - 1, int(fr) + 2):
        for c in range(int(fc) - 1, int(fc) + 2):
            if 0 <= r < nrow - 1 and 0 <= c < ncol - 1:
                u, v = fc - c, fr - r
                h00, h10 = bed.data[r, c], bed.data[r, c + 1]
                h01, h11 = bed.data[r + 1, c], bed.data[r + 1, c + 1]
                out += [h00 + u * (h10 - h00) + v * (h11 - h10),
                        h00 + u * (h11 - h01) + v * (h01 - h00)]
    return bed.height_m + bed.elevation_m * np.array(out)


@pytest.mark.parametrize("base_contact", ["envelope", "spheres"])
def test_height_function_matches_mujoco_contacts(base_contact):
    """Contact spheres pressed into the bed at random places: each contact's point on the
    bed side lies on the surface of :func:`bed_height_m` of the hfield they collide with
    (the upper envelope for "envelope", the grains for "spheres"), or, for the seam hits
    MuJoCo >= 4.2 projects onto exterior faces (changelog 4.2.0, item 12), on the plane of
    one of that surface's triangles within a cell of it; both to 1e-12 m."""
    m = hm.build_model(dataclasses.replace(SLOPED, base_contact=base_contact))
    bed_id = m.geom(CONTACT_BED_GEOM if base_contact == "envelope" else BED_GEOM).id
    bed = BedSurface.from_model(m, bed_id)
    d = mujoco.MjData(m)
    rng = np.random.default_rng(11)
    checked = walls = projected = 0
    worst = 0.0
    for _ in range(40):
        mujoco.mj_resetDataKeyframe(m, d, 0)
        x, y = rng.uniform(-0.01, 0.07), rng.uniform(-0.01, 0.01)
        d.qpos[0], d.qpos[1] = x, y
        mujoco.mj_kinematics(m, d)
        # lower the platform until its lowest sphere just penetrates
        lowest = np.inf
        for k in range(SLOPED.contact_spheres**2):
            g = m.geom(hm.CONTACT_SPHERE.format(k)).id
            c = d.geom_xpos[g]
            gap = c[2] - m.geom_size[g, 0] - bed_height_m(bed, c[:2])
            lowest = min(lowest, gap)
        d.qpos[2] -= lowest + 2e-6
        mujoco.mj_forward(m, d)
        for con in d.contact[: d.ncon]:
            assert bed_id in (con.geom1, con.geom2)
            normal = con.frame[:3] if con.geom1 == bed_id else -con.frame[:3]  # bed -> sphere
            if normal[2] < 0.5:
                # MuJoCo resolves some sphere-prism overlaps through a prism's vertical
                # side wall (3 % here on MuJoCo 4.2; docs/heightfield.md): not on the surface
                walls += 1
                continue
            surface = con.pos - 0.5 * con.dist * normal  # the bed's side of the contact
            off = abs(surface[2] - bed_height_m(bed, surface[:2]))
            if off > 1e-12:
                projected += 1
                off = np.abs(_face_plane_heights_m(bed, surface[:2]) - surface[2]).min()
            worst = max(worst, off)
            checked += 1
    assert checked > 200
    assert walls < 0.25 * (walls + checked)
    assert projected < 0.25 * checked  # most contacts are on the surface itself
    assert worst < 1e-12


@pytest.mark.parametrize("params", [
    HopperParams(substrate="poppy", **SHORT),
    SLOPED,
    HopperParams(substrate="millet", bed_feature="crater", feature_x_m=0.02,
                 feature_height_m=2e-3, feature_width_m=0.03, **SHORT),
], ids=["poppy-level", "poppy-slope-ripples", "millet-crater"])
def test_native_suction_equals_python_on_heightfields(params):
    m = hm.build_model(params)
    native.verify(m, aero.reference_wrench)  # the loader's own check
    d = mujoco.MjData(m)
    rng = np.random.default_rng(5)
    worst = 0.0
    for k in range(300):
        mujoco.mj_resetDataKeyframe(m, d, 0)
        d.qpos[0], d.qpos[1] = rng.uniform(-0.02, 0.08), rng.uniform(-0.015, 0.015)
        d.qpos[2] += rng.uniform(0.0, 1e-3) + (d.qpos[0] * np.tan(np.radians(
            params.bed_slope_deg)))
        if k % 2:  # tilted and rotating
            q = np.array([1.0, *rng.normal(scale=0.08, size=3)])
            d.qpos[3:7] = q / np.linalg.norm(q)
        d.qvel[:6] = rng.normal(scale=0.3, size=6)
        mujoco.mj_forward(m, d)
        force, torque = aero.reference_wrench(m, d)
        status, f, t = native.wrench(m, d)
        assert status == 1
        want = np.concatenate([force, torque])
        worst = max(worst, np.abs(np.concatenate([f, t]) - want).max() / np.abs(want).max())
    assert worst < 1e-12


def test_suction_sees_the_grains_below_each_patch():
    """A level platform resting on millet: each patch's gap is its height above the surface
    the base rests on directly below it (the grains' upper envelope), so riding on the tall
    grains under some cells, it feels less suction than at the same height on a plane."""
    p = HopperParams(substrate="millet", alpha_z=2.0, **SHORT)
    m = hm.build_model(p)
    law = aero.law_of(m)
    assert law.bed.geom_id == m.geom(CONTACT_BED_GEOM).id
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    b = m.body(hm.PLATFORM).id
    vel = np.array([0, 0, -0.1])
    r, f = law.patch_forces(d.xpos[b], d.xmat[b].reshape(3, 3), vel, np.zeros(3))
    pts = (r + d.xpos[b][:, None]).T
    gap = pts[:, 2] - bed_height_m(law.bed, pts[:, :2])
    expect = -law.mass_kg * law.omega_rad_s * law.patch_weight * law.alpha_z * vel[2] \
        * suction_cutoff(gap / law.amplitude_m, law=law.cutoff, h=law.h)
    assert np.allclose(f[2], expect, rtol=1e-12, atol=0)
    assert len(gap) == p.aero_patches_heightfield**2
    # the base starts initial_gap_m above its highest support: every patch is above the
    # surface, by amounts that differ with the grain tops under each
    assert gap.min() > 0.5 * p.initial_gap_m
    assert np.ptp(gap) > 0.1 * paper.substrate("millet").grain_diameter_m
    # the plane at the same height above its rest (patch weights sum to 1 on both)
    mp = hm.build_model(HopperParams(substrate="millet", alpha_z=2.0))
    dp = mujoco.MjData(mp)
    mujoco.mj_resetDataKeyframe(mp, dp, 0)
    mujoco.mj_forward(mp, dp)
    _, fp = aero.law_of(mp).patch_forces(dp.xpos[b], dp.xmat[b].reshape(3, 3), vel,
                                         np.zeros(3))
    assert 0 < f[2].sum() < 0.9 * fp[2].sum()  # less suction on the grains


def _userdata_path(spec, hfield, blob):
    """The previous way of handing MjSpec an hfield: its userdata, from a Python list."""
    hfield.nrow, hfield.ncol = (int(v) for v in np.frombuffer(blob, dtype=np.int32, count=2))
    hfield.userdata = np.frombuffer(blob, dtype=np.float32, offset=8).tolist()


def _mjb(m: mujoco.MjModel) -> bytes:
    """The binary model (MJB) of ``m``: all of it, sizes, options, names and arrays."""
    buf = np.zeros(mujoco.mj_sizeModel(m), np.uint8)
    mujoco.mj_saveModel(m, None, buf)
    return buf.tobytes()


def _assert_same_arrays(a: mujoco.MjModel, b: mujoco.MjModel, *, but: tuple[str, ...] = ()
                        ) -> None:
    """Every array of MjModel but ``but`` equal in dtype, shape and bytes."""
    names = [n for n in dir(mujoco.MjModel) if not n.startswith("_") and n not in but
             and isinstance(getattr(a, n), np.ndarray)]
    assert len(names) > 300 and "hfield_data" in names and "geom_aabb" in names
    for name in names:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), name


@pytest.mark.parametrize("kw", [dict(substrate="poppy"), dict(substrate="millet",
                                                             bed_slope_deg=8.0),
                                dict(substrate="glass")])
def test_hfields_from_memory_files_equal_the_userdata_path_bit_for_bit(kw, monkeypatch):
    """The elevations reach MuJoCo as in-memory hfield files (spec.assets, MuJoCo's custom
    binary format) and the trial compiles see 2 x 2 stand-ins; the compiled model is the
    one the userdata list and full trial compiles gave, to the bit (every array: hfields,
    the suction's numeric, the start keyframe; but the files' names in the model's paths);
    a flat (glass) bed too. MJCF text carries the elevations and loads in plain MuJoCo."""
    p = HopperParams(**kw, **SHORT)
    new = hm.build_model(p)
    with monkeypatch.context() as mp:
        mp.setattr(hbed, "attach_hfield_file", _userdata_path)
        mp.setattr(hbed, "stand_in_hfields", lambda spec: contextlib.nullcontext())
        old = hm.build_model(p)
    assert new.nhfield == old.nhfield >= 2  # grains, envelope (and the slope's shape)
    _assert_same_arrays(new, old, but=("hfield_pathadr",))  # a file's name, or none
    assert new.nhfielddata == int(np.sum(new.hfield_nrow * new.hfield_ncol))
    text = mujoco.MjModel.from_xml_string(hm.to_xml(p, suction_plugin=False))
    assert np.array_equal(text.hfield_nrow, new.hfield_nrow)
    assert np.abs(np.asarray(text.hfield_data) - np.asarray(new.hfield_data)).max() < 1e-5


def _qpos_run(model: mujoco.MjModel, steps: int = 2000) -> np.ndarray:
    """qpos after each of ``steps`` mj_step from the start keyframe (native callback)."""
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, 0)
    out = np.empty((steps, model.nq))
    with callback.installed(model, native=True):
        for k in range(steps):
            mujoco.mj_step(model, d)
            out[k] = d.qpos
    return out


def test_kept_hfield_files_and_vfs_compile_the_plain_model_bit_for_bit():
    """build_model's compile (hfield files kept with the bed, mounted once in a kept MjVfs:
    hbed.compile_spec) gives the model of a plain ``spec.compile()`` of freshly normalised
    files, to the bit (every array, the binary model, 2000 steps of qpos), for the build that
    mounts the files, the next point of a sweep on that bed (the VFS reused) and another
    bed after it (same file names, new data); the spec keeps its assets."""
    p = HopperParams(substrate="poppy", bed_slope_deg=4.0, **SHORT)  # three hfields
    points = (p, dataclasses.replace(p, voltage_v=3.0), dataclasses.replace(p, bed_seed=7))
    for q in points:
        spec = hm.build_spec(q)
        assets = dict(spec.assets)
        kept = hbed.compile_spec(spec)
        assert spec.assets == assets and all(spec.assets[k] is v for k, v in assets.items())
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(hbed, "hfield_file", hbed.make_hfield_file)  # normalised anew
            plain = hm.build_spec(q).compile()
        _assert_same_arrays(kept, plain)
        assert _mjb(kept) == _mjb(plain)
        assert np.array_equal(_qpos_run(kept), _qpos_run(plain))
    assert len(hbed._kept_vfs) == 1  # the last bed's files only


def test_hfield_files_are_kept_with_read_only_elevations_only():
    """A read-only elevation (the cached bed layers') keeps its hfield file while it lives;
    a writable one is normalised anew each time."""
    layers = hbed.bed_layers(HopperParams(substrate="millet", **SHORT))
    kept = hbed.hfield_file(layers.elevation)
    assert hbed.hfield_file(layers.elevation) is kept
    assert kept == hbed.make_hfield_file(layers.elevation)
    writable = layers.elevation.copy()
    assert hbed.hfield_file(writable) is not hbed.hfield_file(writable)
    gone = layers.elevation.copy()
    gone.setflags(write=False)
    hbed.hfield_file(gone)
    key = id(gone)
    assert key in hbed._hfield_files
    del gone
    assert key not in hbed._hfield_files


@pytest.mark.parametrize("slope_deg", [-20.0, 30.0])
def test_free_platform_starts_on_the_grade_of_a_sloped_bed(slope_deg):
    """The start lies parallel to the grade, its base initial_gap_m above the bed along the
    grade's normal (a level start on 30 deg would sink its uphill edge 11 mm into the bed),
    and it stays on the bed while it hops."""
    p = HopperParams(substrate="poppy", bed="heightfield", bed_slope_deg=slope_deg,
                     bed_length_m=0.3, bed_width_m=0.2, voltage_v=5.5)
    m = hm.build_model(p)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(hm.KEYFRAME).id)
    mujoco.mj_forward(m, d)
    b = m.body("platform").id
    grade = np.radians(slope_deg)
    normal = np.array([-np.sin(grade), 0.0, np.cos(grade)])
    np.testing.assert_allclose(d.xmat[b].reshape(3, 3)[:, 2], normal, atol=1e-12)
    centre = d.xpos[b] - 0.5 * p.platform_thickness_m * normal  # underside centre
    assert centre @ normal == pytest.approx(p.initial_gap_m, abs=1e-12)  # bed plane: n.x = 0
    tr = run(p, duration_s=0.1, seed=0)
    gap = tr.gap_m[tr.time_s > 0.02]
    assert np.all(gap > -0.2 * p.amplitude_m) and np.median(gap) < 5 * p.amplitude_m


def test_model_build_reuses_the_bed_and_its_envelope():
    """Points of a sweep that share the bed share its layers and the envelope the base
    collides with (not rebuilt for another voltage); another contact cell gets its own."""
    p = HopperParams(substrate="poppy", **SHORT)
    layers = hbed.bed_layers(p)
    touched = hbed.contact_elevation(p, layers)
    other = dataclasses.replace(p, voltage_v=3.0, alpha_x=0.5)
    assert hbed.bed_layers(other) is layers
    assert hbed.contact_elevation(other, hbed.bed_layers(other)) is touched
    assert not touched.flags.writeable
    wide = dataclasses.replace(p, contact_spheres=4)
    assert hbed.contact_elevation(wide, layers) is not touched


def test_heightfield_model_structure_and_rebuild():
    p = HopperParams(substrate="cornmeal", **SHORT)
    assert p.resolved_base_contact == "envelope"
    m = hm.build_model(p)
    assert m.nhfield == 2 and m.geom(BED_GEOM).type == mujoco.mjtGeom.mjGEOM_HFIELD
    base = m.geom(hm.BASE).id
    assert m.geom_contype[base] == 0 and m.geom_conaffinity[base] == 0
    # the grains are seen and sucked, the envelope is what the spheres collide with
    bed, env = m.geom(BED_GEOM), m.geom(CONTACT_BED_GEOM)
    assert bed.contype[0] == 0 and bed.conaffinity[0] == 0
    assert env.contype[0] == 1 and env.conaffinity[0] == 1 and env.group[0] >= 3
    grains, top = BedSurface.from_model(m, bed.id), BedSurface.from_model(m, env.id)
    assert BedSurface.from_model(m).geom_id == env.id  # what the recorder and the suction use
    law = aero.AeroLaw.from_model(m)
    assert law.bed.geom_id == env.id
    xy = np.random.default_rng(2).uniform([-0.02, -0.02], [0.08, 0.02], size=(500, 2))
    assert np.all(bed_height_m(top, xy) >= bed_height_m(grains, xy) - 1e-9)  # an envelope
    n = p.contact_spheres
    r = p.resolved_contact_sphere_radius_m
    cx, cy = hbed.contact_cell_m(p)
    assert (cx, cy) == pytest.approx((p.platform_length_m / n, p.platform_width_m / n))
    pos = np.array([m.geom(hm.CONTACT_SPHERE.format(k)).pos for k in range(n * n)])
    assert np.allclose(m.geom_size[[m.geom(hm.CONTACT_SPHERE.format(k)).id
                                    for k in range(n * n)], 0], r)
    assert np.allclose(pos[:, 2], -0.5 * p.platform_thickness_m + r)
    # at the centres of n x n equal cells covering the base
    assert np.allclose(np.unique(pos[:, 0].round(12)),
                       -0.5 * p.platform_length_m + cx * (np.arange(n) + 0.5))
    assert np.allclose(np.unique(pos[:, 1].round(12)),
                       -0.5 * p.platform_width_m + cy * (np.arange(n) + 0.5))
    assert hm.total_mass_kg(m) == pytest.approx(p.mass_kg, rel=1e-12)  # spheres massless
    # "spheres" (kept for comparison): one hfield, inset one radius from the edges
    ms = hm.build_model(dataclasses.replace(p, base_contact="spheres"))
    assert ms.nhfield == 1 and ms.geom(BED_GEOM).contype[0] == 1
    assert ms.geom(hm.CONTACT_SPHERE.format(0)).pos[0] == pytest.approx(
        -0.5 * p.platform_length_m + r)
    # the same params (and bed_seed) rebuild the identical bed; another seed does not
    again = hm.build_model(p)
    assert np.array_equal(m.hfield_data, again.hfield_data)
    assert np.array_equal(m.geom_pos, again.geom_pos)
    other = hm.build_model(dataclasses.replace(p, bed_seed=4))
    assert not np.array_equal(m.hfield_data, other.hfield_data)
    # the plane model is untouched by the new options
    plane = hm.build_model(HopperParams())
    assert plane.nhfield == 0 and plane.geom_contype[plane.geom(hm.BASE).id] == 1


def _footprint_relief_m(p: HopperParams, bed: BedSurface, pos: np.ndarray, n: int = 161
                        ) -> float:
    """Range (max - min) of the bed's height under the level footprint of the base at pos."""
    u = np.linspace(-0.5 * p.platform_length_m, 0.5 * p.platform_length_m, n) + pos[0]
    v = np.linspace(-0.5 * p.platform_width_m, 0.5 * p.platform_width_m, n) + pos[1]
    h = bed_height_m(bed, np.stack(np.meshgrid(u, v, indexing="ij"), -1).reshape(-1, 2))
    return float(h.max() - h.min())


def _footprint_error_m(p: HopperParams, bed: BedSurface, pos: np.ndarray, quat: np.ndarray,
                       n: int = 161) -> float:
    """max over the base's underside of (bed height - underside height): > 0 where grains
    stand above the underside (the base sank below them), < 0 if it floats above all."""
    u = np.linspace(-0.5 * p.platform_length_m, 0.5 * p.platform_length_m, n)
    v = np.linspace(-0.5 * p.platform_width_m, 0.5 * p.platform_width_m, n)
    g = np.stack(np.meshgrid(u, v, indexing="ij"), -1).reshape(-1, 2)
    loc = np.column_stack([g, np.full(len(g), -0.5 * p.platform_thickness_m)])
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat, float))
    w = pos + loc @ rot.reshape(3, 3).T
    return float(np.max(bed_height_m(bed, w[:, :2]) - w[:, 2]))


# The criterion: the base sits within 0.1 grain diameters of the highest grain tops
# under it (neither more than that below them nor above them). base_contact="envelope" (the
# default on a heightfield) meets it on every substrate; the "spheres" grid, whose spheres
# reach into the hollows, did not on the polydisperse beds (docs/heightfield.md).
REST_TOLERANCE_D = 0.1


def rest_check(substrate: str, duration_s: float, *, base_contact: str | None = None,
               solref_timeconst_s: float | None = compliance.SOLID_TIMECONST_S
               ) -> dict[str, float]:
    """Rest the platform on a level bed for duration_s, vibrating gently (20 Hz, Gamma
    0.48 < 1: it never lifts off), and measure where it sits relative to the grains."""
    # The contact representation (no sinking, no fall-through, no 50-contact strip) is
    # tested with the solid-bed contact; the granular compliance of the default
    # (solref_timeconst_s=None: the bed's Lysmer compliance) lowers the resting base further
    # (docs/heightfield.md).
    p = HopperParams(substrate=substrate, frequency_hz=20.0, initial_gap_m=0.0,
                     solref_timeconst_s=solref_timeconst_s, base_contact=base_contact,
                     bed="heightfield", bed_length_m=0.1, bed_width_m=0.06, bed_behind_m=0.03)
    m = hm.build_model(p)
    tr = run(p, duration_s=duration_s, seed=0, model=m, sample_hz=100.0)
    bed = BedSurface.from_model(m, m.geom(BED_GEOM).id)  # the grains themselves
    d = max(paper.substrate(substrate).grain_diameter_m, 0.1e-3)
    late = slice(len(tr) // 2, None)  # after settling into its rest
    err = np.array([_footprint_error_m(p, bed, tr.pos_m[i], tr.quat[i])
                    for i in range(len(tr))[late]])
    tilt = np.degrees(2 * np.arccos(np.clip(np.abs(tr.quat[late, 0]), 0, 1)))
    z = tr.pos_m[late, 2]
    return {"err_max_d": err.max() / d, "err_min_d": err.min() / d, "tilt_max_deg": tilt.max(),
            "z_drift_d": (z[-1] - z[0]) / d, "in_contact": float(np.mean(tr.in_contact[late])),
            "d": d, "relief_d": _footprint_relief_m(p, bed, tr.pos_m[-1]) / d}


def _assert_rests(substrate: str, r: dict[str, float]) -> None:
    tol = REST_TOLERANCE_D
    assert r["err_max_d"] < tol  # no grain stands above the underside by more than tol d
    assert r["err_min_d"] > -tol  # and it does not float above the highest tops by more
    assert abs(r["z_drift_d"]) < 0.02  # no sinking (the second half of the rest)
    assert r["in_contact"] > 0.9  # resting (the soft contacts of a rocking rest chatter)
    # no spurious tipping: the base's ends differ in height by no more than the relief of the
    # bed under it (the grain tops it can rest on) allows, plus the resting tolerance
    assert np.radians(r["tilt_max_deg"]) * 0.04 < (r["relief_d"] + tol) * r["d"]


@pytest.mark.parametrize("substrate", ["poppy", "cornmeal", "millet", "salt"])
def test_platform_rests_on_the_grain_tops_short(substrate):
    _assert_rests(substrate, rest_check(substrate, 0.3))


@pytest.mark.slow
@pytest.mark.parametrize("substrate", list(paper.SUBSTRATES))
def test_platform_rests_on_the_grain_tops_10s(substrate):
    _assert_rests(substrate, rest_check(substrate, 10.0))


def test_simulate_on_a_heightfield_is_deterministic_and_replayable(tmp_path):
    from hopper_mj.engine.runner import simulate
    from hopper_mj.engine.trajectory import Trajectory

    kw = dict(substrate="poppy", voltage_v=5.5, duration_s=0.02, seed=2, bed_seed=3, **SHORT)
    a = simulate(**kw)
    b = simulate(**kw)
    assert np.array_equal(a.qpos, b.qpos)
    assert a.params.bed == "heightfield" and a.params.bed_seed == 3
    assert np.isfinite(a.gap_m).all()
    loaded = Trajectory.load(a.save(tmp_path / "run.npz"))
    rebuilt = hm.build_model(loaded.params)  # params + seed rebuild the identical model
    assert np.array_equal(rebuilt.hfield_data, hm.build_model(a.params).hfield_data)
    again = run(loaded.params, duration_s=0.02, seed=loaded.seed, model=rebuilt)
    assert np.array_equal(again.qpos, a.qpos)


def test_envelope_follows_the_large_scale_shape():
    """The envelope is taken of the grains alone and the shape added after it: on a
    grainless sloped, rippled bed (glass) the surface the base touches is the bed itself
    (an envelope of the whole surface would lift a base lying along an 8 deg slope by
    tan 8 deg x half a cell, 0.5 mm), and on grains it rises above the bed by at most the
    grains' own relief."""
    shape = dict(bed_slope_deg=8.0, ripple_amplitude_m=0.3e-3, ripple_wavelength_m=0.02, **SHORT)
    glass = HopperParams(substrate="glass", **shape)
    layers = hbed.bed_layers(glass)
    assert np.array_equal(hbed.contact_elevation(glass, layers), layers.elevation)
    poppy = HopperParams(substrate="poppy", **shape)
    layers = hbed.bed_layers(poppy)
    lift = hbed.contact_elevation(poppy, layers) - layers.elevation
    assert lift.min() >= 0 and lift.max() <= np.ptp(layers.grains) + 1e-12


def test_running_off_the_heightfield_stops_with_a_clear_error():
    """Past the bed's end the platform would fall off its edge: a wrong number, refused."""
    from hopper_mj.errors import LeftTheBed

    with pytest.raises(LeftTheBed, match=r"left its heightfield bed at t = .*lengthen "
                       r"bed_length_m \(now 0.1\)"):
        run(HopperParams(substrate="poppy", bed="heightfield", bed_length_m=0.1,
                         bed_width_m=0.06, bed_behind_m=0.03), duration_s=0.4, seed=0)
