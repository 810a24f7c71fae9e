"""Heightfield beds in MuJoCo: the height function against MuJoCo's own ray casts and
contacts, the native suction law against the Python one, the model, and the resting test."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from hopper_mj import aero, native
from hopper_mj import model as hm
from hopper_mj.bed import BED_GEOM, BedSurface, bed_height_m
from hopper_mj.params import HopperParams
from hopper_mj.simulate import run
from reduced import paper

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


def test_height_function_matches_mujoco_ray_casts(sloped_model):
    m = sloped_model
    d = _away(m)
    bed = BedSurface.from_model(m)
    assert bed.kind == "heightfield"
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
        dist = mujoco.mj_ray(m, d, np.array([x, y, top]), np.array([0.0, 0.0, -1.0]), None, 1,
                             -1, geomid)
        assert geomid[0] == m.geom(BED_GEOM).id
        got[k] = top - dist
    assert np.abs(got - want).max() < 1e-12


def test_height_function_matches_mujoco_contacts(sloped_model):
    """Contact spheres pressed into the bed at random places: each contact's point on the
    bed side lies on the surface of :func:`bed_height_m`."""
    m = sloped_model
    bed = BedSurface.from_model(m)
    bed_id = m.geom(BED_GEOM).id
    d = mujoco.MjData(m)
    rng = np.random.default_rng(11)
    checked = walls = 0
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
                # side wall (~14 % here; docs/heightfield.md): those are not on the surface
                walls += 1
                continue
            surface = con.pos - 0.5 * con.dist * normal  # the bed's side of the contact
            worst = max(worst, abs(surface[2] - bed_height_m(bed, surface[:2])))
            checked += 1
    assert checked > 200
    assert walls < 0.25 * (walls + checked)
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
    """A level platform over the bed: each patch's gap is its height above the bed directly
    below it, so riding on tall grains gives less suction than the same height on a plane."""
    p = HopperParams(substrate="millet", alpha_z=2.0, **SHORT)
    m = hm.build_model(p)
    law = aero.law_of(m)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    b = m.body(hm.PLATFORM).id
    r, f = law.patch_forces(d.xpos[b], d.xmat[b].reshape(3, 3), np.array([0, 0, -0.1]),
                            np.zeros(3))
    pts = (r + d.xpos[b][:, None]).T
    gap = pts[:, 2] - bed_height_m(law.bed, pts[:, :2])
    expect = -law.mass_kg * law.omega_rad_s * law.patch_weight * law.alpha_z * (-0.1) \
        * np.exp(-np.maximum(gap, 0) / law.amplitude_m / law.h)
    assert np.allclose(f[2], expect, rtol=1e-12, atol=0)
    assert np.ptp(gap) > 0.3 * paper.substrate("millet").grain_diameter_m  # grains seen
    assert len(gap) == p.aero_patches_heightfield**2


def test_heightfield_model_structure_and_rebuild():
    p = HopperParams(substrate="cornmeal", **SHORT)
    m = hm.build_model(p)
    assert m.nhfield == 1 and m.geom(BED_GEOM).type == mujoco.mjtGeom.mjGEOM_HFIELD
    base = m.geom(hm.BASE).id
    assert m.geom_contype[base] == 0 and m.geom_conaffinity[base] == 0
    n = p.contact_spheres**2
    r = p.resolved_contact_sphere_radius_m
    for k in range(n):
        g = m.geom(hm.CONTACT_SPHERE.format(k))
        assert g.size[0] == r and g.pos[2] == pytest.approx(-0.5 * p.platform_thickness_m + r)
    assert hm.total_mass_kg(m) == pytest.approx(p.mass_kg, rel=1e-12)  # spheres massless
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
# under it. Monodisperse beds meet it; the polydisperse ones do not yet: their tallest grains
# can stand between the 6 x 6 contact spheres (known failures, kept strict so that a fix
# shows up; the numbers are in docs/heightfield.md).
REST_TOLERANCE_D = 0.1
KNOWN_REST_FAILURES = {
    "millet": "1.7-2.2 mm grains: the tallest stands 0.20-0.24 d above the underside",
    "salt": "0.25-0.5 mm grains: the tallest stands 0.64 d above it and the base sinks 0.06 d",
}


def _substrates(names):
    return [pytest.param(n, marks=pytest.mark.xfail(strict=True, reason=KNOWN_REST_FAILURES[n]))
            if n in KNOWN_REST_FAILURES else n for n in names]


def rest_check(substrate: str, duration_s: float) -> dict[str, float]:
    """Rest the platform on a level bed for duration_s, vibrating gently (20 Hz, Gamma
    0.48 < 1: it never lifts off), and measure where it sits."""
    # The contact representation (spheres on the hfield: no sinking, no fall-through, no
    # 50-contact strip) is tested with the solid-bed contact; the granular compliance of
    # the default (5e-4 s) lowers the resting base by a further ~0.02 d on poppy seeds by
    # design (docs/heightfield.md).
    p = HopperParams(substrate=substrate, frequency_hz=20.0, initial_gap_m=0.0,
                     solref_timeconst_s=paper.SOLID_CONTACT_TIMECONST_S,
                     bed="heightfield", bed_length_m=0.1, bed_width_m=0.06, bed_behind_m=0.03)
    m = hm.build_model(p)
    tr = run(p, duration_s=duration_s, seed=0, model=m, sample_hz=100.0)
    bed = BedSurface.from_model(m)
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
    assert r["err_min_d"] > -0.05  # and it does not float: it touches the highest tops
    assert abs(r["z_drift_d"]) < 0.02  # no sinking (the second half of the rest)
    assert r["in_contact"] > 0.9  # resting (the soft contacts of a rocking rest chatter)
    # no spurious tipping: at most the tilt the highest grains' heights allow
    # no spurious tipping: the base's ends differ in height by no more than the relief of the
    # bed under it (the grain tops it can rest on) allows, plus the resting tolerance
    assert np.radians(r["tilt_max_deg"]) * 0.04 < (r["relief_d"] + tol) * r["d"]


@pytest.mark.parametrize("substrate", _substrates(["poppy", "cornmeal", "millet"]))
def test_platform_rests_on_the_grain_tops_short(substrate):
    _assert_rests(substrate, rest_check(substrate, 0.3))


@pytest.mark.slow
@pytest.mark.parametrize("substrate", _substrates(list(paper.SUBSTRATES)))
def test_platform_rests_on_the_grain_tops_10s(substrate):
    _assert_rests(substrate, rest_check(substrate, 10.0))


def test_simulate_on_a_heightfield_is_deterministic_and_replayable(tmp_path):
    from hopper_mj.simulate import simulate
    from hopper_mj.trajectory import Trajectory

    kw = dict(substrate="poppy", voltage_v=5.5, duration_s=0.02, seed=2, bed_seed=3, **SHORT)
    a = simulate(**kw)
    b = simulate(**kw)
    assert np.array_equal(a.qpos, b.qpos)
    assert a.params.bed == "heightfield" and a.params.bed_seed == 3
    assert np.isfinite(a.gap_m).all()
    loaded = Trajectory.load(a.save(tmp_path / "run.npz"))
    rebuilt = loaded.model()  # params + seed rebuild the identical model
    assert np.array_equal(rebuilt.hfield_data, hm.build_model(a.params).hfield_data)
    again = run(loaded.params, duration_s=0.02, seed=loaded.seed, model=rebuilt)
    assert np.array_equal(again.qpos, a.qpos)
