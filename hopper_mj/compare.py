"""Cross-check of the MuJoCo model against the paper's 2D reduced model (Sec. 4).

The mapping (one place, both ways): :func:`hopper_params_for` turns a dimensionless
:class:`reduced.ReducedParams` (Gamma, alpha_z, alpha_x, h_m, mu_s, phi0, cutoff, z0) into
a :class:`HopperParams` of the planar MuJoCo model; :func:`reduced_params_for` is the
inverse. The mechanism keeps its own mass M, amplitude A and frequency f (5.5 V, 285 Hz)
and gravity is set to g = A omega^2 / Gamma. Then the timestep and the soft-contact time
constant are the same fraction of a motor period (omega dt = 0.036, omega timeconst =
0.18), and the contact penetration the same fraction of A, at every Gamma: the only
dimensionless number that changes along the grid is Gamma itself. (Keeping g and setting
f instead would make omega dt, omega timeconst and the penetration in A vary ~7x across
Gamma 2-80, mixing contact resolution into the Gamma dependence.)

Initial conditions correspond: base height z0 A (``initial_gap_m``), hinge angle
q = tau + phi0 at tau = 0, and the platform velocity (vx0, vz0) A omega written into the
start keyframe (:func:`planar_model`; HopperParams has no velocity field, its own start is
the free-space recoil orbit, which :func:`reduced_params_for` reports as vx0 = -cos phi0,
vz0 = sin phi0).

:func:`planar_vs_reduced` runs one point in both models and returns both metrics dicts,
computed by the one function ``reduced.metrics.trajectory_metrics``;
:func:`write_report` runs the grid (resumable, :func:`hopper_mj.sweep.run_sweep`) and
writes ``crosscheck.md`` with its figures.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

import reduced
from hopper_mj import model as hm
from hopper_mj.params import HopperParams
from hopper_mj.simulate import run as run_mujoco
from hopper_mj.trajectory import Trajectory
from reduced import ReducedParams
from reduced.validate import check_choice, check_real

TWO_PI = 2.0 * math.pi
MECHANISM_FREQUENCY_HZ = 285.0
"""f of every cross-check run: the paper's 5.5 V motor (Sec. 2); A and M are the defaults."""
MAPPED_FIELDS = ("gravity_m_s2", "alpha_z", "alpha_x", "h_m", "cutoff", "mu", "phi0_rad",
                 "initial_gap_m")
"""HopperParams fields set by the mapping (overrides may not name them)."""
TRANSIENT_PERIODS = 50.0
"""Motor periods skipped by every cross-check metric (both models)."""
PERTURBATION_RAD = 1e-6
"""Initial-phase offset of the twin run that measures sensitivity."""
SENSITIVE_SEPARATION = 0.05
"""Final separation (max-norm of once-per-period (z, vx, vz) in A, A omega) of the twin
runs above which a point is flagged sensitive (chaotic, or on a fractal basin boundary).
The same number as the stroboscopic tolerance reduced.metrics.STROBE_TOL."""
SPEED_TOL = 0.05
"""Target agreement of the mean speed in periodic regimes (relative)."""
SPEED_TOL_ABS = 0.01
"""... or absolute (A omega), for the near-zero speeds of symmetric (alpha_z = 0) gaits."""


# --------------------------------------------------------------------------- the mapping
def _wrap_phase(phi: float) -> float:
    """phi0 in [0, 2 pi) (the forcing only sees it mod 2 pi; HopperParams wants |phi0| <= 4 pi)."""
    return float(np.mod(phi, TWO_PI))


def hopper_params_for(params: ReducedParams, **overrides: Any) -> HopperParams:
    """The planar MuJoCo parameters that realise the dimensionless point ``params``.

    Keeps the mechanism's M, A (``amplitude_m``) and f (:data:`MECHANISM_FREQUENCY_HZ`,
    unless overridden) and sets gravity_m_s2 = A omega^2 / Gamma; alpha_z, alpha_x, h_m,
    cutoff, mu = mu_s and phi0 carry over unchanged (they are already dimensionless or
    per A); initial_gap_m = z0 A. ``overrides`` are other HopperParams fields (e.g.
    ``joint="free"``, ``timestep_s``); the mapped fields (:data:`MAPPED_FIELDS`) cannot be
    overridden. The initial velocities (vx0, vz0) are not HopperParams fields: use
    :func:`planar_model` (or :func:`run_mujoco_point`) to start from them.
    """
    if not isinstance(params, ReducedParams):
        raise ValueError(f"params={params!r} is not a reduced.ReducedParams")
    bad = sorted(set(overrides) & set(MAPPED_FIELDS))
    if bad:
        raise ValueError(f"override(s) {', '.join(bad)} are set by the mapping from "
                         f"ReducedParams; change the ReducedParams instead")
    unknown = sorted(set(overrides) - {f.name for f in dataclasses.fields(HopperParams)})
    if unknown:
        raise ValueError(f"unknown HopperParams field(s) {', '.join(unknown)}")
    base: dict[str, Any] = {"joint": "planar", "drive": "constant", "aero": True}
    if "voltage_v" not in overrides:
        base["frequency_hz"] = MECHANISM_FREQUENCY_HZ
    base.update(overrides)
    mech = HopperParams(**base)  # A, f (and their validation) before gravity
    g = mech.amplitude_m * mech.omega_rad_s**2 / params.gamma
    return dataclasses.replace(
        mech, gravity_m_s2=g, alpha_z=params.alpha_z, alpha_x=params.alpha_x, h_m=params.h_m,
        cutoff=params.cutoff, mu=params.mu_s, phi0_rad=_wrap_phase(params.phi0),
        initial_gap_m=params.z0 * mech.amplitude_m,
    )


def reduced_params_for(params: HopperParams) -> ReducedParams:
    """The dimensionless point of a MuJoCo parameter set (inverse of :func:`hopper_params_for`).

    Gamma = A omega^2 / g (Eq. Froude), alpha_z (resolved from the substrate if None),
    alpha_x, h_m, cutoff, mu_s = mu, phi0, z0 = initial_gap_m / A, and the velocities of
    the MuJoCo start (the free-space recoil orbit, centre of mass at rest):
    vx0 = -cos phi0, vz0 = sin phi0. Geometry, masses, contact stiffness and the joint type
    have no counterpart in the reduced model and are dropped.
    """
    if not isinstance(params, HopperParams):
        raise ValueError(f"params={params!r} is not a HopperParams")
    if params.gravity_m_s2 == 0:
        raise ValueError("gravity_m_s2=0 gives Gamma = inf; the reduced model needs "
                         "gravity_m_s2 in (0, 1e3]")
    return ReducedParams(
        gamma=params.gamma, alpha_z=params.resolved_alpha_z, alpha_x=params.alpha_x,
        h_m=params.h_m, mu_s=params.mu, phi0=params.phi0_rad, cutoff=params.cutoff,
        z0=params.initial_gap_m / params.amplitude_m,
        vx0=-math.cos(params.phi0_rad), vz0=math.sin(params.phi0_rad),
    )


def planar_model(params: ReducedParams, **overrides: Any) -> tuple[HopperParams, mujoco.MjModel]:
    """(HopperParams, compiled model) of ``params`` whose start keyframe has the platform
    velocity (vx0, vz0) A omega of the reduced model's initial condition.

    Works for ``joint="planar"`` (slides x, z) and ``"free"`` (its linear velocity; the
    keyframe's angular velocity, which cancels the free-space rocking, is kept).
    """
    hp = hopper_params_for(params, **overrides)
    m = hm.build_model(hp)
    k = m.key(hm.KEYFRAME).id
    aw = hp.amplitude_m * hp.omega_rad_s
    ix, iz = (0, 1) if hp.joint == "planar" else (0, 2)
    m.key_qvel[k, ix] = params.vx0 * aw
    m.key_qvel[k, iz] = params.vz0 * aw
    return hp, m


# --------------------------------------------------------------------------- single runs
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
    """``traj.metrics`` (reduced.metrics.trajectory_metrics) after ``transient_periods``."""
    return dict(traj.metrics(transient_tau=TWO_PI * transient_periods))


def reduced_metrics(traj: reduced.Trajectory, transient_periods: float = TRANSIENT_PERIODS
                    ) -> dict[str, Any]:
    """``reduced.metrics`` after ``transient_periods`` (the same function as the MuJoCo side)."""
    return dict(reduced.metrics(traj, transient_tau=TWO_PI * transient_periods))


def planar_vs_reduced(params: ReducedParams, periods: float = 300.0, *,
                      method: str = "events", contact_timeconst_s: float | None = None,
                      **overrides: Any) -> dict[str, Any]:
    """Run ``params`` in the reduced model and in the planar MuJoCo model; compare.

    ``method`` is the reduced integrator ("events", the accurate reference, or "paper").
    Both runs last ``periods`` motor periods from the same initial condition (see the module
    docstring); metrics skip the first :data:`TRANSIENT_PERIODS`. The MuJoCo contact is the
    cross-check's stiff one (``contact_timeconst_s`` None: :data:`STIFF_TIMECONST_S`, the
    near-rigid limit that the reduced model's plastic impact, Eq. du, assumes; pass
    :data:`DEFAULT_TIMECONST_S` for the project's default contact, which is ~2x faster at
    periodic points, docs/crosscheck/crosscheck.md); ``overrides`` are further HopperParams
    fields and win over the contact's. Returns ``{"reduced": metrics, "mujoco": metrics,
    "params": params.to_dict(), "hopper_params": HopperParams.to_dict()}``, each metrics
    dict from ``reduced.metrics.trajectory_metrics`` (``speed_a_omega``,
    ``max_hop_height_a``, ``median_hop_height_a``, ``gait_period``,
    ``touchdown_interval``, ``liftoff_phase_rad``, ...).
    """
    periods = _check_periods(periods)
    check_choice("method", method, reduced.integrate.METHODS)
    tc = STIFF_TIMECONST_S if contact_timeconst_s is None else contact_timeconst_s
    red = reduced.simulate(params, periods=periods, method=method)
    traj = run_mujoco_point(params, periods, **{**contact_overrides(tc), **overrides})
    return {"reduced": reduced_metrics(red), "mujoco": mujoco_metrics(traj),
            "params": params.to_dict(), "hopper_params": traj.params.to_dict()}


# --------------------------------------------------------------------------- sensitivity
def strobe_samples(tau: np.ndarray, z: np.ndarray, vx: np.ndarray, vz: np.ndarray, *,
                   phi0: float, start_tau: float) -> np.ndarray:
    """(S, 3) once-per-period samples of (z, vx, vz) at motor phase 0 after ``start_tau``
    (the sampling of reduced.metrics' gait period, interpolated the same way)."""
    from reduced import metrics as rm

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
    t = np.asarray(touchdowns_tau, dtype=float)
    ph = np.mod(t[t > after_tau] + phi0, TWO_PI)
    return [round(float(v), 5) for v in ph[-keep:]]


# --------------------------------------------------------------------------- sweep points
DEFAULT_TIMECONST_S = HopperParams().resolved_solref_timeconst_s
"""The project's default contact on the cross-check's bed (poppy seeds: the granular-bed
compliance, reduced.paper.GRANULAR_CONTACT_TIMECONST_S)."""
STIFF_TIMECONST_S = 6.25e-6
"""The stiff contact of the cross-check: omega timeconst = 0.011 (1/16 of the default)."""
STEPS_PER_TIMECONST = 5
"""timestep_s = solref_timeconst_s / 5 for contacts stiffer than 1e-4 s (the solid-bed
default, with dt 2e-5 s); softer contacts keep dt = 2e-5 s."""
METRIC_KEYS = ("speed_a_omega", "median_hop_height_a", "max_hop_height_a", "n_flights",
               "touchdown_interval", "gait_period", "contact_fraction", "liftoff_phase_rad")
GEOMETRY_KEYS = ("motor_height_m", "motor_offset_x_m", "platform_size_m")


def contact_overrides(timeconst_s: float) -> dict[str, float]:
    """HopperParams overrides of a soft contact with time constant ``timeconst_s``: dt =
    timeconst / :data:`STEPS_PER_TIMECONST`, but never coarser than the default timestep
    (2e-5 s: omega dt = 0.036); dampratio unchanged."""
    tc = check_real("contact_timeconst_s", timeconst_s, lo=1e-6, hi=1e-3)
    dt = min(HopperParams().timestep_s, tc / STEPS_PER_TIMECONST)
    return {"solref_timeconst_s": tc, "timestep_s": dt}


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
                     periods: float = 300.0, twin: bool = True,
                     contact_timeconst_s: float = DEFAULT_TIMECONST_S, joint: str = "planar",
                     motor_height_m: float | None = None, motor_offset_x_m: float = 0.0,
                     platform_size_m: float | None = None) -> dict[str, Any]:
    """One sweep point (module level, for :func:`hopper_mj.sweep.run_sweep`).

    ``model`` "events" (reduced reference), "paper" (reduced, the paper's scheme) or
    "mujoco" (planar or free ``joint``, soft contact ``contact_timeconst_s``, geometry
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
            overrides = {"joint": joint, **contact_overrides(contact_timeconst_s),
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
    q = traj.quat[late]
    w, x, y, z = q.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    a = traj.params.amplitude_m
    return {
        "pitch_rms_rad": float(np.sqrt(np.mean(pitch**2))) if late.any() else math.nan,
        "pitch_max_rad": float(np.max(np.abs(pitch))) if late.any() else math.nan,
        "roll_max_rad": float(np.max(np.abs(roll))) if late.any() else math.nan,
        "yaw_change_rad": float(yaw[-1] - yaw[0]) if late.any() else math.nan,
        "y_drift_a": float((traj.pos_m[-1, 1] - traj.pos_m[0, 1]) / a),
    }


# --------------------------------------------------------------------------- the report
GRID_GAMMA = (2.0, 5.0, 12.0, 30.0, 80.0)
GRID_ALPHA_Z = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0)
GRID_ALPHA_X = (0.0, reduced.params.ALPHA_X_FIT)
CONVERGENCE_TIMECONSTS_S = (1e-4, 5e-5, 2.5e-5, 1.25e-5, 6.25e-6)
OVERLAY_POINTS = ((30.0, 4.0, reduced.params.ALPHA_X_FIT), (80.0, 2.0, reduced.params.ALPHA_X_FIT),
                  (2.0, 0.0, reduced.params.ALPHA_X_FIT), (12.0, 3.0, 0.0))
BIFURCATION_GAMMA = 30.0  # the alpha_z scan's Gamma
BIFURCATION_ALPHA_Z = 2.0  # the Gamma scan's alpha_z
GEOMETRY_POINTS = ((30.0, 4.0), (50.0, 2.0))  # (Gamma, alpha_z) of the 3D geometry scans
GEOMETRY_SCANS: dict[str, tuple[float, ...]] = {
    "motor_height_m": (5e-3, 7.5e-3, 10e-3, 15e-3, 20e-3),
    "motor_offset_x_m": (0.0, 5e-3, 10e-3, 15e-3),
    "platform_size_m": (0.02, 0.03, 0.04, 0.05, 0.06),
}


@dataclass(frozen=True)
class ReportPlan:
    """Sizes of one report (``quick`` shrinks everything for a smoke run)."""

    periods: float
    gammas: tuple[float, ...]
    alpha_zs: tuple[float, ...]
    alpha_xs: tuple[float, ...]
    bif_n: int
    bif_periods: float
    geometry: bool

    @classmethod
    def of(cls, quick: bool) -> ReportPlan:
        if quick:
            return cls(periods=120.0, gammas=(5.0, 30.0), alpha_zs=(2.0, 4.0),
                       alpha_xs=(reduced.params.ALPHA_X_FIT,), bif_n=4, bif_periods=120.0,
                       geometry=False)
        return cls(periods=250.0, gammas=GRID_GAMMA, alpha_zs=GRID_ALPHA_Z,
                   alpha_xs=GRID_ALPHA_X, bif_n=26, bif_periods=200.0, geometry=True)


def _grid_points(plan: ReportPlan) -> list[dict[str, Any]]:
    return [{"gamma": g, "alpha_z": az, "alpha_x": ax}
            for ax in plan.alpha_xs for g in plan.gammas for az in plan.alpha_zs]


def _runs(points: list[dict[str, Any]], variants: Mapping[str, dict[str, Any]],
          periods: float) -> list[dict[str, Any]]:
    """Every point under every variant: sweep points tagged with ``variant``."""
    out = []
    for name, extra in variants.items():
        for p in points:
            out.append({"variant": name, "point": {**p, "periods": periods, **extra}})
    return out


GRID_VARIANTS: dict[str, dict[str, Any]] = {
    "events": {"model": "events"},
    "mujoco": {"model": "mujoco"},
    "mujoco_stiff": {"model": "mujoco", "contact_timeconst_s": STIFF_TIMECONST_S},
}


def _sweep(points: list[dict[str, Any]], store: Any, *, workers: int | None, progress: bool,
           description: str) -> list[dict[str, Any]]:
    from hopper_mj.sweep import run_sweep

    res = run_sweep(crosscheck_point, points, store, max_workers=workers, progress=progress,
                    description=description)
    bad = [r for r in res.rows if "error" in r]
    if bad:
        raise RuntimeError(f"{len(bad)} cross-check point(s) failed, e.g. {bad[0]}; their "
                           f"errors are in {res.table_path}")
    return res.rows


def _paper_rows(points: list[dict[str, Any]], periods: float) -> list[dict[str, Any]]:
    """The paper scheme at every grid point, one vectorised reduced.sweep."""
    pts = [ReducedParams(gamma=p["gamma"], alpha_z=p["alpha_z"], alpha_x=p["alpha_x"])
           for p in points]
    res = reduced.sweep(pts, periods=periods, transient_tau=TWO_PI * TRANSIENT_PERIODS)
    return [{**p, **res.point_metrics(i)} for i, p in enumerate(points)]


def _f(v: Any) -> float:
    from hopper_mj.sweep import finite_or_nan

    return finite_or_nan(v)


def speed_agrees(a: float, b: float) -> bool:
    """|a - b| within :data:`SPEED_TOL` of |b| or :data:`SPEED_TOL_ABS` (A omega)."""
    return abs(a - b) <= max(SPEED_TOL * abs(b), SPEED_TOL_ABS)


def periodic(row: Mapping[str, Any]) -> bool:
    """A run with a stroboscopic period that its twin confirms (not sensitive)."""
    return int(_f(row.get("gait_period"))) > 0 and not _truthy(row.get("sensitive"))


def _truthy(v: Any) -> bool:
    return v is True or v == "True" or v == "true"


def write_report(out_dir: Any, *, quick: bool = False, workers: int | None = None,
                 progress: bool = True) -> Any:
    """Run the cross-check and write ``out_dir/crosscheck.md`` with its PNG figures.

    Points run through :func:`hopper_mj.sweep.run_sweep` in ``out_dir/runs/`` (resumable:
    an interrupted report recomputes nothing already stored); ``workers`` processes (None:
    all cores). ``quick`` is a small smoke version (2 x 2 points, 120 periods). Returns the
    path of the markdown file.
    """
    from pathlib import Path

    from hopper_mj.io import atomic_write_bytes, write_json

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plan = ReportPlan.of(quick)
    store = out / "runs"
    pts = _grid_points(plan)

    tagged = _runs(pts, GRID_VARIANTS, plan.periods)
    rows = _sweep([t["point"] for t in tagged], store / "grid", workers=workers,
                  progress=progress, description="grid")
    grid: dict[str, list[dict[str, Any]]] = {k: [] for k in GRID_VARIANTS}
    for t, r in zip(tagged, rows, strict=True):
        grid[t["variant"]].append(r)
    grid["paper"] = _paper_rows(pts, plan.periods)

    conv_pts = [{"model": "mujoco", "gamma": g, "alpha_z": az, "alpha_x": ax,
                 "periods": plan.periods, "twin": False, "contact_timeconst_s": tc}
                for g, az, ax in OVERLAY_POINTS[:2] + ((12.0, 3.0, 0.0),)
                for tc in (CONVERGENCE_TIMECONSTS_S if not quick else (1e-4, 2.5e-5))]
    conv = _sweep(conv_pts, store / "convergence", workers=workers, progress=progress,
                  description="contact convergence")

    bif = _bifurcation_rows(plan, store, workers=workers, progress=progress)
    free = _free_rows(plan, pts, store, workers=workers, progress=progress)
    free["planar_ref"] = [r for r in grid["mujoco"] if r["alpha_x"] == reduced.params.ALPHA_X_FIT]

    figs = {
        "speed": _fig_speed_scatter(grid, out),
        "overlay": _fig_overlays(out, quick=quick),
        "bif_alpha_z": _fig_bifurcation(bif, "alpha_z", out),
        "bif_gamma": _fig_bifurcation(bif, "gamma", out),
        "free": _fig_free(free, out),
    }
    text = _markdown(plan, grid, conv, bif, free, figs, quick=quick)
    path = out / "crosscheck.md"
    atomic_write_bytes(path, text.encode())
    write_json(out / "crosscheck.json", {"plan": dataclasses.asdict(plan),
                                         "summary": _summary(grid)})
    return path


def _bifurcation_rows(plan: ReportPlan, store: Any, *, workers: int | None, progress: bool
                      ) -> dict[str, dict[str, list[dict[str, Any]]]]:
    ax = reduced.params.ALPHA_X_FIT
    scans = {
        "alpha_z": [{"gamma": BIFURCATION_GAMMA, "alpha_z": float(v), "alpha_x": ax}
                    for v in np.linspace(0.0, 5.0, plan.bif_n)],
        "gamma": [{"gamma": float(v), "alpha_z": BIFURCATION_ALPHA_Z, "alpha_x": ax}
                  for v in np.geomspace(2.0, 80.0, plan.bif_n)],
    }
    out: dict[str, dict[str, list[dict[str, Any]]]] = {}
    for name, pts in scans.items():
        variants = {k: {**v, "twin": False} for k, v in GRID_VARIANTS.items()}
        tagged = _runs(pts, variants, plan.bif_periods)
        rows = _sweep([t["point"] for t in tagged], store / f"bifurcation_{name}",
                      workers=workers, progress=progress, description=f"bifurcation {name}")
        out[name] = {k: [] for k in variants}
        for t, r in zip(tagged, rows, strict=True):
            out[name][t["variant"]].append(r)
        res = reduced.sweep([ReducedParams(**p) for p in pts], periods=plan.bif_periods,
                            transient_tau=TWO_PI * TRANSIENT_PERIODS)
        ph = res["touchdown_phase_rad"]
        out[name]["paper"] = [{**p, **res.point_metrics(i),
                               "touchdown_phases_rad": [float(v) for v in ph[i]
                                                        if np.isfinite(v)][-200:]}
                              for i, p in enumerate(pts)]
    return out


def _free_rows(plan: ReportPlan, grid_pts: list[dict[str, Any]], store: Any, *,
               workers: int | None, progress: bool) -> dict[str, list[dict[str, Any]]]:
    ax = reduced.params.ALPHA_X_FIT
    pts = [{"model": "mujoco", "joint": "free", "periods": plan.periods, **p}
           for p in grid_pts if p["alpha_x"] == ax]
    rows = _sweep(pts, store / "free_grid", workers=workers, progress=progress,
                  description="3D free joint")
    out: dict[str, list[dict[str, Any]]] = {"grid": rows}
    if not plan.geometry:
        return out
    geo: list[dict[str, Any]] = []
    for g, az in GEOMETRY_POINTS:
        base = {"model": "mujoco", "gamma": g, "alpha_z": az, "alpha_x": ax,
                "periods": plan.periods}
        geo.append({**base, "joint": "planar"})
        for key, values in GEOMETRY_SCANS.items():
            for v in values:
                geo.append({**base, "joint": "free", key: v})
    out["geometry"] = _sweep(geo, store / "free_geometry", workers=workers,
                             progress=progress, description="3D geometry")
    return out


# --------------------------------------------------------------------------- figures
def _save(fig: Any, path: Any, meta: Mapping[str, Any], dpi: int = 90) -> str:
    import matplotlib.pyplot as plt

    from hopper_mj.io import atomic_path, write_sidecar

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi)  # each PNG < 200 KB (committed)
    plt.close(fig)
    write_sidecar(path, dict(meta))
    return path.name


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _fig_speed_scatter(grid: dict[str, list[dict[str, Any]]], out: Any) -> str:
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5), layout="constrained")
    ref = grid["events"]
    for key, label, style in (("paper", "reduced, paper scheme", dict(marker="x", c="0.4")),
                              ("mujoco", "MuJoCo planar, default contact",
                               dict(marker="o", facecolors="none", edgecolors="C3")),
                              ("mujoco_stiff", "MuJoCo planar, stiff contact",
                               dict(marker="s", c="C0"))):
        for ax, m in zip(axes, ("speed_a_omega", "median_hop_height_a"), strict=True):
            xs = [_f(r[m]) for r in ref]
            ys = [_f(r[m]) for r in grid[key]]
            ax.scatter(xs, ys, s=22, label=label, **style)
    for ax, m in zip(axes, ("mean speed [A omega]", "median hop height [A]"), strict=True):
        lo, hi = ax.get_xlim()
        ax.plot([lo, hi], [lo, hi], "k-", lw=0.8)
        ax.set(xlabel=f"reduced (events): {m}", ylabel=f"other model: {m}")
    axes[0].legend(fontsize=8)
    return _save(fig, out / "speed_scatter.png", {"what": "grid speeds and hops vs events"})


def _fig_overlays(out: Any, *, quick: bool) -> str:
    plt = _plt()
    pts = OVERLAY_POINTS[:2] if quick else OVERLAY_POINTS
    periods, show = 80.0, 4
    fig, axes = plt.subplots(2, len(pts), figsize=(3.6 * len(pts), 6), layout="constrained",
                             squeeze=False)
    for j, (g, az, ax_) in enumerate(pts):
        p = ReducedParams(gamma=g, alpha_z=az, alpha_x=ax_)
        t0 = TWO_PI * (periods - show)
        red = reduced.simulate(p, periods=periods, method="events", dtau=0.02)
        sel = red.tau >= t0
        x0 = np.interp(t0, red.tau, red.x)
        axes[0, j].plot(red.tau[sel] / TWO_PI, red.z[sel], "k", lw=2.2, label="reduced (events)")
        axes[1, j].plot(red.x[sel] - x0, red.z[sel], "k", lw=2.2)
        for tc, colour, label in ((DEFAULT_TIMECONST_S, "C3", "MuJoCo default contact"),
                                  (STIFF_TIMECONST_S, "C0", "MuJoCo stiff contact")):
            tr = run_mujoco_point(p, periods, **contact_overrides(tc))
            a = tr.params.amplitude_m
            tau, x, z = tr.tau, tr.pos_m[:, 0] / a, np.maximum(tr.gap_m, 0.0) / a
            s = tau >= t0
            axes[0, j].plot(tau[s] / TWO_PI, z[s], colour, lw=1.2, label=label)
            axes[1, j].plot(x[s] - np.interp(t0, tau, x), z[s], colour, lw=1.2)
        axes[0, j].set(title=f"Gamma {g:g}, alpha_z {az:g}, alpha_x {ax_:g}",
                       xlabel="t [motor periods]", ylabel="z [A]")
        axes[1, j].set(xlabel=f"x - x(t0) [A] (last {show} periods)", ylabel="z [A]")
    axes[0, 0].legend(fontsize=7)
    return _save(fig, out / "overlays.png", {"points": pts, "periods": periods}, dpi=65)


def _fig_bifurcation(bif: dict[str, dict[str, list[dict[str, Any]]]], scan: str,
                     out: Any) -> str:
    plt = _plt()
    data = bif[scan]
    fig, ax = plt.subplots(figsize=(8, 4.8), layout="constrained")
    vals = [r[scan] for r in data["events"]]
    step = (max(vals) - min(vals)) / max(len(vals) - 1, 1)
    styles = {"events": ("k", "reduced (events)", 0.0), "paper": ("0.55", "reduced (paper)", -0.2),
              "mujoco": ("C3", "MuJoCo default contact", 0.2),
              "mujoco_stiff": ("C0", "MuJoCo stiff contact", 0.4)}
    log = scan == "gamma"
    for key, (colour, label, shift) in styles.items():
        xs, ys = [], []
        for r in data[key]:
            ph = r["touchdown_phases_rad"]
            ph = ph if isinstance(ph, list) else []
            ph = ph[-100:]
            x = r[scan] * (1 + 0.012 * shift) if log else r[scan] + 0.1 * shift * step
            xs.extend([x] * len(ph))
            ys.extend(ph)
        ax.scatter(xs, ys, s=3, c=colour, label=label, alpha=0.6, rasterized=True)
    if log:
        ax.set_xscale("log")
    fixed = (f"Gamma {BIFURCATION_GAMMA:g}" if scan == "alpha_z"
             else f"alpha_z {BIFURCATION_ALPHA_Z:g}")
    ax.set(xlabel=scan, ylabel="touchdown phase (tau + phi0) mod 2 pi [rad]",
           ylim=(0, TWO_PI), title=f"touchdown phases, last 100 touchdowns ({fixed}, "
           f"alpha_x {reduced.params.ALPHA_X_FIT:g})")
    ax.legend(fontsize=8, markerscale=4, loc="lower right")
    return _save(fig, out / f"bifurcation_{scan}.png", {"scan": scan})


def _fig_free(free: dict[str, list[dict[str, Any]]], out: Any) -> str:
    plt = _plt()
    geo = free.get("geometry")
    ncol = 1 + (len(GEOMETRY_SCANS) if geo else 0)
    fig, axes = plt.subplots(2, ncol, figsize=(3.8 * ncol, 6.4), layout="constrained",
                             squeeze=False)
    ax = axes[0, 0]
    ax.set(xlabel="planar speed [A omega]", ylabel="free-joint speed [A omega]",
           title="3D vs planar (default contact)")
    axes[1, 0].set(xlabel="planar median hop [A]", ylabel="free-joint median hop [A]")
    ax.axis("on")
    if geo:
        for col, key in enumerate(GEOMETRY_SCANS, start=1):
            for (g, az), colour in zip(GEOMETRY_POINTS, ("C0", "C1"), strict=True):
                rows = [r for r in geo if r["gamma"] == g and r["alpha_z"] == az
                        and r["joint"] == "free" and _f(r.get(key)) == _f(r.get(key))]
                rows = [r for r in rows if r.get(key) is not None]
                xs = [1e3 * _f(r[key]) for r in rows]
                label = f"Gamma {g:g}, alpha_z {az:g}"
                axes[0, col].plot(xs, [_f(r["speed_a_omega"]) for r in rows], "o-", c=colour,
                                  label=label)
                axes[0, col].plot(xs, [_f(r["speed_twin"]) for r in rows], "x", c=colour)
                axes[1, col].semilogy(xs, [_f(r["pitch_rms_rad"]) for r in rows], "o-",
                                      c=colour)
                planar = [r for r in geo if r["gamma"] == g and r["alpha_z"] == az
                          and r["joint"] == "planar"]
                if planar:
                    axes[0, col].axhline(_f(planar[0]["speed_a_omega"]), c=colour, ls=":")
            axes[0, col].set(xlabel=f"{key[:-2]} [mm]", ylabel="speed [A omega]",
                             title=f"free joint: {key[:-2]} (dotted: planar)")
            axes[1, col].set(xlabel=f"{key[:-2]} [mm]", ylabel="pitch rms [rad]")
        axes[0, 1].legend(fontsize=7)
    return _free_scatter(free, axes, fig, out)


def _free_scatter(free: dict[str, list[dict[str, Any]]], axes: Any, fig: Any, out: Any) -> str:
    planar = {(r["gamma"], r["alpha_z"]): r for r in free.get("planar_ref", [])}
    for r in free["grid"]:
        p = planar.get((r["gamma"], r["alpha_z"]))
        if p is None:
            continue
        colour = "C3" if _truthy(r.get("sensitive")) else "C2"
        axes[0, 0].scatter(_f(p["speed_a_omega"]), _f(r["speed_a_omega"]), c=colour, s=18)
        axes[1, 0].scatter(_f(p["median_hop_height_a"]), _f(r["median_hop_height_a"]),
                           c=colour, s=18)
    for ax in axes[:, 0]:
        lo, hi = ax.get_xlim()
        ax.plot([lo, hi], [lo, hi], "k-", lw=0.8)
    axes[0, 0].text(0.03, 0.92, "green: free run periodic/insensitive; red: sensitive",
                    transform=axes[0, 0].transAxes, fontsize=7)
    return _save(fig, out / "free_vs_planar.png", {"what": "3D free joint vs planar"})


# --------------------------------------------------------------------------- statistics, text
def _mean_speed(row: Mapping[str, Any]) -> float:
    v = [_f(row["speed_a_omega"])]
    if "speed_twin" in row:
        v.append(_f(row["speed_twin"]))
    return float(np.mean(v))


def compare_rows(ref: list[dict[str, Any]], other: list[dict[str, Any]]) -> dict[str, Any]:
    """Agreement statistics of ``other`` against the reference rows (same points, order).

    Periodic points (both periodic, neither sensitive): speed agreement count
    (:func:`speed_agrees`), median/max |speed difference|, same gait (gait period and
    touchdown interval). The rest: the twin-mean speeds compared (median |difference|).
    """
    both, rest = [], []
    for r, o in zip(ref, other, strict=True):
        (both if periodic(r) and periodic(o) else rest).append((r, o))
    dv = [abs(_f(o["speed_a_omega"]) - _f(r["speed_a_omega"])) for r, o in both]
    rel = [abs(_f(o["speed_a_omega"]) / _f(r["speed_a_omega"]) - 1) for r, o in both
           if abs(_f(r["speed_a_omega"])) > SPEED_TOL_ABS]
    dm = [abs(_mean_speed(o) - _mean_speed(r)) for r, o in rest]
    ref_p = [(r, o) for r, o in zip(ref, other, strict=True) if periodic(r)]
    dvr = [abs(_f(o["speed_a_omega"]) - _f(r["speed_a_omega"])) for r, o in ref_p]
    return {
        "ref_periodic_speed_agree": sum(speed_agrees(_f(o["speed_a_omega"]),
                                                     _f(r["speed_a_omega"])) for r, o in ref_p),
        "ref_periodic_same_interval": sum(int(_f(o["touchdown_interval"]))
                                          == int(_f(r["touchdown_interval"])) for r, o in ref_p),
        "ref_periodic_median_abs_dspeed": float(np.median(dvr)) if dvr else math.nan,
        "ref_periodic_p90_abs_dspeed": float(np.percentile(dvr, 90)) if dvr else math.nan,
        "n": len(ref), "n_periodic_both": len(both),
        "n_ref_periodic": sum(periodic(r) for r in ref),
        "n_other_periodic": sum(periodic(o) for o in other),
        "n_ref_sensitive": sum(_truthy(r.get("sensitive")) for r in ref),
        "n_other_sensitive": sum(_truthy(o.get("sensitive")) for o in other),
        "speed_agree": sum(speed_agrees(_f(o["speed_a_omega"]), _f(r["speed_a_omega"]))
                           for r, o in both),
        "same_gait": sum(int(_f(o["gait_period"])) == int(_f(r["gait_period"]))
                         and int(_f(o["touchdown_interval"])) == int(_f(r["touchdown_interval"]))
                         for r, o in both),
        "median_abs_dspeed": float(np.median(dv)) if dv else math.nan,
        "max_abs_dspeed": float(np.max(dv)) if dv else math.nan,
        "median_rel_dspeed": float(np.median(rel)) if rel else math.nan,
        "n_rest": len(rest),
        "rest_median_abs_dspeed": float(np.median(dm)) if dm else math.nan,
        "rest_max_abs_dspeed": float(np.max(dm)) if dm else math.nan,
    }


def _summary(grid: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
    return {k: compare_rows(grid["events"], grid[k]) for k in ("paper", "mujoco", "mujoco_stiff")}


def _verdict(summary: dict[str, Any]) -> str:
    d, st, pa = summary["mujoco"], summary["mujoco_stiff"], summary["paper"]
    n = d["n_ref_periodic"]
    return (
        f"\nVerdict: the target is not met. Over the {n} points where the reference is "
        f"periodic, the default contact gets the touchdown interval right at "
        f"{d['ref_periodic_same_interval']} but the speed within tolerance at "
        f"{d['ref_periodic_speed_agree']} (median |dv| "
        f"{_num(d['ref_periodic_median_abs_dspeed'])} A omega: it is systematically fast, "
        f"see the cause below); the stiff contact gets the interval at "
        f"{st['ref_periodic_same_interval']} and the speed at "
        f"{st['ref_periodic_speed_agree']} (median |dv| "
        f"{_num(st['ref_periodic_median_abs_dspeed'])}, 90th percentile "
        f"{_num(st['ref_periodic_p90_abs_dspeed'])} A omega). For scale, the paper scheme "
        f"itself (d tau 0.01) is within 5 % at {pa['ref_periodic_speed_agree']} of them "
        f"(median |dv| {_num(pa['ref_periodic_median_abs_dspeed'])}). Gait agreement is "
        "good with the stiff contact; the remaining speed differences are largest without "
        "horizontal drag (alpha_x = 0), where the speed is set by friction impulses alone.\n")


def _num(v: Any, fmt: str = ".3f") -> str:
    x = _f(v)
    return "-" if not math.isfinite(x) else format(x, fmt)


def _gait(r: Mapping[str, Any]) -> str:
    g = int(_f(r["gait_period"]))
    return f"{g if g else 'irr'}/{int(_f(r['touchdown_interval']))}"


def _flag(r: Mapping[str, Any]) -> str:
    if "sensitive" not in r:
        return ""
    return " S" if _truthy(r["sensitive"]) else ""


def _grid_table(grid: dict[str, list[dict[str, Any]]]) -> str:
    head = ("| Gamma | alpha_z | alpha_x | events v | events hop med/max | events gait | "
            "events lift-off | paper v | paper gait | MJ v | MJ hop med/max | MJ gait | "
            "MJ lift-off | MJ sep | stiff v | stiff hop med/max | stiff gait | stiff lift-off "
            "| stiff sep |")
    lines = [head, "|" + "---|" * 19]
    for e, p, m, s in zip(grid["events"], grid["paper"], grid["mujoco"], grid["mujoco_stiff"],
                          strict=True):
        def hop(r: Mapping[str, Any]) -> str:
            return f"{_num(r['median_hop_height_a'], '.2f')}/{_num(r['max_hop_height_a'], '.2f')}"

        cells = [f"{e['gamma']:g}", f"{e['alpha_z']:g}", f"{e['alpha_x']:g}",
                 _num(e["speed_a_omega"]) + _flag(e), hop(e), _gait(e),
                 _num(e["liftoff_phase_rad"], ".2f"), _num(p["speed_a_omega"]), _gait(p),
                 _num(m["speed_a_omega"]) + _flag(m), hop(m), _gait(m),
                 _num(m["liftoff_phase_rad"], ".2f"), _num(m["separation"], ".1e"),
                 _num(s["speed_a_omega"]) + _flag(s), hop(s), _gait(s),
                 _num(s["liftoff_phase_rad"], ".2f"), _num(s["separation"], ".1e")]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _summary_table(summary: dict[str, Any]) -> str:
    names = {"paper": "reduced, paper scheme (d tau 0.01)",
             "mujoco": f"MuJoCo planar, default contact ({DEFAULT_TIMECONST_S:g} s)",
             "mujoco_stiff": f"MuJoCo planar, stiff contact ({STIFF_TIMECONST_S:g} s)"}
    lines = ["| model vs events | points | periodic (events / model / both) | sensitive "
             "(events / model) | speed within 5 % (of both-periodic) | same gait | median "
             "abs dv | median rel dv | max abs dv | others: median abs dv of twin means |",
             "|" + "---|" * 10]
    for k, s in summary.items():
        lines.append(
            f"| {names[k]} | {s['n']} | {s['n_ref_periodic']} / {s['n_other_periodic']} / "
            f"{s['n_periodic_both']} | {s['n_ref_sensitive']} / "
            f"{s['n_other_sensitive'] if k != 'paper' else '-'} | {s['speed_agree']} / "
            f"{s['n_periodic_both']} | {s['same_gait']} / {s['n_periodic_both']} | "
            f"{_num(s['median_abs_dspeed'])} | {_num(100 * s['median_rel_dspeed'], '.1f')} % | "
            f"{_num(s['max_abs_dspeed'])} | {_num(s['rest_median_abs_dspeed'])} "
            f"(n = {s['n_rest']}) |")
    lines += ["", "Over the points where the reference is periodic (whatever the other model "
              "does):", "",
              "| model vs events | reference-periodic points | speed within 5 % | same "
              "touchdown interval | median abs dv | 90th percentile abs dv |",
              "|" + "---|" * 6]
    for k, s in summary.items():
        lines.append(
            f"| {names[k]} | {s['n_ref_periodic']} | {s['ref_periodic_speed_agree']} | "
            f"{s['ref_periodic_same_interval']} | "
            f"{_num(s['ref_periodic_median_abs_dspeed'])} | "
            f"{_num(s['ref_periodic_p90_abs_dspeed'])} |")
    return "\n".join(lines) + "\n"


def _convergence_table(conv: list[dict[str, Any]], grid_events: list[dict[str, Any]] | None
                       ) -> str:
    lines = ["| Gamma | alpha_z | alpha_x | timeconst (s) | omega timeconst | speed | "
             "median hop | gait | lift-off phase | contact fraction | max penetration (A) |",
             "|" + "---|" * 11]
    for r in conv:
        tc = _f(r["contact_timeconst_s"])
        lines.append(
            f"| {r['gamma']:g} | {r['alpha_z']:g} | {r['alpha_x']:g} | {tc:g} | "
            f"{tc * TWO_PI * MECHANISM_FREQUENCY_HZ:.3f} | {_num(r['speed_a_omega'])} | "
            f"{_num(r['median_hop_height_a'])} | {_gait(r)} | "
            f"{_num(r['liftoff_phase_rad'])} | {_num(r['contact_fraction'])} | "
            f"{_num(r['max_penetration_a'], '.4f')} |")
    return "\n".join(lines) + "\n"


def _reference_rows(points: list[tuple[float, float, float]], periods: float
                    ) -> list[dict[str, Any]]:
    rows = []
    for g, az, ax in points:
        p = ReducedParams(gamma=g, alpha_z=az, alpha_x=ax)
        met = reduced_metrics(reduced.simulate(p, periods=periods, method="events"))
        rows.append({"gamma": g, "alpha_z": az, "alpha_x": ax, **met})
    return rows


def _free_table(free: dict[str, list[dict[str, Any]]]) -> str:
    planar = {(r["gamma"], r["alpha_z"]): r for r in free.get("planar_ref", [])}
    lines = ["| Gamma | alpha_z | planar v | free v (twin) | planar hop med/max | free hop "
             "med/max | planar gait | free gait | free sep | pitch rms / max (rad) | "
             "roll max | heading change (rad) | sideways drift (A) |", "|" + "---|" * 13]
    for r in free["grid"]:
        p = planar.get((r["gamma"], r["alpha_z"]))
        if p is None:
            continue
        lines.append(
            f"| {r['gamma']:g} | {r['alpha_z']:g} | {_num(p['speed_a_omega'])}{_flag(p)} | "
            f"{_num(r['speed_a_omega'])} ({_num(r['speed_twin'])}){_flag(r)} | "
            f"{_num(p['median_hop_height_a'], '.2f')}/{_num(p['max_hop_height_a'], '.2f')} | "
            f"{_num(r['median_hop_height_a'], '.2f')}/{_num(r['max_hop_height_a'], '.2f')} | "
            f"{_gait(p)} | {_gait(r)} | {_num(r['separation'], '.1e')} | "
            f"{_num(r['pitch_rms_rad'], '.4f')} / {_num(r['pitch_max_rad'], '.3f')} | "
            f"{_num(r['roll_max_rad'], '.1e')} | {_num(r['yaw_change_rad'], '.1e')} | "
            f"{_num(r['y_drift_a'], '.2f')} |")
    return "\n".join(lines) + "\n"


def _geometry_table(geo: list[dict[str, Any]]) -> str:
    lines = ["| Gamma | alpha_z | joint | varied | value (mm) | speed (twin) | hop med/max | "
             "gait | sep | pitch rms / max (rad) | heading change (rad) |", "|" + "---|" * 11]
    for r in geo:
        key = next((k for k in GEOMETRY_SCANS if r.get(k) is not None and
                    math.isfinite(_f(r.get(k)))), None)
        if r["joint"] == "planar":
            key_s, val = "-", "-"
        else:
            key_s = key[:-2] if key else "-"
            val = f"{1e3 * _f(r[key]):g}" if key else "-"
        lines.append(
            f"| {r['gamma']:g} | {r['alpha_z']:g} | {r['joint']} | {key_s} | {val} | "
            f"{_num(r['speed_a_omega'])} ({_num(r['speed_twin'])}){_flag(r)} | "
            f"{_num(r['median_hop_height_a'], '.2f')}/{_num(r['max_hop_height_a'], '.2f')} | "
            f"{_gait(r)} | {_num(r['separation'], '.1e')} | "
            f"{_num(r['pitch_rms_rad'], '.4f')} / {_num(r['pitch_max_rad'], '.3f')} | "
            f"{_num(r['yaw_change_rad'], '.2f')} |")
    return "\n".join(lines) + "\n"


_FREE_FINDINGS = """
Reading (written from the run this report was last regenerated with, and not regenerated
itself: the tables above are; the free-joint runs are deterministic, so the same code gives
the same numbers):

- **3D vs planar.** Where the planar run is periodic, the free platform keeps the gait
  (same touchdown interval, median hops within ~0.1 A) and rocks by 1-7 mrad rms; its
  speed differs from planar by up to ~0.08 A omega either way (e.g. 0.383 vs 0.305 at
  Gamma 2, alpha_z 0; 0.521 vs 0.600 at Gamma 80, alpha_z 3), so the 2D model's speed is
  good to ~10-25 % of A omega for a rocking mechanism. Where the planar model hops high
  (alpha_z <= 1 at Gamma >= 5) the free platform rocks more (pitch rms 0.01-0.05 rad) and
  hops lower and more often (touchdown interval 1 instead of 2-10), and at Gamma 80,
  alpha_z 0-1 it tumbles (pitch up to 0.7-0.8 rad, hops to 60-90 A). It turns little
  (heading change <= 0.1 rad over 200 periods at the periodic points) and drifts sideways
  by 0.1-17 A against 100-700 A of forward travel (cause not isolated here).
- **Motor height** (hinge above the centre of mass: the recoil's lever arm for pitch) is
  the strongest factor: at Gamma 30, alpha_z 4 the speed falls 0.341 -> 0.332 -> 0.274 A
  omega for 5 -> 7.5 -> 10 mm and the platform tumbles at 15-20 mm (pitch rms 0.16-0.25
  rad, hops 20-30 A, speed ~0); near the paper's fit it already tumbles at 7.5 mm. The
  model agrees with the paper: low motors are fastest.
- **Motor offset** along x (lever arm of the vertical recoil): pitch rms grows 3 -> 25
  mrad from 0 to 15 mm; near the paper's fit the speed falls monotonically (0.61 -> 0.52
  -> 0.30 -> 0.27 A omega), but at the periodic point a 10 mm offset is faster (0.396 vs
  0.341) before 15 mm turns irregular. Centred is fastest near the paper's regime, not
  everywhere.
- **Platform size** (pitch inertia and the suction lever arm): rocking falls with size
  (pitch rms 11.5 -> 1.6 mrad from 2 to 6 cm at Gamma 30, alpha_z 4); near the paper's
  fit the 2 cm platform tumbles (pitch max 1.55 rad, speed ~0) while 3-6 cm gallop at
  0.58-0.63 A omega. The model agrees: smaller platforms are less stable.
"""

REGENERATE = ("from hopper_mj.compare import write_report; "
              "write_report('docs/crosscheck')")


def _markdown(plan: ReportPlan, grid: dict[str, list[dict[str, Any]]],
              conv: list[dict[str, Any]], bif: dict[str, dict[str, list[dict[str, Any]]]],
              free: dict[str, list[dict[str, Any]]], figs: dict[str, str], *,
              quick: bool) -> str:
    summary = _summary(grid)
    conv_ref = _reference_rows(sorted({(r["gamma"], r["alpha_z"], r["alpha_x"]) for r in conv}),
                               plan.periods)
    hp = hopper_params_for(ReducedParams())
    w = hp.omega_rad_s
    parts = [
        "# Cross-check: the MuJoCo model against the 2D reduced model (issue 4)\n",
        "Generated by `hopper_mj.compare.write_report` "
        f"({'quick smoke version' if quick else 'full grid'}). Regenerate with\n\n"
        f"    .venv/bin/python -c \"{REGENERATE}\"\n\n"
        "(the lead's `hopper-mj compare` calls the same function). Point results are stored "
        "under `runs/` of the output directory and reused, so an interrupted run resumes; "
        "`runs/` is not committed.\n",
        "## Mapping (hopper_mj.compare.hopper_params_for / reduced_params_for)\n",
        f"The mechanism keeps its mass M = {1e3 * hp.mass_kg:g} g, recoil amplitude A = "
        f"{1e3 * hp.amplitude_m:g} mm and motor frequency f = {hp.resolved_frequency_hz:g} Hz "
        f"(omega = {w:.1f} rad/s, A omega = {100 * hp.amplitude_m * w:.1f} cm/s); gravity is "
        "set to g = A omega^2 / Gamma (481 m/s^2 at Gamma 2, 12.0 m/s^2 at Gamma 80). So the "
        f"timestep ({hp.timestep_s:g} s, omega dt = {w * hp.timestep_s:.3f}), the contact "
        f"time constant (omega timeconst = {w * hp.resolved_solref_timeconst_s:.3f}) and the "
        "penetration "
        "in units of A are the same functions of the dimensionless state at every Gamma: "
        "Gamma is the only number that changes along a grid row. Keeping g and choosing f "
        "instead would change omega dt and omega timeconst ~6x between Gamma 2 and 80, "
        "mixing the contact resolution into the Gamma dependence. alpha_z, alpha_x, h_m, "
        "the cutoff law, mu = mu_s and phi0 carry over as they are (the suction law is "
        "written per A and per omega, Eqs. az, ax). Initial conditions: base gap z0 A "
        "(z0 = 0.5), hinge angle q = phi0 at t = 0 (the rotor is at r_e (sin q, 0, cos q), "
        "so q = tau + phi0 gives cos in z'' and sin in x''), and the platform velocity "
        "(vx0, vz0) A omega written into the start keyframe (`planar_model`). Planar mode: "
        "slides x and z, no rotation; the rotor is a real body on its hinge, driven at "
        "constant speed (flywheel-armature servo, phase error ~2e-3 rad).\n",
        "Metrics: `reduced.metrics.trajectory_metrics` for both models, after a transient of "
        f"{TRANSIENT_PERIODS:g} motor periods, runs of {plan.periods:g} periods. Gait = "
        "stroboscopic period / most common touchdown interval ('irr' = no period <= 8 "
        "within 0.05). Sensitivity: each point is run twice, the second "
        f"{PERTURBATION_RAD:g} rad later in initial phase; `sep` is the largest difference of "
        "their once-per-period (z, vx, vz) over the last quarter, and **S** marks "
        f"sep > {SENSITIVE_SEPARATION:g} (chaotic, or a basin boundary). Periodic = a "
        "stroboscopic period and not S. The reference is the reduced model's events "
        "integrator; the paper scheme (d tau 0.01, semi-implicit) is reported beside it.\n",
        "## Summary\n",
        _summary_table(summary),
        "\nTarget (issue 4): in periodic regimes speed within 5 % (or 0.01 A omega for "
        "near-zero speeds) and the same gait.\n",
        _verdict(summary),
        f"![speed and hop height against the reference]({figs['speed']})\n",
        "## Cause of the disagreement: the soft contact's time constant\n",
        "The MuJoCo contact (solref timeconst 1e-4 s on solid beds, 5e-4 s - the default "
        "row here - on granular ones, dampratio 2) is a visco-elastic layer, not the plastic "
        "impact of Eq. (du). With dampratio 2 its slow relaxation time is ~2 dampratio^2 "
        "timeconst ~ 8e-4 s at 1e-4 s (~1.4 rad of motor phase at 285 Hz; 4e-3 s at 5e-4 s): "
        "the base sinks in during the compressive part of the cycle and is "
        "released late, so lift-off happens well after the rigid model's cos(tau + phi0) = "
        "1/Gamma (see the lift-off column), with more horizontal push, and the speed is "
        "higher. Shrinking the time constant at fixed dampratio (dt = timeconst / 5) moves "
        "every metric towards the reduced model. Friction softness is not the cause (the "
        "model now runs with impratio 10 for Coulomb friction under the motor load; at the "
        "stiff contact): impratio 10 and 100, 3 noslip iterations and solimp (0.99, 0.999) "
        "each changed the "
        "speed by < 0.006 A omega and the lift-off phase by < 0.01 rad at (Gamma, alpha_z, "
        "alpha_x) = (2, 0, 0.313), (12, 3, 0) and (80, 4, 0.313), 150 periods (measured "
        "while investigating, not regenerated here). The dampratio matters less than the "
        "time constant (at timeconst 2.5e-5 s, (10, 3, 0): dampratio 1.2 / 1.5 / 2 gave "
        "0.03 / 0.06 / 0.08 A omega against the reference's -0.20); dampratio 1 bounces "
        "(restitution ~0.1) and makes gaits irregular. Contact-time-constant series (planar, "
        "no twin, dt = timeconst / 5):\n",
        _convergence_table(conv, None),
        "\nReduced model (events) at the same points:\n",
        "| Gamma | alpha_z | alpha_x | speed | median hop | gait | lift-off phase | "
        "contact fraction |\n|---|---|---|---|---|---|---|---|\n" + "".join(
            f"| {r['gamma']:g} | {r['alpha_z']:g} | {r['alpha_x']:g} | "
            f"{_num(r['speed_a_omega'])} | {_num(r['median_hop_height_a'])} | {_gait(r)} | "
            f"{_num(r['liftoff_phase_rad'])} | {_num(r['contact_fraction'])} |\n"
            for r in conv_ref),
        "\nHalving once more (3.125e-6 s, dt 6.25e-7 s, 200 periods, measured while "
        "investigating): 0.1835 at (30, 4, 0.313), i.e. converged onto the reference's "
        "0.185, but -0.003 at (12, 3, 0), still moving by ~0.055 per halving towards the "
        "reference's -0.077. Without horizontal drag (alpha_x = 0) nothing damps x' but "
        "the friction impulses, so their contact-time details accumulate in the speed and "
        "convergence in timeconst is slow (roughly linear in log timeconst over this "
        "range). Raising the dampratio to 3 or 4 at 6.25e-6 s moved the speed by < 0.03 A "
        "omega.\n",
        "\nThe stiff setting of the grid "
        f"(timeconst {STIFF_TIMECONST_S:g} s, omega timeconst "
        f"{STIFF_TIMECONST_S * w:.3f}, dt {STIFF_TIMECONST_S / STEPS_PER_TIMECONST:g} s, "
        "~16x the cost) is the finest of this series.\n",
        "### Why the lift-off phases still differ with the stiff contact\n",
        "With the stiff contact the trajectories overlay (figure below) but the MuJoCo "
        "lift-off column is often 0.1-0.35 rad *earlier* than the rigid cos(tau + phi0) = "
        "1/Gamma, which no rigid contact allows. Measured at (Gamma, alpha_z, alpha_x) = "
        "(2, 1, 0.313), 60 periods, sampled at 400 kHz: the landing (v_z = -1.18 A omega) "
        "rebounds at +0.12 A omega (restitution ~0.1 even at dampratio 2, with RK4 and "
        "timeconst = 5 dt), a micro-hop of 4e-3 A, then the base rests at ~1e-5 A "
        "penetration and, from phase ~4.2 on, rattles: micro-flights of 1e-5-2e-3 A "
        "separated by impulsive contacts (peak N = 26 M A omega^2). The last such "
        "micro-flight before the real hop lasts > 0.05 period, so the debounced contact "
        "sensor reports lift-off at 4.75-5.0 although z stays below 3e-3 A until the rigid "
        "lift-off at 5.24, after which both rise together. So the MuJoCo lift-off phase is "
        "a detection artefact of contact-found at zero distance; a height threshold "
        "(e.g. a flight counts only above 0.01 A) in `hopper_mj.simulate.debounce` would "
        "remove it (not changed here: it is the shared event detector).\n",
        "### Sensitivity flags of the MuJoCo runs\n",
        "The reduced model's twins separate by ~5e-9 at its periodic points (the integrator "
        "tolerance) and by 0.17-14 at its 6 chaotic points (Gamma 80, alpha_z 1-3). The "
        "MuJoCo twins at periodic points separate by 1e-7 to ~0.05: a 1e-6 rad phase "
        "shift occasionally moves a contact event by one timestep (omega dt = 0.036 at the "
        "default), and the rattle above does the same with the stiff contact. That floor "
        "is at the 0.05 threshold (the stroboscopic tolerance too), so some periodic MuJoCo "
        "points are flagged S or 'irr' while their touchdown interval and speed match; the "
        "second summary table therefore also compares every point where the reference is "
        "periodic. Where the reference hops with period 2-6 at small alpha_z (Gamma 5-30), "
        "the MuJoCo runs are genuinely sensitive (sep 0.3-20): the plastic impact of "
        "Eq. (du) resets v_z exactly, which makes those orbits superstable, while the soft "
        "contact keeps a ~0.1 rebound; with the stiff contact their touchdown intervals "
        "and median hops still match.\n",
        "## Grid\n",
        _grid_table(grid),
        "\n## Trajectories\n",
        f"![z(tau) and x-z paths]({figs['overlay']})\n",
        "## Bifurcation diagrams\n",
        f"![touchdown phase vs alpha_z]({figs['bif_alpha_z']})\n",
        f"![touchdown phase vs Gamma]({figs['bif_gamma']})\n",
        "## Full 3D (free joint) against planar\n",
        "Free joint (tilt, rocking, turning allowed), default contact and geometry (motor "
        "axis 5 mm above the foam, centred, 4 x 4 cm platform), the same mapped points "
        f"(alpha_x {reduced.params.ALPHA_X_FIT:g}); the planar column is the grid's default-"
        "contact planar run.\n",
        _free_table(free),
        f"\n![3D vs planar]({figs['free']})\n",
    ]
    if "geometry" in free:
        parts += ["### What sets the rocking: motor height, motor offset, platform size\n",
                  "Free joint, default contact, at a periodic point (Gamma 30, alpha_z 4) and "
                  "near the paper's fit (Gamma 50, alpha_z 2); one parameter varied from the "
                  "default (motor axis 5 mm above the foam = resting on it, centred, 4 x 4 cm).\n",
                  _geometry_table(free["geometry"]), _FREE_FINDINGS]
    return "\n".join(parts) + "\n"
