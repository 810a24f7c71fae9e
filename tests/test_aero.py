"""The suction/drag law against hand-computed forces and torques (Eqs. az, ax, z3)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from hopper_mj.physics import aero, callback
from hopper_mj.physics import surface as hsurf
from hopper_mj.physics.model import PLATFORM, build_model
from hopper_mj.physics.params import HopperParams

P = HopperParams(alpha_z=2.0, alpha_x=0.5, h_m=0.4, cutoff="exp", aero_patches=4)


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return build_model(P)


def _data(model, *, z_gap, vel=(0, 0, 0), ang=(0, 0, 0), quat=(1, 0, 0, 0)):
    d = mujoco.MjData(model)
    d.qpos[:3] = [0.0, 0.0, 0.5 * P.platform_thickness_m + z_gap]
    d.qpos[3:7] = quat
    d.qvel[:3] = vel
    # free-joint angular velocity is in the body frame
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat, float))
    d.qvel[3:6] = rot.reshape(3, 3).T @ np.asarray(ang, float)
    mujoco.mj_forward(model, d)
    return d


def _expected_cutoff(gap_m):
    return math.exp(-(gap_m / P.amplitude_m) / P.h_m)


def test_numeric_layout_roundtrip(model):
    law = aero.AeroLaw.from_model(model)
    assert law is not None
    assert law.body_id == model.body(PLATFORM).id
    assert law.bed.kind == "plane" and law.bed.geom_id == model.geom("bed").id
    assert law.mass_kg == pytest.approx(P.mass_kg, rel=1e-15)
    assert law.omega_rad_s == pytest.approx(P.omega_rad_s, rel=1e-15)
    assert (law.alpha_z, law.alpha_x, law.h) == (2.0, 0.5, 0.4)
    assert law.patch_weight.sum() == pytest.approx(1.0)
    assert len(law.patch_weight) == 16
    # patches tile the underside: mean at the centre, on the bottom face
    assert np.allclose(law.patch_pos_m[:, :2].mean(axis=0), 0.0)
    assert np.allclose(law.patch_pos_m[:, 2], -0.5 * P.platform_thickness_m)


def test_level_descending_platform_matches_reduced_force(model):
    gap, vz, vx = 0.2 * P.amplitude_m, -0.3, 0.2
    d = _data(model, z_gap=gap, vel=(vx, 0.0, vz))
    force, torque = aero.law_of(model).wrench(model, d)
    c = _expected_cutoff(gap)
    k = P.mass_kg * P.omega_rad_s * c
    assert force == pytest.approx([-0.5 * k * vx, 0.0, -2.0 * k * vz], rel=1e-12)
    # level and uniform: horizontal drag acts on the underside, below the origin
    assert torque[0] == pytest.approx(0.0, abs=1e-15)
    assert torque[2] == pytest.approx(0.0, abs=1e-15)
    assert torque[1] == pytest.approx(-0.5 * P.platform_thickness_m * force[0], rel=1e-12)


def test_tilted_platform_feels_a_restoring_torque(model):
    # pitched by theta about y: the +x edge is lower, so its patches are closer and suck harder
    theta = 0.01
    quat = (math.cos(theta / 2), 0.0, math.sin(theta / 2), 0.0)
    gap0, vz = 0.3 * P.amplitude_m, 0.4
    d = _data(model, z_gap=gap0, vel=(0, 0, vz), quat=quat)
    force, torque = aero.law_of(model).wrench(model, d)
    law = aero.law_of(model)
    rot = d.xmat[1].reshape(3, 3)
    exp_f = np.zeros(3)
    exp_t = np.zeros(3)
    for p_k, w_k in zip(law.patch_pos_m, law.patch_weight, strict=True):
        r = rot @ p_k
        gap = max(d.xpos[1][2] + r[2], 0.0)  # clipped at the bed
        f = np.array([0.0, 0.0, -2.0 * P.mass_kg * P.omega_rad_s * w_k * vz
                      * _expected_cutoff(gap)])
        exp_f += f
        exp_t += np.cross(r, f)
    assert force == pytest.approx(exp_f, rel=1e-12)
    assert torque == pytest.approx(exp_t, rel=1e-12, abs=1e-18)
    # rising with the +x side low: the +x side is pulled down harder -> torque about +y > 0
    assert torque[1] > 0
    assert abs(force[2]) > 2.0 * P.mass_kg * P.omega_rad_s * vz * _expected_cutoff(gap0)


def test_rotating_platform_patch_velocities(model):
    # pure pitch rate at a level platform: patch k moves at w x r_k, torque damps the rate
    wy = 50.0
    d = _data(model, z_gap=0.0, ang=(0.0, wy, 0.0))
    force, torque = aero.law_of(model).wrench(model, d)
    law = aero.law_of(model)
    k = P.mass_kg * P.omega_rad_s
    # v_k = w x r_k = (wy r_z, 0, -wy r_x); F_k = -w_k k (ax v_x, 0, az v_z)
    rx, rz = law.patch_pos_m[:, 0], law.patch_pos_m[:, 2]
    fx = -0.5 * k * law.patch_weight * wy * rz
    fz = -2.0 * k * law.patch_weight * (-wy * rx)
    ty = np.sum(rz * fx - rx * fz)
    assert force == pytest.approx([fx.sum(), 0.0, fz.sum()], abs=1e-15)
    assert torque[1] == pytest.approx(ty, rel=1e-12)
    assert torque[1] < 0  # opposes the rotation


def test_cubic_cutoff_and_far_away_platform():
    p = HopperParams(alpha_z=2.0, alpha_x=0.0, cutoff="cubic", h_m=0.5, suction_model="local")
    m = build_model(p)
    gap, vz = 0.5 * p.amplitude_m, -0.2
    d = _data(m, z_gap=gap, vel=(0, 0, vz))
    f, _ = aero.law_of(m).wrench(m, d)
    assert f[2] == pytest.approx(-2.0 * p.mass_kg * p.omega_rad_s * vz * 0.5, rel=1e-12)
    d_far = _data(m, z_gap=1.0, vel=(0, 0, vz))  # 3000 A up: cubic cutoff ~ 5e-12
    f_far, _ = aero.law_of(m).wrench(m, d_far)
    assert abs(f_far[2]) < 1e-10 * abs(f[2]) * 1e2


@pytest.mark.parametrize("native", [False, True])
def test_callback_writes_qfrc_passive_and_restores_previous(model, native):
    d = _data(model, z_gap=0.0, vel=(0.0, 0.0, -0.5))
    sentinel_calls = []

    def sentinel(m, dd):
        sentinel_calls.append(1)

    mujoco.set_mjcb_passive(sentinel)
    try:
        with callback.installed(model, native=native):
            assert callback.active_kind() == ("native" if native else "python")
            mujoco.mj_forward(model, d)
            with_cb = d.qfrc_passive.copy()
        assert mujoco.get_mjcb_passive() is sentinel
    finally:
        mujoco.set_mjcb_passive(None)
    # vertical suction of a level platform: +z generalized force on the free joint
    k = 2.0 * P.mass_kg * P.omega_rad_s
    assert with_cb[2] == pytest.approx(k * 0.5, rel=1e-12)
    assert not sentinel_calls  # the sentinel was replaced, not chained


def test_two_models_each_get_their_own_law():
    m1 = build_model(HopperParams(alpha_z=1.0, alpha_x=0.0))
    m2 = build_model(HopperParams(alpha_z=3.0, alpha_x=0.0))
    out = []
    with callback.installed(m1, m2):
        for m in (m1, m2):
            d = _data(m, z_gap=0.0, vel=(0.0, 0.0, -1.0))
            mujoco.mj_forward(m, d)
            out.append(d.qfrc_passive[2])
    assert out[1] == pytest.approx(3.0 * out[0], rel=1e-12)


def test_model_without_field_is_untouched():
    xml = "<mujoco><worldbody><body><freejoint/><geom size='.1'/></body></worldbody></mujoco>"
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    d.qvel[2] = -1.0
    with callback.installed(m):
        mujoco.mj_forward(m, d)
    assert np.all(d.qfrc_passive == 0.0)


def test_wrong_layout_version_is_refused():
    spec = mujoco.MjSpec()
    spec.worldbody.add_body().add_freejoint()
    spec.body("world").bodies[0].add_geom(size=[0.1, 0, 0])
    spec.add_numeric(name=aero.NUMERIC_NAME, size=aero.HEADER_SIZE,
                     data=[99.0] + [0.0] * (aero.HEADER_SIZE - 1))
    m = spec.compile()
    with pytest.raises(ValueError, match="layout version"):
        aero.AeroLaw.from_model(m)


SLOPE_DEG = 20.0


@pytest.fixture(scope="module")
def sloped_law() -> aero.AeroLaw:
    """The law on a grainless (glass) heightfield sloping uphill towards +x."""
    m = build_model(HopperParams(substrate="glass", bed="heightfield", bed_slope_deg=SLOPE_DEG,
                                 bed_length_m=0.3, alpha_z=2.0, alpha_x=0.5, h_m=0.4,
                                 cutoff="exp"))
    law = aero.law_of(m)
    assert law is not None and law.bed.shape is not None
    return law


def _on_slope(law: aero.AeroLaw, gap_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A platform frame parallel to the slope with its underside ``gap_m`` from the bed
    along the normal: (xpos, xmat, normal)."""
    th = math.radians(SLOPE_DEG)
    n = np.array([-math.sin(th), 0.0, math.cos(th)])
    xmat = np.array([[math.cos(th), 0.0, -math.sin(th)], [0.0, 1.0, 0.0],
                     [math.sin(th), 0.0, math.cos(th)]])  # rotation about y by -th: nose up
    foot = np.array([0.01, 0.0, 0.0])
    foot[2] = float(hsurf.bed_height_m(law.bed, foot[:2]))
    xpos = foot + (gap_m + 0.5 * P.platform_thickness_m) * n
    return xpos, xmat, n


def test_on_a_slope_the_gap_is_measured_along_the_normal(sloped_law):
    gap = 0.3 * P.amplitude_m
    xpos, xmat, n = _on_slope(sloped_law, gap)
    points = (xmat @ sloped_law.patch_pos_m.T).T + xpos
    assert np.allclose(hsurf.height_above_bed_m(sloped_law.bed, points), gap, rtol=0,
                       atol=1e-3 * gap)  # float32 hfield data
    assert np.allclose(hsurf.bed_normal(sloped_law.bed, points[:, :2]), n, atol=1e-6)


@pytest.mark.parametrize("direction, alpha", [("tangent", "alpha_x"), ("normal", "alpha_z")])
def test_on_a_slope_motion_along_the_grade_feels_drag_and_along_the_normal_suction(
        sloped_law, direction, alpha):
    """Sliding along the grade: only the alpha_x drag, opposite the motion; moving along the
    bed's normal: only the alpha_z suction (Eqs. ax, az in the bed's frame)."""
    gap = 0.3 * P.amplitude_m
    xpos, xmat, n = _on_slope(sloped_law, gap)
    t = np.cross([0.0, 1.0, 0.0], n)  # up the grade
    u = 0.2 * (t if direction == "tangent" else n)
    _, f = sloped_law.patch_forces(xpos, xmat, u, np.zeros(3))
    k = P.mass_kg * P.omega_rad_s * _expected_cutoff(gap)
    want = -k * getattr(sloped_law, alpha) * u
    assert np.allclose(f.sum(axis=1), want, rtol=2e-3, atol=0)
    other = n if direction == "tangent" else t
    assert abs(f.sum(axis=1) @ other) < 1e-5 * np.linalg.norm(want)


def test_quaternion_axes_are_mujocos():
    """quat_z_axis is quat_to_mat's third column to the bit, quat_z_row its third row, and
    both are MuJoCo's rotation (mju_quat2Mat) to rounding, for random unit quaternions."""
    rng = np.random.default_rng(5)
    q = rng.normal(size=(200, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    mat = aero.quat_to_mat(q)
    assert np.array_equal(aero.quat_z_axis(q), mat[..., 2])
    assert np.array_equal(aero.quat_z_row(q), mat[..., 2, :])
    for qi, mi in zip(q, mat, strict=True):
        want = np.empty(9)
        mujoco.mju_quat2Mat(want, qi)
        np.testing.assert_allclose(mi, want.reshape(3, 3), rtol=0, atol=1e-15)
