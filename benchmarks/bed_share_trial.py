"""The bed's tilt share on the square base, and at the motor's frequency (issue 12: a trial)

    .venv/bin/python benchmarks/bed_share_trial.py [--duration-s 2] [--out FILE.md]

tilt_film_trial.py takes the bed's tilt share, 8/15, from the disc's closed form of Darcy
flow in an incompressible half-space. Here the surface's inflow w under the base sets the
pore pressure p. The open surface around the base has p = 0. At the motor's frequency the
pore gas is also compressible. Isothermal diffusion, dp/dt = D del^2 p with
D = kappa p_atm / (phi mu), changes the surface's Dirichlet-to-Neumann map from
(kappa / mu) |q| to (kappa / mu) sqrt(|q|^2 + i omega / D), per Fourier mode q. The pressure
at omega reaches about sqrt(2 D / omega) ~ 2 cm into the bed, the base's own half-length.

The trial solves the mixed problem (w given under the base, p = 0 outside) on a periodic grid.
The map acts by FFT, and GMRES solves for p on the base's cells. The grid is pad x the base
wide, n cells across the base.
- heave: w = v gives F = int p;
- tilt: w = Omega x gives T = int p x;
- the share is T / (F S2), with S2 = int x^2 / area: the local law's torque for the same
  heave.
Checks: the disc's closed forms at omega = 0 (F = (4/3) (mu / kappa) R^3 v, share 8/15), and
the local law's share 1 when omega L^2 / D is large (tests/test_bed_share_trial.py).

The second table gives each granular bed at the model's 3 V and 5.5 V frequencies, with the
model's permeability (Table 2's S, hopper_core.estimates) and porosity
(hopper_core.airflow.BED_POROSITY). It lists the heave's damping Re F(omega) / F(0) and its
elastic part Im F / F(0), the tilt's Re T(omega) / T(0), and the share against the static
heave and against the heave at omega. The model's heave is the static one: its own
compressibility factor, a 1D layer L/8 deep, is ~1 at 1 atm.

The third table runs the model with both changes: alpha_z times the heave's Re F / F(0), and
the rotation's part of that weaker law scaled to the share against it
(tilt_film_trial.run_case). It covers the two 5.5 V gallops and cornmeal at 3 V, seeds 0-2,
on the square base. The gas's elastic part is left out, as in the model.

With --placements the trial runs O9's motor placements (docs/validation.md: raised 5 mm, 10
mm off-centre along and across the travel, and 10 mm back) on poppy seeds at 5.5 V with both
changes, beside the centred motor, seeds 0-2: does the centred, low motor stay the fastest
where the compressible bed's tilt damping is the air's own?
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
import scipy.sparse.linalg as spl
import tilt_film_trial
from tilt_film_trial import BETA_BED
from trial_common import command_line, finish, parse_args, per_seed_cells, run_parallel

from hopper_core import airflow, paper
from hopper_core.estimates import permeability_m2
from hopper_core.validate import check_choice, check_int, check_real
from hopper_mj.experiments.validation import HIGH_MOTOR_RAISE_M, MOTOR_OFFSET_M
from hopper_mj.physics.params import HopperParams

SHAPES = ("disc", "square")
CELLS = 64  # across the base: the disc's share within 0.2 % of 8/15 (the first table)
PAD = 4  # the periodic grid is 4 bases wide
RESOLUTIONS = (16, 32, 64)
RUN_CASES = (("poppy", 5.5), ("millet", 5.5), ("cornmeal", 3.0))
SEEDS = (0, 1, 2)
PLACEMENTS: tuple[tuple[str, dict[str, Any]], ...] = (  # --placements: O9's, and 10 mm back
    ("centred", {}),
    (f"raised {1e3 * HIGH_MOTOR_RAISE_M:g} mm", {"motor_height_m": HopperParams().motor_height_m
                                                 + HIGH_MOTOR_RAISE_M}),
    (f"{1e3 * MOTOR_OFFSET_M:g} mm along", {"motor_offset_m": (MOTOR_OFFSET_M, 0.0)}),
    (f"{1e3 * MOTOR_OFFSET_M:g} mm back", {"motor_offset_m": (-MOTOR_OFFSET_M, 0.0)}),
    (f"{1e3 * MOTOR_OFFSET_M:g} mm across", {"motor_offset_m": (0.0, MOTOR_OFFSET_M)}))


class BaseGrid:
    """The base's cells on the periodic grid (lengths in L, mu / kappa = 1): ``solve(w)``
    gives the pressure on the base's cells that draws the inflow ``w`` through the surface
    there, p = 0 outside (the module docstring); ``x``, ``y`` are the cells' centres."""

    def __init__(self, shape: str, omega_l2_over_d: float, cells: int = CELLS, pad: int = PAD):
        check_choice("shape", shape, SHAPES)
        check_real("omega_l2_over_d", omega_l2_over_d, lo=0.0)
        n = check_int("cells", cells, lo=4, hi=512) * check_int("pad", pad, lo=2, hi=16)
        self.shape, self.omega_l2_over_d, self.dx = shape, omega_l2_over_d, 1.0 / cells
        x = (np.arange(n) - n / 2 + 0.5) * self.dx
        xx, yy = np.meshgrid(x, x, indexing="ij")
        inside = ((np.abs(xx) < 0.5) & (np.abs(yy) < 0.5) if shape == "square"
                  else xx**2 + yy**2 < 1.0 / math.pi)
        q = 2.0 * np.pi * np.fft.fftfreq(n, d=self.dx)
        qx, qy = np.meshgrid(q, q, indexing="ij")
        symbol = np.sqrt(qx**2 + qy**2 + 1j * omega_l2_over_d)
        cell = np.flatnonzero(inside.ravel())
        self.x, self.y = xx.ravel()[cell], yy.ravel()[cell]

        def inflow(p: np.ndarray) -> np.ndarray:
            full = np.zeros(n * n, dtype=complex)
            full[cell] = p
            return np.fft.ifft2(symbol * np.fft.fft2(full.reshape(n, n))).ravel()[cell]

        self._op = spl.LinearOperator((cell.size, cell.size), matvec=inflow, dtype=complex)

    def solve(self, w: np.ndarray) -> np.ndarray:
        p, info = spl.gmres(self._op, np.asarray(w).astype(complex), rtol=1e-10, restart=200,
                            maxiter=2000)
        if info != 0:
            raise RuntimeError(f"GMRES did not converge ({info}) for shape={self.shape!r}, "
                               f"omega_l2_over_d={self.omega_l2_over_d:g}: refine or pad less")
        return p


def impedances(shape: str, omega_l2_over_d: float, cells: int = CELLS, pad: int = PAD
               ) -> tuple[complex, complex, float]:
    """(F / v, T / Omega, S2) of a base of area 1 (mu / kappa = 1, lengths in L): the
    heave's and the tilt's pressure integrals and int x^2 / area (the module docstring)."""
    grid = BaseGrid(shape, omega_l2_over_d, cells, pad)
    heave, tilt = grid.solve(np.ones(grid.x.size)), grid.solve(grid.x)
    area = grid.dx * grid.dx
    return (complex(heave.sum() * area), complex((tilt * grid.x).sum() * area),
            float((grid.x**2).mean()))


def bed_omega_l2_over_d(substrate: str, voltage_v: float) -> float:
    """omega L^2 / D of the model's base on ``substrate`` at ``voltage_v``'s frequency."""
    p = HopperParams(substrate=substrate, voltage_v=voltage_v)
    kappa = permeability_m2(paper.substrate(substrate).slope_m_s_pa)
    diffusivity = kappa * airflow.AMBIENT_PRESSURE_PA / (
        airflow.BED_POROSITY * paper.AIR_DYNAMIC_VISCOSITY_PA_S)
    return p.omega_rad_s * p.platform_length_m * p.platform_width_m / diffusivity


def bed_factors(substrate: str, voltage_v: float) -> dict[str, float]:
    """The square base's heave damping ratio, elastic part, tilt ratio and the two shares."""
    omega_l2_over_d = bed_omega_l2_over_d(substrate, voltage_v)
    f0, t0, s2 = impedances("square", 0.0)
    f, t, _ = impedances("square", omega_l2_over_d)
    return {"omega_l2_over_d": omega_l2_over_d,
            "heave": (f / f0).real, "heave_elastic": (f / f0).imag, "tilt": (t / t0).real,
            "share_static": (t / (f0 * s2)).real, "share_dynamic": t.real / (f.real * s2)}


def run(case: tuple[str, float, dict[str, float], int, float]) -> dict[str, Any]:
    """The model with the compressible bed's heave and tilt: (substrate, voltage, the bed's
    bed_factors, seed, duration)."""
    substrate, voltage_v, k, seed, duration_s = case
    return placed_run((substrate, voltage_v, {}, k, seed, duration_s))


def placed_run(case: tuple[str, float, dict[str, Any], dict[str, float], int, float]
               ) -> dict[str, Any]:
    """As :func:`run`, with the design's ``overrides`` (substrate, voltage, overrides,
    bed_factors, seed, duration); alpha_z is the default design's, times the heave's ratio."""
    substrate, voltage_v, overrides, k, seed, duration_s = case
    alpha_0 = HopperParams(substrate=substrate, voltage_v=voltage_v).resolved_alpha_z
    r = tilt_film_trial.run_case(substrate, voltage_v,
                                 {**overrides, "alpha_z": alpha_0 * k["heave"]},
                                 k["share_dynamic"], duration_s=duration_s, seed=seed)
    return {"substrate": substrate, "voltage_v": voltage_v, "seed": seed, **k, **r}


def markdown(resolution: list[tuple[int, dict[str, tuple[complex, complex, float]]]],
             beds: list[tuple[str, float, dict[str, float]]], rows: list[dict[str, Any]],
             duration_s: float, command: str) -> str:
    radius = 1.0 / math.sqrt(math.pi)
    out = ["# The bed's tilt share on the square base and at the motor's frequency: a trial\n",
           f"Generated by `{command}` (method in its docstring); the reading is in "
           "docs/validation_reading.md.\n",
           "## The incompressible bed (omega = 0) on the disc and the square\n",
           f"Grid {PAD} bases wide, n cells across the base. The disc's closed forms: F = "
           f"(4/3) R^3 (in mu v / kappa) and the share 8/15 = {BETA_BED:.4f}.\n",
           "| n | disc: F / (4/3 R^3) | disc: share | square: share |", "|---|---|---|---|"]
    for n, by in resolution:
        fd, td, sd = by["disc"]
        fs, ts, ss = by["square"]
        out.append(f"| {n} | {fd.real / (4.0 / 3.0 * radius**3):.4f} | "
                   f"{(td / (fd * sd)).real:.4f} | {(ts / (fs * ss)).real:.4f} |")
    out += ["", "## The compressible bed at the model's frequencies, square base\n",
            f"n = {CELLS}. Heave and tilt: the damping at omega over the static one; elastic: "
            "Im F / F(0); shares against the static heave and against the heave at omega.\n",
            "| bed | V | omega L^2 / D | heave | elastic | tilt | share (static heave) | "
            "share (heave at omega) |", "|---" * 8 + "|"]
    for sub, volts, k in beds:
        out.append(f"| {sub} | {volts:g} | {k['omega_l2_over_d']:.2f} | {k['heave']:.3f} | "
                   f"{k['heave_elastic']:.3f} | {k['tilt']:.3f} | {k['share_static']:.3f} | "
                   f"{k['share_dynamic']:.3f} |")
    out += ["", "## The model with the compressible bed's heave and tilt\n",
            f"{duration_s:g} s, free joint, seeds " + ", ".join(map(str, SEEDS)) + " (per "
            "seed, separated by /): alpha_z times the heave's ratio, the rotation's part at "
            "the share against that heave. Tilt: sqrt 2 x RMS pitch.\n",
            "| case | alpha_z x | share | speed (cm/s) | one-period run (periods) | its "
            "highest hop (A) | two-period run | hops per period | tilt (deg) |",
            "|---" * 9 + "|"]
    for sub, volts in RUN_CASES:
        runs = [r for r in rows if r["substrate"] == sub and r["voltage_v"] == volts]
        out.append(f"| {sub} {volts:g} V | {runs[0]['heave']:.3f} | "
                   f"{runs[0]['share_dynamic']:.3f} | {per_seed_cells(runs)} |")
    return "\n".join(out) + "\n"


def placements_markdown(rows: list[dict[str, Any]], k: dict[str, float], duration_s: float,
                        command: str) -> str:
    """--placements: each motor placement's gait per seed, and the fastest per seed."""
    n = len(SEEDS)
    by = {label: rows[i * n:(i + 1) * n] for i, (label, _) in enumerate(PLACEMENTS)}
    out = ["# O9's motor placements on the compressible bed: a trial\n",
           f"Generated by `{command}` (method in its docstring); the reading is in "
           "docs/validation_reading.md.\n",
           f"Poppy seeds at 5.5 V, {duration_s:g} s, free joint, seeds "
           + ", ".join(map(str, SEEDS)) + f" (per seed, separated by /): alpha_z x "
           f"{k['heave']:.3f} (the default design's), the rotation's part at the share "
           f"{k['share_dynamic']:.3f}. Tilt: sqrt 2 x RMS pitch.\n",
           "| motor | speed (cm/s) | one-period run (periods) | its highest hop (A) | "
           "two-period run | hops per period | tilt (deg) |", "|---" * 7 + "|"]
    out += [f"| {label} | {per_seed_cells(runs)} |" for label, runs in by.items()]
    fastest = [max(by, key=lambda label: by[label][i]["speed_cm_s"]) for i in range(n)]
    out += ["", "The fastest placement per seed: " + "; ".join(
        f"seed {seed}: {label} ({by[label][i]['speed_cm_s']:.1f} cm/s)"
        for i, (seed, label) in enumerate(zip(SEEDS, fastest, strict=True))) + "."]
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> None:
    args = parse_args(__doc__, argv, {"--placements": "O9's motor placements on poppy seeds "
                                      "at 5.5 V with both changes (the docstring)"})
    if args.placements:
        k = bed_factors("poppy", 5.5)
        cases = [("poppy", 5.5, overrides, k, seed, args.duration_s)
                 for _, overrides in PLACEMENTS for seed in SEEDS]
        rows = run_parallel(placed_run, cases)
        finish(placements_markdown(rows, k, args.duration_s,
                                   command_line("bed_share_trial", args.out, "--placements")),
               args.out)
        return
    t0 = time.perf_counter()
    resolution = [(n, {s: impedances(s, 0.0, cells=n) for s in SHAPES}) for n in RESOLUTIONS]
    beds = [(sub, volts, bed_factors(sub, volts)) for sub in ("poppy", "cornmeal", "millet")
            for volts in (3.0, 5.5)]
    print(f"  impedances: {time.perf_counter() - t0:.0f} s", flush=True)
    factors = {(sub, volts): k for sub, volts, k in beds}
    cases = [(sub, volts, factors[sub, volts], seed, args.duration_s) for sub, volts in RUN_CASES
             for seed in SEEDS]
    rows = run_parallel(run, cases)
    finish(markdown(resolution, beds, rows, args.duration_s,
                    command_line("bed_share_trial", args.out)), args.out)


if __name__ == "__main__":
    main()
