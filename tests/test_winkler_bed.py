"""The granular bed's Winkler contact (HopperParams.contact = "winkler", the default on
granular plane beds): Lysmer's heave spring and dashpot over the base's points, Hall's
horizontal dashpot up to Coulomb's limit, in the suction's law (hopper_mj/physics/aero.py and
its C twin)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import hopper_mj
from hopper_mj.engine.runner import run
from hopper_mj.physics import aero, callback, native
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams


def _resting(p: HopperParams) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The platform (planar, rotor held, no suction) settled on the bed."""
    m = hm.build_model(p)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.qvel[:] = 0.0
    d.ctrl[:] = 0.0
    d.act[0] = d.qpos[2]
    with callback.installed(m):
        mujoco.mj_step(m, d, nstep=round(0.05 / m.opt.timestep))
    return m, d


def test_defaults_pick_the_winkler_bed_on_granular_planes_only():
    assert HopperParams().resolved_contact == "winkler"
    assert HopperParams(substrate="millet").resolved_contact == "winkler"
    assert HopperParams(substrate="glass").resolved_contact == "soft"
    assert HopperParams(bed="heightfield").resolved_contact == "soft"
    assert HopperParams(solref_timeconst_s=1e-4).resolved_contact == "soft"  # MuJoCo's asked
    m = hm.build_model(HopperParams())
    bed = m.geom("bed").id
    assert m.geom_contype[bed] == 0 and m.geom_conaffinity[bed] == 0  # MuJoCo's contact off
    law = aero.law_of(m)
    lys = HopperParams().bed_contact
    assert law.winkler.stiffness_n_m == lys.stiffness_n_m
    assert law.winkler.damping_n_s_m == lys.damping_n_s_m
    assert law.winkler.points.shape == (64, 4) and law.winkler.points[:, 3].sum() == 1.0


@pytest.mark.parametrize("kw, match", [
    (dict(contact="winkler", bed="heightfield"), r"contact='winkler' needs bed='plane'"),
    (dict(contact="winkler", substrate="glass"), r"contact='winkler' is a granular bed's law"),
    (dict(contact="winkler", solref_timeconst_s=1e-4),
     r"solref_timeconst_s=0.0001 applies to contact='soft', not contact='winkler'"),
    (dict(winkler_points=1), r"winkler_points=1"),
    (dict(contact="springy"), r"contact='springy'")])
def test_bad_winkler_settings_give_one_clear_line(kw, match):
    with pytest.raises(ValueError, match=match) as err:
        HopperParams(**kw)
    assert "\n" not in str(err.value)


def test_at_rest_the_bed_carries_the_weight_at_lysmers_sinkage():
    """Settled flat: the points' forces sum to M g and the base sinks M g / k."""
    p = HopperParams(joint="planar", initial_gap_m=0.0, aero=False)
    m, d = _resting(p)
    law = aero.law_of(m)
    weight = hm.total_mass_kg(m) * p.gravity_m_s2
    force, _ = aero.reference_wrench(m, d)
    assert force[2] == pytest.approx(weight, rel=1e-6)
    sink = -(d.xpos[law.body_id, 2] - 0.5 * p.platform_thickness_m)
    assert sink == pytest.approx(weight / p.bed_contact.stiffness_n_m, rel=1e-5)


def test_heave_force_derivatives_are_lysmers_spring_and_dashpot():
    """Pressed in flat by e and moving down at v: dN/de = k, dN/dv = c (whole base)."""
    p = HopperParams(joint="planar", aero=False)
    m = hm.build_model(p)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    law = aero.law_of(m)
    def normal(e: float, v: float) -> float:
        d.qpos[1] = -p.initial_gap_m - e  # the slide from the body's start, T/2 + the gap
        d.qvel[:] = 0.0
        d.qvel[1] = -v
        mujoco.mj_forward(m, d)
        return float(aero.reference_wrench(m, d)[0][2])

    e, v, h = 5e-6, 1e-3, 1e-7
    k = (normal(e + h, v) - normal(e - h, v)) / (2 * h)
    c = (normal(e, v + 1e-5) - normal(e, v - 1e-5)) / 2e-5
    assert k == pytest.approx(law.winkler.stiffness_n_m, rel=1e-6)
    assert c == pytest.approx(law.winkler.damping_n_s_m, rel=1e-6)
    assert normal(-1e-6, 0.0) == 0.0  # above the bed: nothing
    assert normal(1e-6, -1.0) == 0.0  # leaving faster than the spring follows: no tension


def test_native_law_matches_the_python_reference_on_a_rocking_landing():
    m = hm.build_model(HopperParams())
    d = mujoco.MjData(m)
    rng = np.random.default_rng(3)
    for _ in range(20):
        mujoco.mj_resetDataKeyframe(m, d, 0)
        q = d.qpos[3:7] + rng.normal(scale=0.02, size=4)
        d.qpos[3:7] = q / np.linalg.norm(q)
        d.qpos[2] -= rng.uniform(0.0, 0.6e-3)
        d.qvel[:6] = rng.normal(scale=[0.2, 0.2, 0.2, 5, 5, 5])
        mujoco.mj_forward(m, d)
        want = np.concatenate(aero.reference_wrench(m, d))
        status, force, torque = native.wrench(m, d)
        assert status == 1
        assert np.abs(np.concatenate([force, torque]) - want).max() <= 1e-12 * np.abs(want).max()


def test_recorded_contact_and_force_are_the_laws():
    """A run's in_contact and normal_force_n come from the law on the recorded states (MuJoCo's
    contact sensor sees nothing on this bed): the stepper and the recorder agree."""
    t = hopper_mj.simulate(duration_s=0.1, seed=0, sample_hz=20000)
    assert t.in_contact.any() and (~t.in_contact).any()
    assert (t.normal_force_n[~t.in_contact] == 0).all()
    assert (t.normal_force_n[t.in_contact] > 0).all()
    h = hopper_mj.Hopper(HopperParams(), seed=0)
    h.step(round(0.03 / h.timestep_s))
    law = aero.law_of(h.model)
    f = law.bed_net_force_n(h.position_m[None], h.quat[None], h.velocity_m_s[None],
                            h.angular_velocity_rad_s[None])
    assert h.normal_force_n == f[0, 2]


def test_the_recorders_native_bed_force_is_the_python_laws_to_rounding():
    """A run records the bed's force from the library (the law it steps with): on a
    recorded run's states it is the Python law's within 1e-14 of the largest force, zero in
    exactly the same rows, and a run with the Python callback records the Python law's."""
    t = hopper_mj.simulate(duration_s=0.1, seed=0, sample_hz=20000)
    m = hm.build_model(t.params)
    pose = (t.pos_m, t.quat, t.vel_m_s, t.ang_vel_rad_s)
    want = aero.law_of(m).bed_net_force_n(*pose)
    got = native.bed_net_force_n(m, *pose)
    assert (got != 0).any() and ((got != 0) == (want != 0)).all()
    assert np.abs(got - want).max() <= 1e-14 * np.abs(want).max()
    assert (t.normal_force_n == got[:, 2]).all()
    slow = run(t.params, duration_s=0.01, seed=0, sample_hz=20000, native=False)
    assert (slow.normal_force_n == aero.law_of(m).bed_net_force_n(
        slow.pos_m, slow.quat, slow.vel_m_s, slow.ang_vel_rad_s)[:, 2]).all()
    assert native.bed_net_force_n(hm.build_model(HopperParams(contact="soft")), *pose) is None
    with pytest.raises(ValueError, match=r"quat has shape \(\d+, 3\); give \(\d+, 4\)"):
        native.bed_net_force_n(m, t.pos_m, t.quat[:, :3], t.vel_m_s, t.ang_vel_rad_s)


def test_the_winkler_model_has_no_constraint_and_skips_the_stage_with_the_same_bits():
    """On the Winkler bed no geom pair can collide and nothing else makes a constraint, so
    the model disables MuJoCo's constraint stage: the same states and sensors as with it."""
    m = hm.build_model(HopperParams())
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    ct, ca = m.geom_contype, m.geom_conaffinity
    assert not any(ct[i] & ca[j] or ct[j] & ca[i]
                   for i in range(m.ngeom) for j in range(i + 1, m.ngeom))
    assert m.neq == m.npair == 0 and not m.jnt_limited.any() and not m.dof_frictionloss.any()
    runs = []
    off = int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    for flags in (m.opt.disableflags, m.opt.disableflags & ~off):
        m.opt.disableflags = flags
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, 0)
        with callback.installed(m):
            mujoco.mj_step(m, d, nstep=3000)
        runs.append(np.concatenate([d.qpos, d.qvel, d.act, d.sensordata]))
    assert (runs[0] == runs[1]).all()
    assert not hm.build_model(HopperParams(contact="soft")).opt.disableflags & (
        mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)


@pytest.mark.parametrize("gap_m, bears", [(-0.5e-9, True), (2e-9, False), (1e-6, False)])
def test_the_c_law_skips_the_points_only_when_none_reaches_the_bed(gap_m, bears):
    """The C law skips the 64 points by their extent when none can reach the bed; a point
    0.5 nm deep still bears, exactly as in the Python reference, and 2 nm up nothing does."""
    m = hm.build_model(HopperParams(alpha_z=0.0, alpha_x=0.0))  # the bed's force alone
    d = mujoco.MjData(m)
    law = aero.law_of(m)
    pts = law.winkler.points[:, :3]
    rng = np.random.default_rng(5)
    for _ in range(10):
        mujoco.mj_resetDataKeyframe(m, d, 0)
        q = np.array([1.0, *rng.normal(scale=0.01, size=3)])
        d.qpos[3:7] = q / np.linalg.norm(q)
        d.qvel[:6] = 0.0
        mujoco.mj_kinematics(m, d)
        body = law.body_id
        lowest = (d.xmat[body].reshape(3, 3) @ pts.T)[2].min()
        d.qpos[2] += law.bed.height_m + gap_m - (d.xpos[body, 2] + lowest)
        mujoco.mj_forward(m, d)
        want = np.concatenate(aero.reference_wrench(m, d))
        status, force, torque = native.wrench(m, d)
        assert status == 1
        assert (force[2] > 0) == bears and (want[2] > 0) == bears
        # to the rounding of a depth of nanometres: k times 1e-17 m (want is ~1e-7 N)
        tol = law.winkler.stiffness_n_m * 1e-17
        assert np.abs(np.concatenate([force, torque]) - want).max() <= tol


def test_a_numeric_whose_point_extent_misses_its_points_is_refused(tmp_path, monkeypatch):
    """The C law trusts the extent (values 18-21) to skip points: a model whose extent does
    not bound its points is refused by the Python law and by the engine plugin."""
    m = hm.build_model(HopperParams())
    adr = m.numeric_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_NUMERIC, aero.NUMERIC_NAME)]
    m.numeric_data[adr + 18] *= 0.5  # half the points' largest |x|
    with pytest.raises(ValueError, match="extent"):
        aero.AeroLaw.from_model(m)
    monkeypatch.chdir(tmp_path)  # MuJoCo writes the plugin's warning to ./MUJOCO_LOG.TXT
    native.load_plugin()
    spec = mujoco.MjSpec.from_string(hm.to_xml(HopperParams()))
    numeric = spec.numerics[0]
    data = list(numeric.data)
    data[18] *= 0.5
    numeric.data = data
    with pytest.raises(ValueError, match="plugin->init failed"):
        mujoco.MjData(spec.compile())


def test_the_default_timestep_holds_the_bed_dashpots_rate_x_dt_on_every_geometry():
    """The default rule sets rate x dt from the built model's own rate (the offset motor's
    is 11 % above the centred one's, the suction's at 3 V adds 6 %), just below
    model.WINKLER_RATE_FRACTION of RK4's limit, and the model accepts it; an explicit step
    past the limit is refused."""
    target = hm.WINKLER_RATE_FRACTION * hm.RK4_STABILITY_LIMIT
    for kw in ({}, {"motor_offset_m": (0.01, 0.0)}, {"bed_shear_wave_speed_m_s": 40.0},
               {"substrate": "cornmeal", "voltage_v": 3.0}):
        p = HopperParams(**kw)
        rate_dt = hm.decay_rates_1_s(hm.build_model(p))[1] * hm.resolved_timestep_s(p)
        assert 0.9 * target < rate_dt <= target, kw
    p = HopperParams(motor_offset_m=(0.01, 0.0), timestep_s=2.9e-5)  # rate x dt 2.97
    with pytest.raises(ValueError, match="timestep_s=2.9e-05 is too coarse"):
        hm.build_model(p)


def test_the_bed_rate_counts_halls_dashpot_and_the_suction():
    """The Winkler bed's rate is the generalized eigenvalue of all the explicit dashpots on
    the resting base: above the same without the suction, which is above what Lysmer's
    vertical c alone gives the whole mass in heave, and below the sum of the suction's and the
    bed's separate rates (they share modes)."""
    p = HopperParams()
    with_suction = hm.decay_rates_1_s(hm.build_model(p))
    no_suction = hm.decay_rates_1_s(hm.build_model(HopperParams(alpha_z=0.0, alpha_x=0.0)))
    assert no_suction[0] == 0.0 and with_suction[0] > 0
    assert no_suction[1] < with_suction[1] < no_suction[1] + with_suction[0]
    m = hm.build_model(p)
    law = aero.AeroLaw.from_model(m)
    assert law is not None and law.winkler is not None
    assert no_suction[1] > law.winkler.damping_n_s_m / hm.total_mass_kg(m)


@pytest.mark.parametrize("kw", [{}, pytest.param({"substrate": "cornmeal", "voltage_v": 3.0},
                                                marks=pytest.mark.slow)])
def test_at_rest_the_default_timestep_stays_at_rest_and_past_rk4s_limit_it_rocks(
        load_benchmark, kw):
    """benchmarks/rest_rocking.py: at the default timestep the platform resting on the bed
    keeps no angular speed at any RK4 stage; at a step past RK4's limit (refused) it rocks."""
    probe = load_benchmark("rest_rocking").probe
    calm = probe(hm.resolved_timestep_s(HopperParams(**kw)), **kw)
    assert calm["stage_rad_s"] < 1e-6 and abs(calm["fz_over_weight"] - 1.0) < 1e-3
    rocking = probe(3.4e-5, **kw)
    assert rocking["rate_dt"] > hm.RK4_STABILITY_LIMIT and rocking["stage_rad_s"] > 1e-2


def test_the_default_margin_covers_the_rates_change_with_the_pose(load_benchmark):
    """The rate is taken at the start keyframe; over the rotor's angle and a degree of roll
    or pitch it changes by a few per cent, inside the default's margin to RK4's limit."""
    at_start, low, high = load_benchmark("rest_rocking").pose_rates()
    assert at_start > 0 and low <= 1.0 <= high
    assert high - low > 1e-3  # the pose does move it
    assert high < 1.0 / hm.WINKLER_RATE_FRACTION
