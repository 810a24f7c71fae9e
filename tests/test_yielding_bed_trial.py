"""benchmarks/yielding_bed_trial.py: Terzaghi's bearing capacity, Lysmer's spring and dashpot
as a force law over the base, and the bed's yield under an overload."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import hopper_mj
from hopper_mj.physics import aero, compliance
from hopper_mj.physics.params import LOCAL_LAW_MODEL, HopperParams


@pytest.fixture(scope="module")
def trial(load_benchmark):
    return load_benchmark("yielding_bed_trial")


def stopped(trial, v_s=compliance.SHEAR_WAVE_SPEED_M_S, **law):
    """The default hopper on the law, its base just touching the bed, rotor stopped, no
    suction callback (the model's plugin suction is velocity-only), at the trial's timestep;
    the caller installs the law as mjcb_control."""
    hop, bed = trial.yielding_hopper("poppy", 5.5, v_s, None, **law)
    m, d = hop.model, hop.data
    m.opt.timestep = trial.timestep_for(v_s)
    d.ctrl[:] = 0.0
    d.qvel[:] = 0.0
    d.act[:] = d.qpos[m.jnt_qposadr[m.joint("rotor_hinge").id]]  # the servo at rest
    mujoco.mj_kinematics(m, d)
    d.qpos[2] -= d.geom_xpos[bed.geom][2] - m.geom_size[bed.geom][2] - bed.bed_z
    return hop, bed


def settle(hop, bed, seconds, load_n=0.0, ramp_s=0.1):
    """``seconds`` on the law, a downward load at the centre of mass ramped from 0 to
    ``load_n`` over ``ramp_s``."""
    m, d = hop.model, hop.data
    n = int(round(seconds / m.opt.timestep))
    n_ramp = ramp_s / m.opt.timestep
    mujoco.set_mjcb_control(bed)
    try:
        for i in range(n):
            d.xfrc_applied[1, 2] = -load_n * min(1.0, i / n_ramp)
            mujoco.mj_step(m, d)
            mujoco.mj_forward(m, d)
            bed.give_way(m.opt.timestep)
    finally:
        mujoco.set_mjcb_control(None)


@pytest.mark.parametrize("phi, n_q, n_gamma", [(30.0, 18.40, 22.40), (34.0, 29.44, 41.06)])
def test_bearing_factors_are_vesics(trial, phi, n_q, n_gamma):
    """Vesic's table (J. Soil Mech. Found. Div. 99, 45 (1973), Table 1) to its 4 digits."""
    assert trial.bearing_factors(phi) == pytest.approx((n_q, n_gamma), abs=6e-3)


def test_effective_width_is_area_over_longest_side(trial):
    dx = 0.005
    mask = np.zeros((8, 8), dtype=bool)
    assert trial.effective_width(mask, (dx, dx)) == 0.0
    mask[0, 0] = True
    assert trial.effective_width(mask, (dx, dx)) == pytest.approx(dx)
    mask[0, :] = True  # a row along an edge
    assert trial.effective_width(mask, (dx, dx)) == pytest.approx(dx)
    mask[1, :] = True
    assert trial.effective_width(mask, (dx, dx)) == pytest.approx(2 * dx)
    assert trial.effective_width(np.ones((8, 8), bool), (dx, dx)) == pytest.approx(8 * dx)


def test_lowest_corner_shortcut_is_the_lowest_point(trial):
    """The in-flight test's corner formula is the lowest of the n x n points."""
    hop, bed = stopped(trial)
    m, d = hop.model, hop.data
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.normal(size=4)
        d.qpos[3:7] = q / np.linalg.norm(q)
        mujoco.mj_kinematics(m, d)
        xmat, centre = d.geom_xmat[bed.geom], d.geom_xpos[bed.geom]
        pts = centre + bed.local @ xmat.reshape(3, 3).T
        assert bed.lowest_z_m(xmat, centre) == pytest.approx(pts[:, 2].min(), abs=1e-15)


def test_law_is_lysmers_spring_and_dashpot_at_rest(trial):
    """At rest the base carries its weight on Lysmer's spring alone: total force M g and
    sinkage M g / k (no impedance); about that state the law's heave force changes by -k per
    metre and -c per metre per second (Lysmer's analog, compliance.lysmer_contact)."""
    hop, bed = stopped(trial, v_s=4.0)
    m, d, p = hop.model, hop.data, hop.params
    settle(hop, bed, 0.15)  # the slowest root: 220 1/s
    weight = p.mass_kg * abs(m.opt.gravity[2])
    lys = compliance.lysmer_contact(length_m=p.platform_length_m, width_m=p.platform_width_m,
                                    mass_kg=p.mass_kg, shear_wave_speed_m_s=4.0)
    assert bed.last is not None and (bed.last.normal_n > 0).all()
    assert bed.last.normal_n.sum() == pytest.approx(weight, rel=1e-5)
    assert bed.last.penetration_m.mean() == pytest.approx(weight / lys.stiffness_n_m, rel=1e-5)
    assert bed.depth.max() == 0.0
    mujoco.set_mjcb_control(bed)
    try:
        q0, v0 = d.qpos.copy(), d.qvel.copy()

        def heave_force(dz, dvz):
            d.qpos[:], d.qvel[:] = q0, v0
            d.qpos[2] += dz
            d.qvel[2] += dvz
            mujoco.mj_forward(m, d)
            return d.qfrc_applied[2]

        k = -(heave_force(1e-8, 0) - heave_force(-1e-8, 0)) / 2e-8
        c = -(heave_force(0, 1e-5) - heave_force(0, -1e-5)) / 2e-5
    finally:
        mujoco.set_mjcb_control(None)
    assert k == pytest.approx(lys.stiffness_n_m, rel=1e-6)
    assert c == pytest.approx(lys.damping_n_s_m, rel=1e-6)


@pytest.mark.slow  # ~11 s of a Python mjcb_control
def test_overload_sinks_to_terzaghis_depth(trial):
    """A load F above the flat base's capacity gamma L N_gamma / 2 L W pushes it in until the
    depth term carries the rest: D = (F - gamma L N_gamma L W / 2) / (gamma N_q L W). The
    dashpot makes the cap bind before the spring does, so D creeps up to that depth from
    below (~50 1/s at V_s 4 m/s), never past it. Friction stays within mu N."""
    # the depth does not depend on V_s (4: 4e-5 s steps) or on friction: v_eps 1 m/s keeps
    # RK4 stable under the 9 N load (mu N / (M v_eps) times dt below 2.8)
    hop, bed = stopped(trial, v_s=4.0, friction_speed_m_s=1.0)
    m, d, p = hop.model, hop.data, hop.params
    area = p.platform_length_m * p.platform_width_m
    n_q, n_gamma = trial.bearing_factors(trial.FRICTION_ANGLE_DEG)
    gamma = bed.unit_weight
    surface_capacity = 0.5 * gamma * p.platform_length_m * n_gamma * area
    assert 6.0 < surface_capacity < 9.0  # ~7.7 N: five times the motor's 1.35 N peak
    load = 9.0
    settle(hop, bed, 0.3, load_n=load)  # 0.2 s after the ramp: ~10 creep time constants
    total = load + p.mass_kg * abs(m.opt.gravity[2])
    depth = (total - surface_capacity) / (gamma * n_q * area)
    under = bed.depth[bed.last.cell]
    assert np.ptp(under) < 1e-9  # the level base dents the bed evenly
    assert depth * (1 - 1e-3) <= under[0] <= depth * (1 + 1e-9)
    assert bed.last.normal_n.sum() == pytest.approx(total, rel=1e-3)
    assert (bed.last.normal_n <= bed.last.cap_n).all()
    d.qvel[0] = 0.05  # sliding: the friction of every point within mu N
    mujoco.set_mjcb_control(bed)
    try:
        mujoco.mj_forward(m, d)
    finally:
        mujoco.set_mjcb_control(None)
    fz = bed.last.normal_n
    tangential = np.hypot(d.qfrc_applied[0], d.qfrc_applied[1])
    assert 0 < tangential <= p.mu * fz.sum()


def test_elastic_law_never_dents(trial):
    hop, bed = stopped(trial, v_s=4.0, friction_angle_deg=None, friction_speed_m_s=1.0)
    settle(hop, bed, 0.05, load_n=9.0, ramp_s=0.02)  # past the 7.7 N capacity
    assert bed.depth.max() == 0.0 and not bed.yields


@pytest.mark.parametrize("law, name", [({"points_per_side": 1}, "points_per_side"),
                                       ({"friction_speed_m_s": 0.0}, "friction_speed_m_s"),
                                       ({"friction_angle_deg": 70.0}, "friction_angle_deg"),
                                       ({"tilt_share": 0.0}, "tilt_share"),
                                       ({"tilt_share": (0.5, 1.5)}, "tilt_share")])
def test_bad_law_gives_one_clear_error(trial, law, name):
    with pytest.raises(ValueError, match=name) as err:
        trial.yielding_hopper("poppy", 5.5, 12.6, None, **law)
    assert "\n" not in str(err.value)


def test_leaving_the_grid_stops_with_a_clear_error(trial):
    hop, bed = stopped(trial)
    hop.data.qpos[0] += 10.0
    hop.data.qpos[2] -= 1e-4  # in contact
    mujoco.set_mjcb_control(bed)
    try:
        mujoco.mj_forward(hop.model, hop.data)
    finally:
        mujoco.set_mjcb_control(None)
    with pytest.raises(RuntimeError, match="left the bed's grid"):
        bed.give_way(hop.model.opt.timestep)


def forward_with(bed, hop):
    """One mj_forward with ``bed`` as mjcb_control and the suction in place."""
    mujoco.set_mjcb_control(bed)
    try:
        with hop.suction():
            mujoco.mj_forward(hop.model, hop.data)
    finally:
        mujoco.set_mjcb_control(None)


def test_hall_dashpot_law_is_the_models_winkler_bed(trial):
    """With no yield and Hall's dashpot the trial's bed is the default model's: the same
    generalised force as aero.AeroLaw.bed_forces in a tilted, sliding, turning contact."""
    hop, bed = stopped(trial, friction_angle_deg=None, hall_dashpot=True, aero_patches=8)
    d = hop.data
    d.qpos[2] -= 2e-5  # pressed in
    d.qpos[3:7] = [np.cos(0.002), np.sin(0.002), 0.0, 0.0]  # 0.23 deg roll: one side bears
    d.qvel[:6] = [0.3, 0.02, -0.05, 1.0, -2.0, 0.5]  # sliding, sinking, turning
    forward_with(bed, hop)
    assert 0 < (bed.last.normal_n > 0).sum() < 64
    model_hop = hopper_mj.Hopper(HopperParams(substrate="poppy", voltage_v=5.5, **LOCAL_LAW_MODEL))
    mm, md = model_hop.model, model_hop.data
    law = aero.law_of(mm)
    md.qpos[:], md.qvel[:] = d.qpos, d.qvel
    mujoco.mj_forward(mm, md)
    b = law.body_id
    vel6 = np.empty(6)
    mujoco.mj_objectVelocity(mm, md, mujoco.mjtObj.mjOBJ_XBODY, b, vel6, 0)
    r, f = law.bed_forces(md.xpos[b], md.xmat[b].reshape(3, 3), vel6[3:], vel6[:3])
    expected = np.zeros(mm.nv)
    mujoco.mj_applyFT(mm, md, f.sum(axis=0), np.cross(r, f).sum(axis=0), md.xpos[b], b,
                      expected)
    assert np.abs(expected[:6]).max() > 0.01
    np.testing.assert_allclose(d.qfrc_applied[:6], expected[:6], rtol=1e-9, atol=1e-12)


def test_tilt_share_scales_the_suctions_rotation_part(trial):
    """Turning about the platform's origin (no translation) above the bed, the suction with
    tilt_share beta (the plugin's plus the trial's correction) is beta times the plugin's."""
    beta = 0.4
    hop, bed = stopped(trial, friction_angle_deg=None, tilt_share=beta, aero_patches=8)
    m, d = hop.model, hop.data
    d.qpos[2] += 0.5 * hop.params.amplitude_m  # half an A above the bed: suction, no contact
    d.qvel[:6] = [0.0, 0.0, 0.0, 3.0, -2.0, 0.0]  # pitching and rolling about the origin
    forward_with(bed, hop)
    assert bed.last is None  # nothing touches
    free = slice(0, 6)
    suction = d.qfrc_passive[free].copy()
    assert np.abs(suction[3:]).max() > 1e-6  # the plugin's tilt torque
    np.testing.assert_allclose(suction + d.qfrc_applied[free], beta * suction, rtol=1e-9,
                               atol=1e-15)
    assert bed.law.body_id == m.geom_bodyid[bed.geom]  # the platform's body both ways


def test_a_base_that_leaves_the_grid_ends_its_run_there_when_asked(trial, monkeypatch):
    """stop_off_grid: the run ends where the base leaves the bed's grid (here a grid 3 cm
    ahead of the start, which the 5.5 V gallop crosses within 0.3 s) and says so in ran_s;
    without it the run raises LeftTheGrid, naming the grid."""
    monkeypatch.setattr(trial, "SURFACE_SPAN_M", ((-0.03, 0.03), (-0.5, 0.5)))
    kw = {"duration_s": 0.3, "timestep_s": trial.timestep_for(12.6), "alpha_x": 0.0}
    r = trial.run_case("poppy", 5.5, 12.6, stop_off_grid=True, **kw)
    assert 0.05 < r["ran_s"] < 0.3 and r["speed_cm_s"] > 0
    with pytest.raises(trial.LeftTheGrid, match="left the bed's grid"):
        trial.run_case("poppy", 5.5, 12.6, **kw)
