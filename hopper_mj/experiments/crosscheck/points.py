"""The cross-check's runs: one point in the 2D model or the planar/free MuJoCo model, as a
module-level function for :func:`hopper_mj.experiments.sweep.run_sweep`, and what they measure.

Both models are judged by the one function :func:`hopper_core.metrics.trajectory_metrics`,
after :data:`TRANSIENT_PERIODS`. A point can be run twice, the twin :data:`PERTURBATION_RAD`
later in phase, to measure its sensitivity.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

import reduced
from hopper_core import metrics as rm
from hopper_core.metrics import motor_phase
from hopper_core.validate import check_choice, check_real
from hopper_mj.engine.runner import run as run_mujoco
from hopper_mj.engine.trajectory import Trajectory, attitude_rad
from hopper_mj.experiments.crosscheck.mapping import (
    MECHANISM_FREQUENCY_HZ,
    TWO_PI,
    planar_model,
)
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams
from reduced import ReducedParams

TRANSIENT_PERIODS = 50.0
"""Motor periods skipped by every cross-check metric (both models)."""
PERTURBATION_RAD = 1e-6
"""Initial-phase offset of the twin run that measures sensitivity."""
SENSITIVE_SEPARATION = 0.05
"""Final separation (max-norm of once-per-period (z, vx, vz) in A, A omega) of the twin
runs above which a point is flagged sensitive (chaotic, or on a fractal basin boundary).
The same number as the stroboscopic tolerance hopper_core.metrics.STROBE_TOL."""


DEFAULT_TIMECONST_S = HopperParams().resolved_solref_timeconst_s
"""The cross-check's soft contact: MuJoCo's, with the default bed's Lysmer solref (poppy
seeds; the 3D model's own default on a granular plane is the Winkler bed, which the planar
cross-check leaves out)."""
STIFF_TIMECONST_S = 6.25e-6
"""The stiff contact of the cross-check: omega timeconst = 0.011 (1/16 of the default)."""
STEPS_PER_TIMECONST = 5
"""timestep_s = solref_timeconst_s / 5, never coarser than the default timestep."""
CONTACTS = ("soft", "rigid", "hard")
"""The cross-check's MuJoCo contacts (HopperParams.contact): "soft" with a solref time
constant, "rigid" (the rigid limit of Eq. du) and "hard" (MuJoCo's convex hard contact)."""
RIGID_STEPS_PER_PERIOD = 1600
"""The rigid contact's timestep rule: dt = 1 / (1600 f) (2.19e-6 s at 285 Hz); its error is
first order in dt (the report's timestep series); ~4x the default model's cost a simulated
second (benchmarks/bench_crosscheck.py; issue 13 allows 5x)."""
METRIC_KEYS = ("speed_a_omega", "median_hop_height_a", "max_hop_height_a", "n_flights",
               "touchdown_interval", "gait_period", "contact_fraction", "liftoff_phase_rad")
GEOMETRY_KEYS = ("motor_height_m", "motor_offset_x_m", "platform_size_m")


def _check_periods(periods: float) -> float:
    return check_real("periods", periods, lo=2 * TRANSIENT_PERIODS, lo_open=True, hi=1e5)


def run_mujoco_point(params: ReducedParams, periods: float, *, sample_hz: float | None = None,
                     **overrides: Any) -> Trajectory:
    """The MuJoCo run (planar unless overridden) of ``params`` for ``periods`` motor periods,
    without seeded jitter (the start is exactly the mapped initial condition)."""
    hp, m = planar_model(params, **overrides)
    return run_mujoco(hp, duration_s=periods / hp.resolved_frequency_hz, seed=None, model=m,
                      sample_hz=sample_hz)


def mujoco_metrics(traj: Trajectory, transient_periods: float = TRANSIENT_PERIODS
                   ) -> dict[str, Any]:
    """``traj.metrics`` (hopper_core.metrics.trajectory_metrics) after ``transient_periods``."""
    return dict(traj.metrics(transient_tau=TWO_PI * transient_periods))


def reduced_metrics(traj: reduced.Trajectory, transient_periods: float = TRANSIENT_PERIODS
                    ) -> dict[str, Any]:
    """``traj.metrics()`` after ``transient_periods`` (the same function as the MuJoCo side)."""
    return dict(traj.metrics(transient_tau=TWO_PI * transient_periods))


def planar_vs_reduced(params: ReducedParams, periods: float = 300.0, *,
                      method: str = "events", contact: str = "rigid",
                      contact_timeconst_s: float = DEFAULT_TIMECONST_S,
                      timestep_s: float | None = None, **overrides: Any) -> dict[str, Any]:
    """Run ``params`` in the reduced model and in the planar MuJoCo model; compare.

    ``method`` is the reduced integrator ("events", the accurate reference, or "paper").
    Both runs last ``periods`` motor periods from the same initial condition (see the module
    docstring); metrics skip the first :data:`TRANSIENT_PERIODS`. The MuJoCo ``contact``
    (:func:`contact_settings`): "rigid" (default), the limit that the reduced model's
    plastic impact, Eq. (du), assumes; "soft" with time constant ``contact_timeconst_s``
    (the default bed's Lysmer solref, :data:`DEFAULT_TIMECONST_S`, or e.g.
    :data:`STIFF_TIMECONST_S`); "hard". ``overrides`` are further HopperParams fields and
    win over the contact's. Returns ``{"reduced": metrics, "mujoco": metrics,
    "params": params.to_dict(), "hopper_params": HopperParams.to_dict()}``, each metrics
    dict from ``hopper_core.metrics.trajectory_metrics`` (``speed_a_omega``,
    ``max_hop_height_a``, ``median_hop_height_a``, ``gait_period``,
    ``touchdown_interval``, ``liftoff_phase_rad``, ...).
    """
    periods = _check_periods(periods)
    check_choice("method", method, reduced.METHODS)
    settings = contact_settings(contact, contact_timeconst_s, timestep_s)
    red = reduced.simulate(params, periods=periods, method=method)
    traj = run_mujoco_point(params, periods, **{**settings, **overrides})
    return {"reduced": reduced_metrics(red), "mujoco": mujoco_metrics(traj),
            "params": params.to_dict(), "hopper_params": traj.params.to_dict()}


# --------------------------------------------------------------------------- sensitivity
def strobe_samples(tau: np.ndarray, z: np.ndarray, vx: np.ndarray, vz: np.ndarray, *,
                   phi0: float, start_tau: float) -> np.ndarray:
    """(S, 3) once-per-period samples of (z, vx, vz) at motor phase 0 after ``start_tau``
    (the sampling of hopper_core.metrics' gait period, interpolated the same way)."""
    ts = rm.strobe_times(float(tau[-1]), phi0=phi0, transient_tau=start_tau)
    i, w = rm.grid_index_weight(tau, ts)
    state = np.stack([np.asarray(v, dtype=float) for v in (z, vx, vz)], axis=-1)
    return rm.lerp(state[i], state[i + 1], w[:, None])


def _reduced_strobe(traj: reduced.Trajectory, start_tau: float) -> np.ndarray:
    return strobe_samples(traj.tau, traj.z, traj.vx, traj.vz, phi0=traj.params.phi0,
                          start_tau=start_tau)


def _mujoco_strobe(traj: Trajectory, start_tau: float) -> np.ndarray:
    a, w = traj.params.amplitude_m, traj.params.omega_rad_s
    return strobe_samples(traj.tau, np.maximum(traj.gap_m, 0.0) / a,
                          traj.vel_m_s[:, 0] / (a * w), traj.vel_m_s[:, 2] / (a * w),
                          phi0=traj.params.phi0_rad, start_tau=start_tau)


def separation(s1: np.ndarray, s2: np.ndarray) -> float:
    """Largest max-norm difference of two runs' strobe samples (the last quarter of a run)."""
    n = min(len(s1), len(s2))
    return float(np.max(np.abs(s1[:n] - s2[:n]))) if n else math.nan


def _phases_after(touchdowns_tau: np.ndarray, phi0: float, after_tau: float,
                  keep: int = 200) -> list[float]:
    """The motor phases of the last ``keep`` touchdowns after ``after_tau``, rounded (rad)."""
    t = np.asarray(touchdowns_tau, dtype=float)
    return [round(float(v), 5) for v in motor_phase(t[t > after_tau], phi0)[-keep:]]


def contact_settings(contact: str = "soft", timeconst_s: float = DEFAULT_TIMECONST_S,
                     timestep_s: float | None = None) -> dict[str, Any]:
    """HopperParams overrides of a cross-check contact: "soft" (:func:`contact_overrides` of
    ``timeconst_s``), "rigid" or "hard" (velocity-level; timestep ``timestep_s``, else the
    rigid rule, :data:`RIGID_STEPS_PER_PERIOD` per period at the mechanism's 285 Hz)."""
    check_choice("contact", contact, CONTACTS)
    if contact == "soft":
        out: dict[str, Any] = dict(contact_overrides(timeconst_s))
        if timestep_s is not None:
            out["timestep_s"] = check_real("timestep_s", timestep_s, lo=1e-8, hi=1e-3)
        return out
    dt = (1.0 / (RIGID_STEPS_PER_PERIOD * MECHANISM_FREQUENCY_HZ) if timestep_s is None
          else check_real("timestep_s", timestep_s, lo=1e-8, hi=1e-3))
    return {"contact": contact, "timestep_s": dt}


def contact_overrides(timeconst_s: float) -> dict[str, Any]:
    """HopperParams overrides of a soft contact with time constant ``timeconst_s``: dt =
    timeconst / :data:`STEPS_PER_TIMECONST`, but never coarser than the default timestep
    (``hm.resolved_timestep_s(HopperParams())``); dampratio unchanged."""
    tc = check_real("contact_timeconst_s", timeconst_s, lo=1e-6, hi=1e-3)
    dt = min(hm.resolved_timestep_s(HopperParams(contact="soft")), tc / STEPS_PER_TIMECONST)
    return {"contact": "soft", "solref_timeconst_s": tc, "timestep_s": dt}


def _geometry_overrides(motor_height_m: float | None, motor_offset_x_m: float,
                        platform_size_m: float | None) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if motor_height_m is not None:
        out["motor_height_m"] = motor_height_m
    if motor_offset_x_m:
        out["motor_offset_m"] = (float(motor_offset_x_m), 0.0)
    if platform_size_m is not None:
        out["platform_length_m"] = out["platform_width_m"] = platform_size_m
    return out


def crosscheck_point(*, model: str, gamma: float, alpha_z: float, alpha_x: float,
                     h_m: float = 0.4, mu_s: float = 0.7, phi0: float = 0.0, z0: float = 0.5,
                     periods: float = 300.0, twin: bool = True, contact: str = "soft",
                     contact_timeconst_s: float = DEFAULT_TIMECONST_S,
                     timestep_s: float | None = None, joint: str = "planar",
                     motor_height_m: float | None = None, motor_offset_x_m: float = 0.0,
                     platform_size_m: float | None = None) -> dict[str, Any]:
    """One sweep point (module level, for :func:`hopper_mj.experiments.sweep.run_sweep`).

    ``model`` "events" (reduced reference), "paper" (reduced, the paper's scheme) or
    "mujoco" (planar or free ``joint``, ``contact`` with :func:`contact_settings`, geometry
    overrides). With ``twin`` a second run starts :data:`PERTURBATION_RAD` later in phase;
    ``separation`` is the largest difference of their once-per-period states over the last
    quarter, ``sensitive`` whether it exceeds :data:`SENSITIVE_SEPARATION`. Returns the
    metrics (:data:`METRIC_KEYS`) of the first run, ``speed_twin``, the touchdown phases
    after the transient and, for MuJoCo, penetration, drive error and rocking measures.
    """
    check_choice("model", model, ("events", "paper", "mujoco"))
    rp = ReducedParams(gamma=gamma, alpha_z=alpha_z, alpha_x=alpha_x, h_m=h_m, mu_s=mu_s,
                       phi0=phi0, z0=z0)
    periods = _check_periods(periods)
    transient = TWO_PI * TRANSIENT_PERIODS
    last_quarter = TWO_PI * 0.75 * periods
    runs = [rp, rp.replace(phi0=phi0 + PERTURBATION_RAD)] if twin else [rp]
    out: dict[str, Any] = {}
    strobes = []
    speeds = []
    for k, p in enumerate(runs):
        if model == "mujoco":
            overrides = {"joint": joint,
                         **contact_settings(contact, contact_timeconst_s, timestep_s),
                         **_geometry_overrides(motor_height_m, motor_offset_x_m,
                                               platform_size_m)}
            traj = run_mujoco_point(p, periods, **overrides)
            met = mujoco_metrics(traj)
            strobes.append(_mujoco_strobe(traj, last_quarter))
            if k == 0:
                a = traj.params.amplitude_m
                out["touchdown_phases_rad"] = _phases_after(
                    traj.params.omega_rad_s * traj.touchdown_s, traj.params.phi0_rad, transient)
                out["max_penetration_a"] = met.get("max_penetration_m", math.nan) / a
                out["max_phase_error_rad"] = traj.stats.get("max_phase_error_rad", math.nan)
                out.update(_rocking(traj, transient))
        else:
            traj_r = reduced.simulate(p, periods=periods, method=model)
            met = reduced_metrics(traj_r)
            strobes.append(_reduced_strobe(traj_r, last_quarter))
            if k == 0:
                out["touchdown_phases_rad"] = _phases_after(traj_r.touchdowns, p.phi0,
                                                            transient)
        speeds.append(float(met["speed_a_omega"]))
        if k == 0:
            out.update({key: met[key] for key in METRIC_KEYS})
    if twin:
        out["speed_twin"] = speeds[1]
        out["separation"] = separation(strobes[0], strobes[1])
        out["sensitive"] = bool(out["separation"] > SENSITIVE_SEPARATION)
    return out


def _rocking(traj: Trajectory, after_tau: float) -> dict[str, float]:
    """Pitch (about y) and roll rms/max after the transient, heading change and sideways
    drift (in A) of a free-joint run; zeros for planar."""
    late = traj.tau > after_tau
    roll, pitch, yaw = attitude_rad(traj.quat[late])
    a = traj.params.amplitude_m
    return {
        "pitch_rms_rad": float(np.sqrt(np.mean(pitch**2))) if late.any() else math.nan,
        "pitch_max_rad": float(np.max(np.abs(pitch))) if late.any() else math.nan,
        "roll_max_rad": float(np.max(np.abs(roll))) if late.any() else math.nan,
        "yaw_change_rad": float(yaw[-1] - yaw[0]) if late.any() else math.nan,
        "y_drift_a": float((traj.pos_m[-1, 1] - traj.pos_m[0, 1]) / a),
    }


OVERLAY_SHOW_PERIODS = 4.0
"""Motor periods of each overlay trace (the end of the run)."""


def overlay_point(*, model: str, gamma: float, alpha_z: float, alpha_x: float,
                  periods: float = 80.0, contact: str = "soft",
                  contact_timeconst_s: float = DEFAULT_TIMECONST_S,
                  dtau: float = 0.02) -> dict[str, Any]:
    """The last :data:`OVERLAY_SHOW_PERIODS` of one run as lists (for the overlay figure,
    stored like every other point): time in motor periods, x - x(t0) and z in A. ``model``
    "events" (the reduced reference, sampled every ``dtau``) or "mujoco" (planar, the
    ``contact`` of :func:`contact_settings`)."""
    check_choice("model", model, ("events", "mujoco"))
    p = ReducedParams(gamma=gamma, alpha_z=alpha_z, alpha_x=alpha_x)
    t0 = TWO_PI * (periods - OVERLAY_SHOW_PERIODS)
    if model == "events":
        red = reduced.simulate(p, periods=periods, method="events", dtau=dtau)
        tau, x, z = red.tau, red.x, red.z
    else:
        tr = run_mujoco_point(p, periods, **contact_settings(contact, contact_timeconst_s))
        a = tr.params.amplitude_m
        tau, x, z = tr.tau, tr.pos_m[:, 0] / a, np.maximum(tr.gap_m, 0.0) / a
    s = tau >= t0
    return {"t_periods": (tau[s] / TWO_PI).tolist(), "x_a": (x[s] - np.interp(t0, tau, x)).tolist(),
            "z_a": z[s].tolist()}
