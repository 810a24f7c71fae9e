"""Runs of the MuJoCo hopper: free-space recoil, momentum, drive, friction, determinism."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
import scipy.integrate

import hopper_mj
from hopper_mj.engine.batch import plans_for
from hopper_mj.engine.runner import advance, finish, plan, run
from hopper_mj.engine.trajectory import Trajectory
from hopper_mj.errors import SimulationDiverged
from hopper_mj.physics import callback
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams

PERIODS = 12


def _free_space(joint: str, timestep_s: float = 2e-5) -> Trajectory:
    p = HopperParams(joint=joint, gravity_m_s2=0.0, aero=False, timestep_s=timestep_s,
                     solref_timeconst_s=max(1e-4, 5 * timestep_s))
    m = hm.build_model(p, scene=False)
    duration = PERIODS / p.resolved_frequency_hz
    return run(p, duration_s=duration, seed=None, sample_hz=1.0 / timestep_s, model=m)


def _system_com(traj: Trajectory) -> np.ndarray:
    m = hm.build_model(traj.params, scene=False)
    d = mujoco.MjData(m)
    out = np.empty((len(traj), 3))
    for i, q in enumerate(traj.qpos):
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        out[i] = d.subtree_com[0]
    return out


def test_free_space_planar_platform_moves_on_a_circle_of_radius_a():
    t = _free_space("planar")
    a = t.params.amplitude_m
    n_per = round(len(t) / PERIODS)
    xz = t.pos_m[: PERIODS * n_per][:, [0, 2]]
    r = np.linalg.norm(xz - xz.mean(axis=0), axis=1)
    assert r.min() > 0.997 * a and r.max() < 1.003 * a
    # q = omega t + phi0 puts the platform at -A (sin q, cos q) about the centre (Eq. 1)
    q = t.rotor_phase_rad[: PERIODS * n_per]
    rel = xz - xz.mean(axis=0)
    assert rel[:, 0] == pytest.approx(-a * np.sin(q), abs=0.01 * a)
    assert rel[:, 1] == pytest.approx(-a * np.cos(q), abs=0.01 * a)
    # the rotor holds its phase
    assert np.max(np.abs(t.phase_error_rad())) < 1e-8


def test_free_space_momentum_and_recoil_free_joint():
    t = _free_space("free")
    p = t.params
    a, aw = p.amplitude_m, p.amplitude_m * p.omega_rad_s
    com = _system_com(t)
    # total momentum: the centre of mass drifts only by the O(omega dt) error of the
    # first-order integrator (docs/mujoco_model.md), far below the recoil speed
    drift_speed = np.linalg.norm(com[-1] - com[0]) / t.time_s[-1]
    assert drift_speed < 0.01 * aw
    # the platform without the rotor circles at radius A about its mean, relative to the
    # (drifting) centre of mass; its rocking about the offset hinge adds ~1 %
    m = hm.build_model(p, scene=False)
    me, mtot = p.rotor_mass_kg, p.mass_kg
    d = mujoco.MjData(m)
    rel = []
    for q in t.qpos:
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        rest = (d.subtree_com[0] * mtot - d.xipos[m.body("rotor").id] * me) / (mtot - me)
        rel.append(rest - d.subtree_com[0])
    n_per = round(len(t) / PERIODS)
    rel = np.array(rel)[: PERIODS * n_per][:, [0, 2]]
    r = np.linalg.norm(rel - rel.mean(axis=0), axis=1)
    assert r.min() > 0.97 * a and r.max() < 1.03 * a
    assert np.max(np.abs(t.phase_error_rad())) < 1e-4
    assert np.abs(t.rotor_rate_rad_s / p.omega_rad_s - 1).max() < 1e-3


def test_determinism_and_seed():
    kw = dict(substrate="poppy", voltage_v=5.5, duration_s=0.02)
    a = hopper_mj.simulate(seed=3, **kw)
    b = hopper_mj.simulate(seed=3, **kw)
    c = hopper_mj.simulate(seed=4, **kw)
    assert np.array_equal(a.qpos, b.qpos) and np.array_equal(a.qvel, b.qvel)
    assert np.array_equal(a.takeoff_s, b.takeoff_s)
    assert not np.array_equal(a.qpos, c.qpos)


@pytest.mark.parametrize("kw", [dict(joint="free", drive="constant"),
                                dict(joint="planar", drive="dc"),
                                dict(joint="free", drive="dc", substrate="millet", voltage_v=3.0),
                                dict(joint="planar", substrate="glass", cutoff="exp", alpha_z=2.0)])
def test_every_scene_steps_without_warnings(kw):
    """A MuJoCo warning stops a run (test below), so finishing is the check."""
    t = hopper_mj.simulate(duration_s=0.03, **kw)
    assert np.isfinite(t.qpos).all()
    assert t.in_contact.any()  # it landed


def test_a_mujoco_warning_stops_the_run_and_names_it(tmp_path, monkeypatch):
    """A NaN control makes MuJoCo warn (mjWARN_BADCTRL) and stall the rollout; in a batch the
    error names the run that did it and when."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning to ./MUJOCO_LOG.TXT
    good, bad = plans_for([dict(duration_s=0.01, seed=0), dict(duration_s=0.01, seed=1)])
    bad.ctrl[:] = np.nan
    with pytest.raises(SimulationDiverged, match=r"run 1 of the batch \(seed 1.* t = \S+ s.*"
                       r"mjWARN_BADCTRL") as err:
        advance([good, bad])
    assert 0 <= err.value.time_s <= 2 * bad.model.opt.timestep


@pytest.mark.parametrize("what, change, match", [
    ("speed", lambda p, m: p.state.__setitem__(1 + m.nq, 100.0),
     r"platform speed \S+ m/s = 18\d A omega, beyond 100"),
    ("height", lambda p, m: p.state.__setitem__(3, 5.0),
     r"above the bed, beyond the start gap \+ 50 \(Gamma \+ 1\) A")])
def test_a_run_that_leaves_the_physics_stops(what, change, match):
    """Speeds of many A omega or heights far above any jump are not physics: the run stops
    with SimulationDiverged instead of returning numbers."""
    run_plan = plan(HopperParams(), duration_s=0.002)
    change(run_plan, run_plan.model)
    with pytest.raises(SimulationDiverged, match=match):
        advance([run_plan])


@pytest.mark.parametrize("kw, match", [
    (dict(timestep_s=1e-3, contact="soft"), r"timestep_s=0.001 does not resolve the contact"),
    (dict(timestep_s=4e-5), r"timestep_s=4e-05 is too coarse for the Winkler bed's dashpot"),
    (dict(frequency_hz=1e4, timestep_s=2e-5, solref_timeconst_s=1e-4),
     r"does not resolve the motor: 5 steps per period"),
    (dict(alpha_x=1000.0, timestep_s=2e-5), r"alpha_x=1000.*above RK4's stability limit"),
    (dict(alpha_x=1000.0, bed="heightfield"), r"alpha_x=1000.*above RK4's stability limit")])
def test_unresolved_or_unstable_settings_are_refused(kw, match):
    """Measured: dt 1e-3 gave 11.5 cm/s instead of 30, 1e4 Hz 645 cm/s, alpha_x 1000 ran
    away to 2990 m/s; each is now refused before running. (On the Winkler bed the default
    timestep follows the suction's rate too, so there only a given timestep is refused.)"""
    with pytest.raises(ValueError, match=match):
        hopper_mj.simulate(duration_s=0.01, **kw)


def test_trajectory_fields_metrics_and_round_trip(tmp_path):
    t = hopper_mj.simulate(duration_s=0.06, joint="planar", sample_hz=5000)
    n = len(t)
    assert t.qpos.shape == (n, 3) and t.led_pos_m.shape == (n, 3)
    # the nearest whole number of timesteps per sample
    dt = hm.resolved_timestep_s(t.params)
    assert t.sample_hz == pytest.approx(1.0 / (round(1.0 / (5000 * dt)) * dt), rel=1e-12)
    # samples per motor period >= 17 at 285 Hz for 5 kHz; default is 10 kHz
    met = t.metrics(transient_tau=5.0)
    for key in ("speed_cm_s", "speed_a_omega", "median_hop_height_a", "max_hop_height_a",
                "gait_period", "touchdown_interval", "contact_fraction"):
        assert key in met
    assert met["speed_cm_s"] == pytest.approx(
        100 * met["speed_a_omega"] * t.params.amplitude_m * t.params.omega_rad_s)
    path = t.save(tmp_path / "run.npz")
    back = Trajectory.load(path)
    assert back.params == t.params
    assert np.array_equal(back.qpos, t.qpos) and np.array_equal(back.touchdown_s, t.touchdown_s)
    assert hm.build_model(back.params).nq == hm.build_model(t.params).nq
    # replaying qpos reproduces the recorded LED position
    m = hm.build_model(back.params)
    d = mujoco.MjData(m)
    d.qpos[:] = back.qpos[-1]
    mujoco.mj_kinematics(m, d)
    assert d.site_xpos[m.site("led").id] == pytest.approx(back.led_pos_m[-1], abs=1e-15)


def test_takeoffs_and_touchdowns_alternate():
    t = hopper_mj.simulate(duration_s=0.05, joint="planar")
    to, td = t.takeoff_s, t.touchdown_s
    assert len(td) >= 2
    events = sorted([(x, "up") for x in to] + [(x, "down") for x in td])
    kinds = [k for _, k in events]
    assert all(a != b for a, b in zip(kinds, kinds[1:], strict=False))
    assert kinds[0] == "down"  # it starts in the air


def test_divergence_is_reported_with_time_and_advice(tmp_path, monkeypatch):
    """The engine stops a run whose state goes non-finite, naming when and what to change."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning to ./MUJOCO_LOG.TXT
    p = HopperParams()
    run_plan = plan(p, duration_s=0.02)
    m = run_plan.model
    run_plan.state[0] = 0.0123  # the state's time
    run_plan.state[1 + m.nq] = np.nan  # its first velocity
    advice = r"t = 0.0123 s .*timestep_s=.*smaller timestep_s"
    with pytest.raises(SimulationDiverged, match=advice) as err:
        advance([run_plan])
    assert err.value.time_s == pytest.approx(0.0123)


def test_unknown_keyword_is_refused():
    with pytest.raises(ValueError, match="voltage"):
        hopper_mj.simulate(volts=5.5)


def _platform_on_bed(force_x_n: float, *, down_n: float, motor: bool, duration_s=0.02,
                     contact: str = "soft"):
    """Planar platform resting on the bed, pushed by force_x_n (and down by down_n)."""
    p = HopperParams(joint="planar", initial_gap_m=0.0, aero=False, contact=contact)
    m = hm.build_model(p)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    b = m.body("platform").id
    if not motor:  # the servo holds the rotor still (phase reference frozen)
        d.qvel[:] = 0.0
        d.ctrl[:] = 0.0
        d.act[0] = d.qpos[2]
    else:
        d.qvel[:2] = 0.0
    # settle
    d.xfrc_applied[b, 2] = -down_n
    with callback.installed(m):  # 20 ms: 13 of the Winkler bed's heave time c / k
        mujoco.mj_step(m, d, nstep=max(200, round(0.02 / hm.resolved_timestep_s(p))))
    d.qvel[:2] = 0.0
    d.xfrc_applied[b, 0] = force_x_n
    f6 = np.empty(6)
    ratios, slide, vel, x0, t0 = [], [], [], d.qpos[0], d.time
    steps = round(duration_s / hm.resolved_timestep_s(p))
    with callback.installed(m):  # the Winkler bed's force (aero=False: no suction)
        for _ in range(steps):
            mujoco.mj_step(m, d)
            n = t = 0.0
            for i in range(d.ncon):
                mujoco.mj_contactForce(m, d, i, f6)
                n += f6[0]
                t += math.hypot(f6[1], f6[2])
            vel.append(d.qvel[0])
            if n > 0:
                ratios.append(t / n)
                slide.append(abs(d.qvel[0]) > 1e-3)
    return p, d.qpos[0] - x0, np.array(vel), d.time - t0, np.array(ratios), np.array(slide)


def test_coulomb_friction_static_below_and_sliding_above():
    """MuJoCo's soft contact (contact="soft")."""
    p = HopperParams()
    w = p.mass_kg * p.gravity_m_s2
    p, dx, _, _, ratios, _ = _platform_on_bed(0.8 * p.mu * w, down_n=0.0, motor=False)
    assert abs(dx) < 1e-6  # sticks (creep of the soft contact only)
    assert ratios.max() <= p.mu * (1 + 1e-6)
    f = 1.2 * p.mu * w
    _, dx, vx, dur, ratios, _ = _platform_on_bed(f, down_n=0.0, motor=False)
    expected_a = (f - p.mu * w) / p.mass_kg
    # the soft contact chatters at the nm scale while sliding (contact on/off from step to
    # step), but the impulse balance over time is Coulomb's: mean acceleration (F - mu W)/M
    q = len(vx) // 4
    accel = (vx[-1] - vx[q]) / (hm.resolved_timestep_s(p) * (len(vx) - 1 - q))
    mu_eff = (f - p.mass_kg * accel) / w
    assert mu_eff == pytest.approx(p.mu, rel=0.01)  # measured 0.696 (docs/mujoco_model.md)
    assert accel > 0.9 * expected_a
    assert ratios[-100:] == pytest.approx(p.mu, rel=1e-3)


@pytest.mark.parametrize("push", [0.5, 0.8, 1.2])
def test_winkler_friction_is_halls_dashpot_up_to_coulombs_limit(push):
    """The Winkler bed's friction, -min(c_t |v|, mu N) v / |v| with c_t Hall's horizontal
    dashpot: a platform resting on it (N = W) and pushed by F from rest follows
    M dv/dt = F - min(c_t v, mu W) (towards F / c_t below mu W; sliding ever faster above)."""
    p = HopperParams()
    w = p.mass_kg * p.gravity_m_s2
    f = push * p.mu * w
    p, _, vx, dur, _, _ = _platform_on_bed(f, down_n=0.0, motor=False, duration_s=0.03,
                                           contact="winkler")
    c_t = p.bed_contact.shear_damping_n_s_m
    ode = scipy.integrate.solve_ivp(
        lambda _, v: [(f - min(c_t * v[0], p.mu * w)) / p.mass_kg], (0.0, dur), [0.0],
        rtol=1e-10, atol=1e-12, max_step=1e-4)
    assert vx[-1] == pytest.approx(ode.y[0, -1], rel=2e-4)
    if push < 1:
        assert vx[-1] == pytest.approx(f / c_t, rel=1e-3)  # crept to its steady speed


def test_coulomb_friction_under_the_motor_load():
    """MuJoCo issue #2638 check (contact="soft"): the motor's 285 Hz load on the contact
    (held down so it never lifts off); while sliding |F_t| = mu N, and never above the
    cone."""
    p = HopperParams()
    load = p.mass_kg * p.amplitude_m * p.omega_rad_s**2  # peak recoil force, ~1.35 N
    _, dx, _, _, ratios, slide = _platform_on_bed(0.0, down_n=1.5 * load, motor=True)
    assert ratios.max() <= p.mu * (1 + 1e-6)
    assert slide.any() and (~slide).any()  # stick-slip under the horizontal recoil
    assert np.median(ratios[slide]) == pytest.approx(p.mu, rel=0.01)


def test_debounce_drops_only_flights_below_the_height_threshold():
    from hopper_mj.engine.runner import debounce

    # the landing at 0.5 (from the start), a micro-flight 1.0-1.001, two hops, one airborne
    to, td = debounce([1.0, 2.0, 2.5, 3.5], [0.5, 1.001, 2.3, 3.0],
                      [0.4, 1e-6, 2e-4, 3e-4], 1e-5)
    assert to.tolist() == [2.0, 2.5, 3.5] and td.tolist() == [0.5, 2.3, 3.0]


def test_flight_apexes_of_the_detector_match_the_recorded_gaps():
    """The detector's apex of each flight is the highest base gap between its takeoff and
    touchdown (per step; the 10 kHz samples see a little less)."""
    p = HopperParams(joint="planar")
    plan_ = plan(p, duration_s=0.05, sample_hz=1 / hm.resolved_timestep_s(p))  # every step
    advance([plan_])
    t = finish(plan_)
    for up, apex in zip(plan_.takeoffs, plan_.touchdown_apex_m[1:], strict=False):
        down = plan_.touchdowns[plan_.touchdowns.index(next(d for d in plan_.touchdowns
                                                            if d > up))]
        window = (t.time_s >= up) & (t.time_s < down)
        assert t.gap_m[window].max() == pytest.approx(apex, rel=1e-12)
