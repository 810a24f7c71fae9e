"""The cross-check report: run the grid, the contact series, the bifurcation scans, the
overlays and the free-joint comparison as resumable sweeps, then write ``crosscheck.md``
(tables, figures and verdicts computed from the stored rows; nothing hand-written) and
``crosscheck.json``. The reading of it is docs/crosscheck/README.md.

    hopper-mj compare --out docs/crosscheck [--quick]
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

import reduced
from hopper_mj.experiments.crosscheck import diagnosis, figures, tables
from hopper_mj.experiments.crosscheck.design import (
    BIFURCATION_ALPHA_Z,
    BIFURCATION_GAMMA,
    CONVERGENCE_TIMECONSTS_S,
    DT_CONVERGENCE_CONTACTS,
    DT_CONVERGENCE_POINTS,
    DT_CONVERGENCE_STEPS_PER_PERIOD,
    GEOMETRY_POINTS,
    GEOMETRY_SCANS,
    GRID_VARIANTS,
    OVERLAY_PERIODS,
    OVERLAY_POINTS,
    ReportPlan,
)
from hopper_mj.experiments.crosscheck.mapping import (
    MECHANISM_FREQUENCY_HZ,
    TWO_PI,
    hopper_params_for,
)
from hopper_mj.experiments.crosscheck.points import (
    DEFAULT_TIMECONST_S,
    PERTURBATION_RAD,
    RIGID_STEPS_PER_PERIOD,
    SENSITIVE_SEPARATION,
    STEPS_PER_TIMECONST,
    TRANSIENT_PERIODS,
    contact_overrides,
    crosscheck_point,
    overlay_point,
)
from hopper_mj.experiments.crosscheck.stats import (
    SPEED_TOL,
    SPEED_TOL_ABS,
    summary,
    timestep_series,
    verdict,
)
from hopper_mj.experiments.sweep import run_sweep
from hopper_mj.io import atomic_write_bytes, write_json
from reduced import ReducedParams
from reduced.params import ALPHA_X_FIT

REGENERATE = "hopper-mj compare --out docs/crosscheck"
CONVERGENCE_POINTS = OVERLAY_POINTS[:2] + ((12.0, 3.0, 0.0),)
"""(Gamma, alpha_z, alpha_x) of the contact time-constant series."""
OVERLAY_CONTACTS = {"MuJoCo soft contact": "soft", "MuJoCo rigid contact": "rigid"}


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


def _sweep(points: list[dict[str, Any]], store: Path, *, workers: int | None, progress: bool,
           description: str, fn: Callable[..., Any] = crosscheck_point) -> list[dict[str, Any]]:
    res = run_sweep(fn, points, store, max_workers=workers, progress=progress,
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


def runs_dir(out_dir: str | Path, quick: bool = False) -> Path:
    """Where the report's sweeps are stored: ``runs/`` (full), ``runs/quick/`` (quick), so
    the two plans' different points never meet in one store."""
    runs = Path(out_dir) / "runs"
    return runs / "quick" if quick else runs


def write_report(out_dir: str | Path, *, quick: bool = False, workers: int | None = None,
                 progress: bool = True) -> Path:
    """Run the cross-check and write ``out_dir/crosscheck.md`` with its PNG figures.

    Points run through :func:`hopper_mj.experiments.sweep.run_sweep` in :func:`runs_dir`
    (resumable: an interrupted report recomputes nothing already stored); ``workers``
    processes (None: all cores). ``quick`` is a small smoke version (2 x 2 points, 120
    periods). Returns the path of the markdown file.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plan = ReportPlan.of(quick)
    store = runs_dir(out, quick)
    pts = _grid_points(plan)
    sweep_opts: dict[str, Any] = {"workers": workers, "progress": progress}

    tagged = _runs(pts, GRID_VARIANTS, plan.periods)
    rows = _sweep([t["point"] for t in tagged], store / "grid", description="grid",
                  **sweep_opts)
    grid: dict[str, list[dict[str, Any]]] = {k: [] for k in GRID_VARIANTS}
    for t, r in zip(tagged, rows, strict=True):
        grid[t["variant"]].append(r)
    grid["paper"] = _paper_rows(pts, plan.periods)

    timeconsts = CONVERGENCE_TIMECONSTS_S if not quick else (1e-4, 2.5e-5)
    conv = _sweep([{"model": "mujoco", "gamma": g, "alpha_z": az, "alpha_x": ax,
                    "periods": plan.periods, "twin": False, "contact_timeconst_s": tc}
                   for g, az, ax in CONVERGENCE_POINTS for tc in timeconsts],
                  store / "convergence", description="contact convergence", **sweep_opts)
    conv_ref = _sweep([{"model": "events", "gamma": g, "alpha_z": az, "alpha_x": ax,
                        "periods": plan.periods, "twin": False}
                       for g, az, ax in CONVERGENCE_POINTS + DT_CONVERGENCE_POINTS],
                      store / "convergence_reference", description="contact reference",
                      **sweep_opts)
    dt_rows = _timestep_rows(plan, quick, store, **sweep_opts)
    causes = _sweep([{"variant": v, "periods": plan.periods} for v in diagnosis.VARIANTS],
                    store / "diagnosis", description="hard-contact suspects",
                    fn=diagnosis.variant_point, **sweep_opts)
    reference: dict[tuple[float, ...], float] = {
        (r["gamma"], r["alpha_z"], r["alpha_x"]): r["speed_a_omega"] for r in conv_ref}
    series = timestep_series(dt_rows, reference)

    bif = _bifurcation_rows(plan, store, **sweep_opts)
    free = _free_rows(plan, pts, store, **sweep_opts)
    free["planar_ref"] = [r for r in grid["mujoco"] if r["alpha_x"] == ALPHA_X_FIT]
    overlays = _overlay_rows(quick, store, **sweep_opts)

    figs = {
        "speed": figures.speed_scatter(grid, out),
        "overlay": figures.overlays(overlays, out),
        "bif_alpha_z": figures.bifurcation(bif, "alpha_z", out),
        "bif_gamma": figures.bifurcation(bif, "gamma", out),
        "free": figures.free_vs_planar(free, out),
    }
    stats = summary(grid)
    text = _markdown(plan, grid, stats, conv, conv_ref[:len(CONVERGENCE_POINTS)], series,
                     causes, free, figs, quick=quick)
    path = out / "crosscheck.md"
    atomic_write_bytes(path, text.encode())
    write_json(out / "crosscheck.json", {"plan": dataclasses.asdict(plan), "summary": stats,
                                         "verdicts": {k: verdict(stats[k], stats["paper"])
                                                      for k in ("mujoco", "mujoco_rigid")},
                                         "timestep_series": series})
    return path


def _timestep_rows(plan: ReportPlan, quick: bool, store: Path, *, workers: int | None,
                   progress: bool) -> list[dict[str, Any]]:
    """The velocity-level contacts at halving timesteps, at the series' points."""
    pts = DT_CONVERGENCE_POINTS[1:3] if quick else DT_CONVERGENCE_POINTS
    steps = DT_CONVERGENCE_STEPS_PER_PERIOD[:3] if quick else DT_CONVERGENCE_STEPS_PER_PERIOD
    points = [{"model": "mujoco", "gamma": g, "alpha_z": az, "alpha_x": ax,
               "periods": plan.periods, "twin": False, "contact": c,
               "timestep_s": 1.0 / (n * MECHANISM_FREQUENCY_HZ)}
              for g, az, ax in pts for c in DT_CONVERGENCE_CONTACTS for n in steps]
    rows = _sweep(points, store / "timestep", description="timestep series",
                  workers=workers, progress=progress)
    return [{**r, "steps_per_period": n} for r, n in zip(
        rows, [n for _ in pts for _ in DT_CONVERGENCE_CONTACTS for n in steps], strict=True)]


def _overlay_rows(quick: bool, store: Path, *, workers: int | None, progress: bool
                  ) -> list[dict[str, Any]]:
    """The overlay traces (reference and both contacts) as stored sweep points."""
    pts = OVERLAY_POINTS[:2] if quick else OVERLAY_POINTS
    points, tags = [], []
    for g, az, ax in pts:
        base = {"gamma": g, "alpha_z": az, "alpha_x": ax, "periods": OVERLAY_PERIODS}
        points.append({**base, "model": "events"})
        tags.append(((g, az, ax), "reduced (events)"))
        for label, contact in OVERLAY_CONTACTS.items():
            points.append({**base, "model": "mujoco", "contact": contact})
            tags.append(((g, az, ax), label))
    rows = _sweep(points, store / "overlays", workers=workers, progress=progress,
                  description="overlays", fn=overlay_point)
    return [{**r, "point": pt, "label": label} for r, (pt, label) in zip(rows, tags,
                                                                          strict=True)]


def _bifurcation_rows(plan: ReportPlan, store: Path, *, workers: int | None, progress: bool
                      ) -> dict[str, dict[str, list[dict[str, Any]]]]:
    ax = ALPHA_X_FIT
    scans: dict[str, list[dict[str, Any]]] = {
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


def _free_rows(plan: ReportPlan, grid_pts: list[dict[str, Any]], store: Path, *,
               workers: int | None, progress: bool) -> dict[str, list[dict[str, Any]]]:
    ax = ALPHA_X_FIT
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


def _verdict_lines(stats: dict[str, Any]) -> str:
    """One computed line per MuJoCo variant: the targets it meets (stats.verdict)."""
    lines = []
    for k in ("mujoco", "mujoco_rigid"):
        s, v = stats[k], verdict(stats[k], stats["paper"])
        lines.append(
            f"- {tables.VARIANT_NAMES[k]}: speed within tolerance at "
            f"{s['ref_periodic_speed_agree']} of {s['n_ref_periodic']} reference-periodic "
            f"points (paper scheme: {stats['paper']['ref_periodic_speed_agree']}; "
            f"{'met' if v['speed'] else 'not met'}), same touchdown interval at "
            f"{s['ref_periodic_same_interval']} ({'met' if v['interval'] else 'not met'}), "
            f"median |dv| {tables.num(s['ref_periodic_median_abs_dspeed'])} A omega "
            f"({'met' if v['median_dv'] else 'not met'}): "
            f"**{'target met' if v['met'] else 'target not met'}**.")
    return "\n".join(lines) + "\n"


def _markdown(plan: ReportPlan, grid: dict[str, list[dict[str, Any]]], stats: dict[str, Any],
              conv: list[dict[str, Any]], conv_ref: list[dict[str, Any]],
              series: list[dict[str, Any]], causes: list[dict[str, Any]],
              free: dict[str, list[dict[str, Any]]], figs: dict[str, str], *,
              quick: bool) -> str:
    hp = hopper_params_for(ReducedParams())
    w = hp.omega_rad_s
    soft_dt = contact_overrides(DEFAULT_TIMECONST_S)["timestep_s"]
    g_lo, g_hi = (hp.amplitude_m * w**2 / g for g in (min(plan.gammas), max(plan.gammas)))
    parts = [
        "# Cross-check: the MuJoCo model against the 2D reduced model\n",
        f"Generated by `{REGENERATE}{' --quick' if quick else ''}` "
        f"({'quick smoke version' if quick else 'full grid'}); the reading is "
        "[README.md](README.md). Point results are stored under "
        f"`{runs_dir('', quick).as_posix()}/` and reused.\n",
        "## Mapping\n",
        "| quantity | value |\n|---|---|\n"
        f"| M | {1e3 * hp.mass_kg:g} g |\n| A | {1e3 * hp.amplitude_m:g} mm |\n"
        f"| f | {hp.resolved_frequency_hz:g} Hz (omega {w:.1f} rad/s) |\n"
        f"| A omega | {100 * hp.amplitude_m * w:.1f} cm/s |\n"
        f"| g = A omega^2 / Gamma | {g_lo:.3g} m/s^2 at Gamma {min(plan.gammas):g}, "
        f"{g_hi:.3g} m/s^2 at Gamma {max(plan.gammas):g} |\n"
        f"| soft contact | MuJoCo's, Lysmer's solref at the default bed: timeconst "
        f"{DEFAULT_TIMECONST_S:g} s (omega timeconst {w * DEFAULT_TIMECONST_S:.3f}), dt "
        f"{soft_dt:g} s (omega dt {w * soft_dt:.3f}) |\n"
        f"| rigid contact | frictionless velocity-level normal contact, Coulomb friction on "
        f"the x slide (hopper.coulomb), Euler, dt = 1 / ({RIGID_STEPS_PER_PERIOD} f) = "
        f"{1 / (RIGID_STEPS_PER_PERIOD * hp.resolved_frequency_hz):.3g} s |\n",
        f"Metrics after {TRANSIENT_PERIODS:g} motor periods of runs of {plan.periods:g} "
        f"periods. Gait = stroboscopic period / touchdown interval ('irr': no period). **S**: "
        f"the twin run ({PERTURBATION_RAD:g} rad later in phase) separates by more than "
        f"{SENSITIVE_SEPARATION:g}. Speed tolerance: {100 * SPEED_TOL:g} % or "
        f"{SPEED_TOL_ABS:g} A omega.\n",
        "## Summary\n",
        tables.summary_table(stats),
        "\n" + _verdict_lines(stats),
        f"\n![speed and hop height against the reference]({figs['speed']})\n",
        "## Contact time-constant series (planar, no twin, dt = timeconst / "
        f"{STEPS_PER_TIMECONST})\n",
        tables.convergence_table(conv),
        "\nReduced model (events) at the same points:\n\n",
        tables.reference_table(conv_ref),
        "\n## Timestep series of the velocity-level contacts (planar, no twin)\n",
        "`hard`: MuJoCo's own hard contact with its convex friction cone (RK4); `rigid`: the "
        "rigid contact. Speeds in A omega against the reduced model (events).\n\n",
        tables.timestep_table(series),
        "\n## The hard contact's suspects, one at a time\n",
        f"At (Gamma, alpha_z, alpha_x) = {diagnosis.POINT}, {diagnosis.STEPS_PER_PERIOD} steps "
        "per period (`hopper_mj.experiments.crosscheck.diagnosis`); exit speed: the base's "
        "normal speed as it leaves the bed (0 for the rigid 2D model).\n\n",
        tables.diagnosis_table(causes),
        "\n## Grid\n",
        tables.grid_table(grid),
        "\n## Trajectories\n",
        f"![z(tau) and x-z paths]({figs['overlay']})\n",
        "## Bifurcation diagrams\n",
        f"![touchdown phase vs alpha_z]({figs['bif_alpha_z']})\n",
        f"![touchdown phase vs Gamma]({figs['bif_gamma']})\n",
        "## Full 3D (free joint) against planar\n",
        f"Default contact and geometry, alpha_x {ALPHA_X_FIT:g}; planar: the grid's "
        "default-contact run.\n\n",
        tables.free_table(free),
        f"\n![3D vs planar]({figs['free']})\n",
    ]
    if "geometry" in free:
        parts += ["### Motor height, motor offset, platform size (free joint)\n",
                  tables.geometry_table(free["geometry"])]
    return "\n".join(parts) + "\n"
