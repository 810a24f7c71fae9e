"""benchmarks/flexible_platform_trial.py: the foam's overhangs as hinged wings, the cantilever's
frequency, and the model's law shared over the pieces."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from hopper_mj.physics import aero
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import LOCAL_LAW_MODEL, HopperParams


@pytest.fixture(scope="module")
def trial(load_benchmark):
    return load_benchmark("flexible_platform_trial")


def _params(offset_m: float = 0.0) -> HopperParams:
    return HopperParams(substrate="poppy", voltage_v=5.5, motor_offset_m=(offset_m, 0.0),
                        **LOCAL_LAW_MODEL, winkler_points=8)


def test_a_rigid_wing_on_its_hinge_spring_has_the_cantilevers_first_frequency(trial):
    """(1 / 2 pi) sqrt(3 k / (m' l^3)) = (1.875^2 / 2 pi) sqrt(E I / (m' l^4)), ~ 1 / l^2."""
    p, e = _params(), 2e6
    per_length = p.foam_density_kg_m3 * p.platform_width_m * p.platform_thickness_m
    for length in (0.01, 0.015, 0.025):
        k = trial.hinge_stiffness_n_m_rad(e, p, length)
        bar = math.sqrt(3 * k / (per_length * length**3)) / (2 * math.pi)
        assert bar == pytest.approx(trial.cantilever_frequency_hz(e, p, length), rel=1e-12)
    assert trial.cantilever_frequency_hz(e, p, 0.01) == pytest.approx(
        4 * trial.cantilever_frequency_hz(e, p, 0.02), rel=1e-12)


def _touching_state(m: mujoco.MjModel, d: mujoco.MjData) -> None:
    d.qpos[2] -= 0.6e-3  # into the bed
    d.qvel[:6] = [0.1, 0.02, -0.2, 0.5, 3.0, 0.2]
    mujoco.mj_forward(m, d)


@pytest.mark.parametrize("offset_m", [0.0, 10e-3])
def test_the_pieces_native_shares_are_the_python_law_on_each_piece(trial, offset_m):
    pieces = trial.Pieces(_params(offset_m), 1e6, 0.1)
    m, d = pieces.model, pieces.data
    _touching_state(m, d)
    for j in range(m.njnt):
        if m.joint(j).name in trial.WINGS:  # bent and bending
            d.qpos[m.jnt_qposadr[j]], d.qvel[m.jnt_dofadr[j]] = 0.01, -2.0
    mujoco.mj_forward(m, d)
    for law, numeric in zip(pieces.laws, pieces.numerics, strict=True):
        m.numeric_data[pieces._slot] = numeric
        status, f, t = trial.native.wrench(m, d)
        fp, tp = law.wrench(m, d)
        assert status == 1 and np.abs(fp).max() > 0.1  # bearing: the bed's force is in it
        np.testing.assert_allclose(f, fp, rtol=0, atol=1e-12 * np.abs(fp).max())
        np.testing.assert_allclose(t, tp, rtol=0, atol=1e-12 * np.abs(tp).max())


def test_welded_pieces_carry_the_whole_platforms_mass_and_law(trial):
    """Split and welded, the platform has the model's mass and the pieces' wrenches sum, about
    the platform's origin, to the unsplit model's."""
    p = _params(10e-3)
    pieces = trial.Pieces(p, None, 0.1)
    m, d = pieces.model, pieces.data
    whole = hm.build_model(p)
    dw = mujoco.MjData(whole)
    mujoco.mj_resetDataKeyframe(whole, dw, whole.key(hm.KEYFRAME).id)
    assert m.body_subtreemass[1] == pytest.approx(whole.body_subtreemass[1], rel=1e-12)
    _touching_state(m, d)
    dw.qpos[:7], dw.qvel[:6] = d.qpos[:7], d.qvel[:6]
    mujoco.mj_forward(whole, dw)
    f_sum, t_sum = np.zeros(3), np.zeros(3)
    origin = d.xpos[m.body(hm.PLATFORM).id]
    for law, numeric in zip(pieces.laws, pieces.numerics, strict=True):
        m.numeric_data[pieces._slot] = numeric
        _, f, t = trial.native.wrench(m, d)
        f_sum += f
        t_sum += t + np.cross(d.xpos[law.body_id] - origin, f)
    fw, tw = aero.AeroLaw.from_model(whole).wrench(whole, dw)
    np.testing.assert_allclose(f_sum, fw, rtol=0, atol=1e-12 * np.abs(fw).max())
    np.testing.assert_allclose(t_sum, tw, rtol=0, atol=1e-10 * np.abs(tw).max())


def test_a_seeded_start_is_the_models(trial):
    """With a seed, the pieces start where the model's seeded start puts the platform and rotor
    (the wings straight and at rest); without, at the keyframe."""
    from hopper_mj.engine.stepper import start_data

    p = _params()
    whole = hm.build_model(p)
    for seed in (None, 1):
        pieces = trial.Pieces(p, 1e6, 0.1, seed=seed)
        d0, _ = start_data(whole, p, seed)
        for j in range(whole.njnt):
            name = whole.joint(j).name
            jp = pieces.model.joint(name)
            q0, qp = whole.jnt_qposadr[j], pieces.model.jnt_qposadr[jp.id]
            width = (7 if whole.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE else 1)
            np.testing.assert_array_equal(pieces.data.qpos[qp:qp + width], d0.qpos[q0:q0 + width])
    seeded, keyframe = trial.Pieces(p, None, 0.1, seed=1), trial.Pieces(p, None, 0.1)
    assert seeded.data.qpos[2] != keyframe.data.qpos[2]


@pytest.mark.parametrize("offset_m", [0.0, 10e-3])
def test_welded_pieces_scale_the_tilt_as_the_model_does(trial, load_benchmark, offset_m):
    """Welded, the pieces' scaled rotation part is the tilt trial's on the whole model: the
    same generalized force on the free joint."""
    tilt = load_benchmark("tilt_film_trial")
    p = _params(offset_m)
    pieces = trial.Pieces(p, None, 0.1, tilt_share=0.4)
    m, d = pieces.model, pieces.data
    _touching_state(m, d)
    pieces.scale_rotation_part(m, d)
    whole = hm.build_model(p)
    dw = mujoco.MjData(whole)
    dw.qpos[:7], dw.qvel[:6] = d.qpos[:7], d.qvel[:6]
    mujoco.mj_forward(whole, dw)
    tilt.scale_rotation_part(aero.AeroLaw.from_model(whole), whole, dw, 0.4)
    expected = dw.qfrc_applied[:6]
    assert np.abs(expected).max() > 1e-4  # the rotation's suction is there
    np.testing.assert_allclose(d.qfrc_applied[:6], expected, rtol=0,
                               atol=1e-10 * np.abs(expected).max())


def test_the_tilt_share_and_alpha_z_factor_are_checked(trial):
    with pytest.raises(ValueError, match="tilt_share"):
        trial.Pieces(_params(), None, 0.1, tilt_share=0.0)
    with pytest.raises(ValueError, match="alpha_z_factor"):
        trial.run_case(0.0, None, duration_s=0.2, alpha_z_factor=1.5)


def test_the_bendings_pitch_dashpot_has_its_limits(trial):
    """Far above the motor's frequency D -> eta drive^2 / (omega k), ~ 1 / E; at resonance
    (k = I_w omega^2) D = drive^2 / (c omega^2)."""
    p, length, x_h, eta = _params(), 0.015, 0.005, 0.1
    omega = p.omega_rad_s
    mass = p.foam_density_kg_m3 * p.platform_width_m * p.platform_thickness_m * length
    inertia = mass * length**2 / 3.0
    drive = (inertia + 0.5 * mass * length * x_h) * omega**2
    stiff = 1e12
    k = trial.hinge_stiffness_n_m_rad(stiff, p, length)
    assert trial.bending_pitch_dashpot_n_m_s(stiff, p, length, x_h, eta) == pytest.approx(
        eta * drive**2 / (omega * k), rel=1e-6)
    resonant = stiff * inertia * omega**2 / k  # E where k = I_w omega^2
    c = eta * inertia * omega**2 / omega
    assert trial.bending_pitch_dashpot_n_m_s(resonant, p, length, x_h, eta) == pytest.approx(
        drive**2 / (c * omega**2), rel=1e-9)
