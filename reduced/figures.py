"""The paper's model figures (Figs. traj3, v_gam, v_az) and beyond: bifurcation diagrams and a
speed map over (Gamma, alpha_z). Each PNG gets a JSON sidecar (foo.png.json) of the
parameters that made it.

    .venv/bin/python -m reduced.figures [out_dir]      (default renders/reduced/)
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hopper_core import notation  # noqa: E402
from hopper_core.validate import parse_out_dir  # noqa: E402
from reduced.integrate import simulate  # noqa: E402
from reduced.params import ReducedParams  # noqa: E402
from reduced.sweep import sweep  # noqa: E402
from reduced.trajectory import Trajectory  # noqa: E402

DEFAULT_OUT_DIR = Path("renders/reduced")
V_GAM_GAMMAS = (10.0, 20.0, 35.0, 50.0, 100.0)
V_AZ_ALPHAS = (1.0, 1.5, 2.0, 2.3, 3.0)


def _atomic_write(path: Path, write: Callable[[str], object]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _save(fig: plt.Figure, path: Path, meta: dict[str, Any]) -> Path:
    _atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    plt.close(fig)
    text = json.dumps({"figure": path.name, **meta}, indent=2, sort_keys=True, default=str)
    side = path.with_name(path.name + ".json")  # foo.png.json, as hopper_mj.io names sidecars
    _atomic_write(side, lambda tmp: Path(tmp).write_text(text + "\n"))
    return path


def _title(p: ReducedParams) -> str:
    """The parameters in the paper's symbols (mathtext)."""
    return notation.title(gamma=p.gamma, alpha_z=p.alpha_z, alpha_x=p.alpha_x, h_m=p.h_m,
                          mu_s=p.mu_s)


def _resampled(tr: Trajectory, step_tau: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """x, z at equal time steps (as the paper resamples before plotting with alpha)."""
    t = np.arange(tr.tau[0], tr.tau[-1], step_tau)
    return np.interp(t, tr.tau, tr.x), np.interp(t, tr.tau, tr.z)


def fig_traj3(out_dir: Path, params: ReducedParams | None = None, periods: float = 25.0
              ) -> Path:
    """Fig. traj3: z, x and velocities vs tau for 25 periods, and the x-z path."""
    p = ReducedParams() if params is None else params
    tr = simulate(p, periods)
    m = tr.metrics()
    fig = plt.figure(figsize=(9, 9))
    gs = fig.add_gridspec(4, 1, height_ratios=[1, 1, 1, 1.1], hspace=0.45)
    ax = [fig.add_subplot(gs[i]) for i in range(4)]
    ax[0].plot(tr.tau, tr.z, lw=0.8)
    ax[0].set_ylabel(r"$z/A$")
    ax[0].set_title(f"Fig. traj3: {_title(p)}", fontsize=9)
    ax[1].plot(tr.tau, tr.x, lw=0.8)
    ax[1].set_ylabel(r"$x/A$")
    ax[1].text(0.02, 0.85, rf"$\bar v_x$ = {m['speed_a_omega']:.3f} $A\omega$",
               transform=ax[1].transAxes)
    ax[2].plot(tr.tau, tr.vx, lw=0.8, label=r"$\dot x$")
    ax[2].plot(tr.tau, tr.vz, lw=0.8, label=r"$\dot z$")
    ax[2].set_ylabel(r"$v/(A\omega)$")
    ax[2].set_xlabel(r"$\tau = \omega t$")
    ax[2].legend(loc="upper right", fontsize=8)
    xs, zs = _resampled(tr)
    ax[3].scatter(xs, zs, s=2, alpha=0.15, color="navy", lw=0)
    ax[3].set_xlabel(r"$x/A$")
    ax[3].set_ylabel(r"$z/A$")
    ax[3].set_aspect("equal", adjustable="datalim")
    return _save(fig, out_dir / "traj3.png",
                 {"params": p.to_dict(), "periods": periods, "method": "paper",
                  "dtau": tr.dtau, "metrics": m})


def _stacked_paths(out_dir: Path, name: str, field: str, values: tuple[float, ...],
                   periods: float = 25.0) -> Path:
    fig, ax = plt.subplots(figsize=(10, 1.6 * len(values) + 1))
    speeds = {}
    offset = 0.0
    base = ReducedParams()
    for v in values:
        tr = simulate(base.replace(**{field: v}), periods)
        s = tr.mean_speed()
        speeds[v] = s
        xs, zs = _resampled(tr)
        ax.scatter(xs, zs + offset, s=2, alpha=0.15, lw=0)
        ax.text(xs.max() + 2, offset,
                f"{notation.assignment(field, v)}\n" + rf"$\bar v_x$ = {s:.3f} $A\omega$",
                fontsize=8, va="bottom")
        offset += zs.max() + 2.0
    ax.set_xlabel(r"$x/A$")
    ax.set_ylabel(r"$z/A$ (offset)")
    others = {k: v for k, v in dict(gamma=base.gamma, alpha_z=base.alpha_z,
                                    alpha_x=base.alpha_x, h_m=base.h_m,
                                    mu_s=base.mu_s).items() if k != field}
    ax.set_title(f"{notation.symbol(field)} varied at {notation.title(**others)}; "
                 f"{periods:g} periods", fontsize=9)
    return _save(fig, out_dir / name, {"base": base.to_dict(), "varied": field,
                                       "values": list(values), "periods": periods,
                                       "speed_a_omega": speeds})


def fig_v_gam(out_dir: Path) -> Path:
    """Fig. v_gam: x-z paths for several Gamma at the paper's other parameters."""
    return _stacked_paths(out_dir, "v_gam.png", "gamma", V_GAM_GAMMAS)


def fig_v_az(out_dir: Path) -> Path:
    """Fig. v_az: x-z paths for several alpha_z, including the paper's fastest 2.3."""
    return _stacked_paths(out_dir, "v_az.png", "alpha_z", V_AZ_ALPHAS)


def fig_bifurcation(out_dir: Path, field: str, lo: float, hi: float, n: int = 400,
                    periods: float = 80.0, transient_tau: float = 200.0) -> Path:
    """Touchdown phase (tau + phi0) mod 2 pi of every touchdown after the transient."""
    values = np.linspace(lo, hi, n)
    res = sweep({field: values}, periods, transient_tau=transient_tau)
    ph = res["touchdown_phase_rad"]
    fig, ax = plt.subplots(figsize=(9, 5))
    xv = np.broadcast_to(values[:, None], ph.shape)
    ok = np.isfinite(ph)
    ax.scatter(xv[ok], ph[ok], s=0.5, color="k", alpha=0.5, lw=0)
    ax.set_xlabel(notation.label(field))
    ax.set_ylabel(notation.TOUCHDOWN_PHASE)
    ax.set_ylim(0, 2 * np.pi)
    ax.set_title(f"{notation.symbol(field)} varied at {_title(ReducedParams())}; "
                 rf"$\tau$ > {transient_tau:g} of {periods:g} periods", fontsize=9)
    return _save(fig, out_dir / f"bifurcation_{field}.png",
                 {"base": ReducedParams().to_dict(), "varied": field, "range": [lo, hi],
                  "n": n, "periods": periods, "transient_tau": transient_tau})


def fig_speed_map(out_dir: Path, n: int = 100, periods: float = 25.0) -> Path:
    """Mean speed (A omega) over the (Gamma, alpha_z) plane, paper scheme."""
    gammas, alphas = np.linspace(2, 100, n), np.linspace(0, 6, n)
    res = sweep({"gamma": gammas, "alpha_z": alphas}, periods)
    fig, axs = plt.subplots(1, 2, figsize=(12, 5))
    ext = (alphas[0], alphas[-1], gammas[0], gammas[-1])
    limits = notation.symmetric_limits(np.ravel(res["speed_a_omega"]))
    im = axs[0].imshow(res["speed_a_omega"], origin="lower", aspect="auto", extent=ext,
                       cmap=notation.SIGNED_CMAP, vmin=limits[0] if limits else None,
                       vmax=limits[1] if limits else None)
    fig.colorbar(im, ax=axs[0], label=notation.SPEED_A_OMEGA)
    im2 = axs[1].imshow(res["gait_period"], origin="lower", aspect="auto", extent=ext,
                        cmap="tab10", vmin=0, vmax=9, interpolation="nearest")
    fig.colorbar(im2, ax=axs[1], label="gait period (0 = irregular)")
    for a in axs:
        a.set_xlabel(notation.label("alpha_z"))
        a.set_ylabel(notation.label("gamma"))
    axs[0].set_title(f"mean speed over ({notation.symbol('alpha_z')}, "
                     f"{notation.symbol('gamma')}), {periods:g} periods", fontsize=9)
    axs[1].set_title("stroboscopic gait period", fontsize=9)
    return _save(fig, out_dir / "speed_map.png",
                 {"base": ReducedParams().to_dict(), "gamma": [2, 100, n],
                  "alpha_z": [0, 6, n], "periods": periods})


def write_all(out_dir: str | Path = DEFAULT_OUT_DIR) -> list[Path]:
    """Write every figure (PNG + JSON sidecar) under ``out_dir``; returns the PNG paths."""
    out = Path(out_dir)
    return [fig_traj3(out), fig_v_gam(out), fig_v_az(out),
            fig_bifurcation(out, "alpha_z", 0.5, 6.0),
            fig_bifurcation(out, "gamma", 2.0, 100.0),
            fig_speed_map(out)]


def main(argv: list[str] | None = None) -> None:
    for path in write_all(parse_out_dir("Write the reduced model's figures (PNG + JSON).",
                                        str(DEFAULT_OUT_DIR), argv)):
        print(path)


if __name__ == "__main__":
    main()
