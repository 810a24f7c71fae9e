"""The cross-check's figures, drawn from stored rows only (PNG + JSON sidecar, atomic)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from hopper_mj.experiments.crosscheck.design import (  # noqa: E402
    BIFURCATION_ALPHA_Z,
    BIFURCATION_GAMMA,
    GEOMETRY_POINTS,
    GEOMETRY_SCANS,
    OVERLAY_PERIODS,
)
from hopper_mj.experiments.crosscheck.mapping import TWO_PI  # noqa: E402
from hopper_mj.experiments.crosscheck.points import OVERLAY_SHOW_PERIODS  # noqa: E402
from hopper_mj.experiments.crosscheck.stats import _f, truthy  # noqa: E402
from hopper_mj.io import atomic_path, write_sidecar  # noqa: E402
from reduced.params import ALPHA_X_FIT  # noqa: E402


def _save(fig: Any, path: Any, meta: Mapping[str, Any], dpi: int = 90) -> str:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi)  # each PNG < 200 KB (committed)
    plt.close(fig)
    write_sidecar(path, dict(meta))
    return path.name


def speed_scatter(grid: dict[str, list[dict[str, Any]]], out: Any) -> str:
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5), layout="constrained")
    ref = grid["events"]
    for key, label, style in (("paper", "reduced, paper scheme", dict(marker="x", c="0.4")),
                              ("mujoco", "MuJoCo planar, soft contact",
                               dict(marker="o", facecolors="none", edgecolors="C3")),
                              ("mujoco_rigid", "MuJoCo planar, rigid contact",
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


def overlays(rows: Sequence[Mapping[str, Any]], out: Path) -> str:
    """z(t) and x-z paths of the overlay points (:func:`~.points.overlay_point` rows, one
    per point and model/contact, tagged ``point`` = (Gamma, alpha_z, alpha_x) and ``label``)."""
    pts = list(dict.fromkeys(tuple(r["point"]) for r in rows))
    fig, axes = plt.subplots(2, len(pts), figsize=(3.6 * len(pts), 6), layout="constrained",
                             squeeze=False)
    styles = {"reduced (events)": ("k", 2.2), "MuJoCo soft contact": ("C3", 1.2),
              "MuJoCo rigid contact": ("C0", 1.2)}
    for j, pt in enumerate(pts):
        for r in rows:
            if tuple(r["point"]) != pt:
                continue
            colour, lw = styles[r["label"]]
            axes[0, j].plot(r["t_periods"], r["z_a"], colour, lw=lw, label=r["label"])
            axes[1, j].plot(r["x_a"], r["z_a"], colour, lw=lw)
        g, az, ax_ = pt
        axes[0, j].set(title=f"Gamma {g:g}, alpha_z {az:g}, alpha_x {ax_:g}",
                       xlabel="t [motor periods]", ylabel="z [A]")
        axes[1, j].set(xlabel=f"x - x(t0) [A] (last {OVERLAY_SHOW_PERIODS:g} periods)",
                       ylabel="z [A]")
    axes[0, 0].legend(fontsize=7)
    return _save(fig, out / "overlays.png", {"points": pts, "periods": OVERLAY_PERIODS}, dpi=65)


def bifurcation(bif: dict[str, dict[str, list[dict[str, Any]]]], scan: str,
                     out: Any) -> str:
    data = bif[scan]
    fig, ax = plt.subplots(figsize=(8, 4.8), layout="constrained")
    vals = [r[scan] for r in data["events"]]
    step = (max(vals) - min(vals)) / max(len(vals) - 1, 1)
    styles = {"events": ("k", "reduced (events)", 0.0), "paper": ("0.55", "reduced (paper)", -0.2),
              "mujoco": ("C3", "MuJoCo soft contact", 0.2),
              "mujoco_rigid": ("C0", "MuJoCo rigid contact", 0.4)}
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
           f"alpha_x {ALPHA_X_FIT:g})")
    ax.legend(fontsize=8, markerscale=4, loc="lower right")
    return _save(fig, out / f"bifurcation_{scan}.png", {"scan": scan})


def free_vs_planar(free: dict[str, list[dict[str, Any]]], out: Any) -> str:
    geo = free.get("geometry")
    ncol = 1 + (len(GEOMETRY_SCANS) if geo else 0)
    fig, axes = plt.subplots(2, ncol, figsize=(3.8 * ncol, 6.4), layout="constrained",
                             squeeze=False)
    ax = axes[0, 0]
    ax.set(xlabel="planar speed [A omega]", ylabel="free-joint speed [A omega]",
           title="3D vs planar (soft contact)")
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
        colour = "C3" if truthy(r.get("sensitive")) else "C2"
        axes[0, 0].scatter(_f(p["speed_a_omega"]), _f(r["speed_a_omega"]), c=colour, s=18)
        axes[1, 0].scatter(_f(p["median_hop_height_a"]), _f(r["median_hop_height_a"]),
                           c=colour, s=18)
    for ax in axes[:, 0]:
        lo, hi = ax.get_xlim()
        ax.plot([lo, hi], [lo, hi], "k-", lw=0.8)
    axes[0, 0].text(0.03, 0.92, "green: free run periodic/insensitive; red: sensitive",
                    transform=axes[0, 0].transAxes, fontsize=7)
    return _save(fig, out / "free_vs_planar.png", {"what": "3D free joint vs planar"})
