"""The 2D/3D cross-check (hopper_mj.experiments.crosscheck): the mapping, a closed-form
flight, and a few periodic points where the planar MuJoCo model must match the reduced
model's reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

import reduced
from hopper_mj.engine.runner import run
from hopper_mj.experiments import crosscheck as C
from hopper_mj.physics.params import HopperParams
from reduced import ReducedParams

PERIODIC = ReducedParams(gamma=30.0, alpha_z=4.0, alpha_x=0.313)  # period 1, 1 hop/period


# --- the mapping ---------------------------------------------------------------------
def test_mapping_keeps_mechanism_and_sets_gravity_from_gamma():
    rp = ReducedParams(gamma=12.0, alpha_z=3.0, alpha_x=0.2, h_m=0.5, mu_s=0.6, phi0=0.7,
                       z0=0.25, cutoff="cubic")
    hp = C.hopper_params_for(rp)
    default = HopperParams()
    assert hp.joint == "planar" and hp.drive == "constant" and hp.aero
    assert hp.mass_kg == default.mass_kg and hp.amplitude_m == default.amplitude_m
    assert hp.resolved_frequency_hz == C.MECHANISM_FREQUENCY_HZ
    assert hp.gravity_m_s2 == pytest.approx(hp.amplitude_m * hp.omega_rad_s**2 / 12.0,
                                            rel=1e-12)
    assert hp.gamma == pytest.approx(12.0, rel=1e-12)
    assert (hp.alpha_z, hp.alpha_x, hp.h_m, hp.mu, hp.cutoff) == (3.0, 0.2, 0.5, 0.6, "cubic")
    assert hp.phi0_rad == 0.7 and hp.initial_gap_m == pytest.approx(0.25 * hp.amplitude_m)
    # the timestep and contact time constant per motor period do not depend on Gamma
    hp2 = C.hopper_params_for(rp.replace(gamma=2.0))
    assert hp2.timestep_s == hp.timestep_s and hp2.omega_rad_s == hp.omega_rad_s


def test_mapping_round_trip():
    rp = ReducedParams(gamma=5.0, alpha_z=1.5, alpha_x=0.313, phi0=1.0 + 2 * math.pi, z0=0.5)
    back = C.reduced_params_for(C.hopper_params_for(rp))
    for name in ("gamma", "alpha_z", "alpha_x", "h_m", "mu_s", "z0"):
        assert getattr(back, name) == pytest.approx(getattr(rp, name), rel=1e-12), name
    assert back.phi0 == pytest.approx(1.0, abs=1e-12)  # wrapped mod 2 pi: the same forcing
    # HopperParams has no velocity field: its start is the recoil orbit (CoM at rest)
    assert (back.vx0, back.vz0) == pytest.approx((-math.cos(1.0), math.sin(1.0)))
    hp = HopperParams(alpha_z=2.0, frequency_hz=220.0)
    assert C.reduced_params_for(hp).gamma == pytest.approx(hp.gamma, rel=1e-12)


@pytest.mark.parametrize("overrides, message", [
    ({"gravity_m_s2": 9.81}, "gravity_m_s2 are set by the mapping"),
    ({"mu": 0.5}, "mu are set by the mapping"),
    ({"not_a_field": 1}, "unknown HopperParams field.*not_a_field"),
])
def test_mapping_rejects_overrides_of_mapped_fields(overrides, message):
    with pytest.raises(ValueError, match=message):
        C.hopper_params_for(PERIODIC, **overrides)


def test_errors_name_parameter_and_range():
    with pytest.raises(ValueError, match="params=.*not a reduced.ReducedParams"):
        C.hopper_params_for(HopperParams())
    with pytest.raises(ValueError, match="gravity_m_s2=0"):
        C.reduced_params_for(HopperParams(gravity_m_s2=0.0))
    with pytest.raises(ValueError, match=r"periods=50 is outside the valid range \(100"):
        C.planar_vs_reduced(PERIODIC, periods=50)
    with pytest.raises(ValueError, match="model='x' is not one of"):
        C.crosscheck_point(model="x", gamma=30, alpha_z=4, alpha_x=0.3)
    with pytest.raises(ValueError,
                       match=r"contact_timeconst_s=1.0 is outside the valid range \[1e-06"):
        C.contact_overrides(1.0)


# --- physics: flight in both models from the same initial condition --------------------
def test_free_flight_matches_reduced_closed_form():
    """High above the bed (suction cutoff e^-125), 2 periods of flight: the mapped MuJoCo
    platform follows z = z0 + vz0 tau - tau^2 / (2 Gamma) - cos(tau + phi0) + cos phi0
    - tau sin phi0 (and x likewise), which checks g, the rotor phase and the initial
    velocities of the mapping at once."""
    rp = ReducedParams(gamma=5.0, alpha_z=2.0, alpha_x=0.3, phi0=0.9, z0=50.0, vx0=0.4,
                       vz0=-0.2)
    hp, m = C.planar_model(rp)
    traj = run(hp, duration_s=2.0 / hp.resolved_frequency_hz, seed=None, model=m,
               sample_hz=20_000.0)
    tau = traj.tau
    a, w, ph = hp.amplitude_m, hp.omega_rad_s, rp.phi0
    z = rp.z0 + rp.vz0 * tau - tau**2 / (2 * rp.gamma) - np.cos(tau + ph) + np.cos(ph) \
        - tau * np.sin(ph)
    x = rp.vx0 * tau - np.sin(tau + ph) + np.sin(ph) + tau * np.cos(ph)
    assert len(traj.touchdown_s) == 0
    # 2e-3 rad drive phase error (flywheel servo) -> ~1e-2 A over two periods at most
    assert np.max(np.abs(traj.gap_m / a - z)) < 1e-2
    assert np.max(np.abs((traj.pos_m[:, 0] - traj.pos_m[0, 0]) / a - x)) < 1e-2
    assert np.max(np.abs(traj.vel_m_s[:, 2] / (a * w)
                         - (rp.vz0 - tau / rp.gamma + np.sin(tau + ph) - np.sin(ph)))) < 1e-2


# --- periodic points: the target of issue 4 ---------------------------------------------
def _agree(res: dict) -> None:
    red, mj = res["reduced"], res["mujoco"]
    assert red["gait_period"] == 1 and red["touchdown_interval"] == 1
    assert mj["gait_period"] == red["gait_period"]
    assert mj["touchdown_interval"] == red["touchdown_interval"]
    assert C.speed_agrees(mj["speed_a_omega"], red["speed_a_omega"]), (
        mj["speed_a_omega"], red["speed_a_omega"])
    # median, not max: the soft contact's ~0.1 rebound adds 5-15 % to the largest hops
    assert mj["median_hop_height_a"] == pytest.approx(red["median_hop_height_a"], rel=0.05)


@pytest.mark.parametrize("contact", ["rigid", "soft"])
def test_planar_vs_reduced_periodic_point_with_stiff_contact(contact):
    """The rigid contact (default) and the stiff soft one both reproduce the periodic point."""
    res = C.planar_vs_reduced(PERIODIC, periods=150, contact=contact,
                              contact_timeconst_s=C.STIFF_TIMECONST_S)
    hp = res["hopper_params"]
    assert hp["contact"] == contact
    assert hp["solref_timeconst_s"] == (None if contact == "rigid" else C.STIFF_TIMECONST_S)
    assert set(res) >= {"reduced", "mujoco"}
    for side in ("reduced", "mujoco"):
        assert {"speed_a_omega", "max_hop_height_a", "gait_period"} <= set(res[side])
    _agree(res)
    assert res["mujoco"]["max_hop_height_a"] == pytest.approx(res["reduced"]["max_hop_height_a"],
                                                              rel=0.05)
    # lift-off at the rigid model's cos(tau + phi0) = 1/Gamma: the rigid contact to a few
    # steps; the soft one (omega timeconst 0.011) rattles and leaves ~0.1 rad early
    assert res["reduced"]["liftoff_phase_rad"] == pytest.approx(
        PERIODIC.liftoff_phase_rad, abs=1e-6)
    tol = 0.02 if contact == "rigid" else 0.15
    assert abs(res["mujoco"]["liftoff_phase_rad"] - PERIODIC.liftoff_phase_rad) < tol


@pytest.mark.slow  # the pressure field made it long for the default suite
def test_default_contact_compliance_is_the_cause():
    """At the default timeconst (1e-4 s, 0.18 rad of motor phase) the platform lifts off
    late and moves ~2x faster; shrinking the time constant moves speed and lift-off phase
    monotonically onto the reduced model (docs/crosscheck/crosscheck.md)."""
    ref = C.reduced_metrics(reduced.simulate(PERIODIC, periods=150, method="events"))
    speeds, lifts = [], []
    for tc in (1e-4, 2.5e-5, C.STIFF_TIMECONST_S):
        met = C.mujoco_metrics(C.run_mujoco_point(PERIODIC, 150, **C.contact_overrides(tc)))
        speeds.append(met["speed_a_omega"])
        lifts.append(met["liftoff_phase_rad"])
    err = [abs(s - ref["speed_a_omega"]) for s in speeds]
    assert err[0] > err[1] > err[2]
    assert speeds[0] > 1.5 * ref["speed_a_omega"]
    assert lifts[0] > lifts[1] > ref["liftoff_phase_rad"] - 0.1
    assert lifts[0] - ref["liftoff_phase_rad"] > 0.2


@pytest.mark.slow
@pytest.mark.parametrize("point", [
    ReducedParams(gamma=5.0, alpha_z=3.0, alpha_x=0.0),  # no horizontal drag
    ReducedParams(gamma=5.0, alpha_z=5.0, alpha_x=0.0),
])
def test_planar_vs_reduced_more_periodic_points(point):
    _agree(C.planar_vs_reduced(point, periods=250))


# --- sensitivity and statistics ------------------------------------------------------------
def test_twin_runs_flag_sensitivity_in_the_reduced_model():
    calm = C.crosscheck_point(model="events", gamma=30, alpha_z=4, alpha_x=0.313, periods=150)
    assert calm["separation"] < 1e-6 and not calm["sensitive"]
    assert calm["speed_twin"] == pytest.approx(calm["speed_a_omega"], abs=1e-8)


@pytest.mark.slow
def test_twin_runs_flag_a_chaotic_point():
    wild = C.crosscheck_point(model="events", gamma=80, alpha_z=1, alpha_x=0.0, periods=300)
    assert wild["gait_period"] == 0
    assert wild["sensitive"] and wild["separation"] > C.SENSITIVE_SEPARATION


def test_compare_rows_counts_agreement():
    def row(v, gait=1, interval=1, sensitive=False, twin=None):
        return {"speed_a_omega": v, "gait_period": gait, "touchdown_interval": interval,
                "sensitive": sensitive, "speed_twin": v if twin is None else twin}

    ref = [row(0.20), row(0.30), row(0.005), row(0.5, gait=0, sensitive=True, twin=0.4)]
    other = [row(0.209), row(0.36, gait=2, interval=2), row(0.0), row(0.6, gait=0, twin=0.5)]
    s = C.compare_rows(ref, other)
    assert s["n_periodic_both"] == 3 and s["speed_agree"] == 2 and s["same_gait"] == 2
    assert s["max_abs_dspeed"] == pytest.approx(0.06)
    assert s["n_rest"] == 1 and s["rest_median_abs_dspeed"] == pytest.approx(0.1)
    assert C.speed_agrees(0.0095, 0.0) and not C.speed_agrees(0.105, 0.1 * 0.9)


@pytest.mark.slow
def test_write_report_quick_resumes(tmp_path):
    path = C.write_report(tmp_path, quick=True, workers=1, progress=False)
    text = path.read_text()
    assert "## Summary" in text and "## Full 3D" in text
    for png in tmp_path.glob("*.png"):
        assert png.stat().st_size < 200_000, png
    from hopper_mj.experiments.crosscheck import report
    from hopper_mj.experiments.crosscheck.design import GRID_VARIANTS, ReportPlan
    from hopper_mj.experiments.sweep import run_sweep

    plan = ReportPlan.of(True)
    pts = [t["point"] for t in report._runs(report._grid_points(plan), GRID_VARIANTS,
                                            plan.periods)]
    assert {"model": "events", "gamma": 5.0, "alpha_z": 2.0, "alpha_x": 0.313,
            "periods": 120.0} in pts
    again = run_sweep(C.crosscheck_point, pts, report.runs_dir(tmp_path, True) / "grid",
                      max_workers=1, progress=False)
    assert again.computed == 0 and again.reused == len(pts)
