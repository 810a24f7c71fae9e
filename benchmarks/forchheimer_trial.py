"""The bed's Forchheimer term: Darcy's law past the flows S was measured at (issue 12: a trial)

    .venv/bin/python benchmarks/forchheimer_trial.py [--duration-s 2] [--out FILE.md]

Table 2's slopes S are straight-line fits to flows of up to ~18 cm/s, and the paper notes
that its lines miss the origin and that the mechanism's A omega (~57 cm/s here at 5.5 V) lies
well above them (Sec. 3.2, citing Ergun 1952 for flow through grains). Past Darcy's law the
pressure gradient of a flow u through a packed bed gains an inertial term (Forchheimer 1901;
Ergun 1952):

    -dp/dx = (mu / kappa) u + rho beta u |u|,   beta = B / (sqrt(A kappa) eps^(3/2)),

with Ergun's A = 150, B = 1.75 for smooth spheres and Macdonald, El-Sayed, Mow & Dullien
(1979) A = 180, B = 4.0 for rough grains. With kappa from the measured S (Eq. S) and the
bed's porosity eps, the bed's resistance is Darcy's times 1 + |u| / u_F, u_F = mu / (rho
beta kappa): the flow speed at which the inertial term equals the viscous one.

The trial runs the default model (the air's pressure field on 6 x 6 patches, alpha_x 0.22,
the Winkler bed) with the field's bed conductance C_bed divided by 1 + |q| / u_F, q the
weighted mean of the bed's flux C_bed p over the patches (m/s: at contact the flux is the
base's own speed), solved to a fixed point at each step (FIXED_POINT_ITERATIONS), and adds
the difference between that field's patch forces and the model's as qfrc_applied at each
step's start (tilt_film_trial.run_case's ``extra``). One factor for the whole base, from the
flux through the bed's surface, where the flow is fastest: an upper bound on the inertial
term, which inside the bed acts on slower flow (the depth's share is not computed here).
Cases: the six runs of O2 (poppy seeds, cornmeal and millet at 3 V and 5.5 V), seed 0, with
no Forchheimer term (the model; events from the contact's presence, so its runs can differ by
a period from the scorecard's) and with each pair of constants. The header prints u_F per
bed and the factor at A omega.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np
import tilt_film_trial
from trial_common import command_line, finish, parse_args, run_parallel

from hopper_core import airflow, paper
from hopper_core.estimates import permeability_m2
from hopper_mj.experiments.observe import BED_HEIGHT_A, GRANULAR, STRETCH_PERIODS, o2_holds
from hopper_mj.physics import aero, pressure_field
from hopper_mj.physics.params import HopperParams
from hopper_mj.physics.surface import height_above_bed_m

CONSTANTS = {"Ergun 1952 (smooth spheres)": (150.0, 1.75),
             "Macdonald et al. 1979 (rough grains)": (180.0, 4.0)}
VOLTAGES = (3.0, 5.5)
FIXED_POINT_ITERATIONS = 3
SEED = 0


def forchheimer_speed_m_s(substrate: str, constants: tuple[float, float],
                          slope_factor: float = 1.0) -> float:
    """u_F = mu / (rho beta kappa) of ``substrate``'s bed (kappa from Table 2's S times
    ``slope_factor``, Eq. S), beta = B / (sqrt(A kappa) eps^1.5) for ``constants`` (A, B)."""
    a, b = constants
    kappa = permeability_m2(slope_factor * paper.substrate(substrate).slope_m_s_pa)
    beta = b / (math.sqrt(a * kappa) * airflow.BED_POROSITY**1.5)
    return paper.AIR_DYNAMIC_VISCOSITY_PA_S / (paper.AIR_DENSITY_KG_M3 * beta * kappa)


def model_overrides() -> dict[str, Any]:
    """The default model's suction (run_case starts from the trials' pinned local law)."""
    p = HopperParams()
    return {"suction_model": "field", "alpha_x": p.alpha_x, "aero_patches": p.aero_patches}


class Forchheimer:
    """The field's pressures with C_bed / (1 + |q| / u_F) (module docstring)."""

    def __init__(self, law: aero.AeroLaw, u_f_m_s: float):
        if law.field_conductance is None or law.bed.kind != "plane" or law.bed.shape is not None:
            raise ValueError("Forchheimer: needs the pressure field on a level plane bed")
        self.law, self.u_f = law, u_f_m_s
        self.side = int(round(math.sqrt(law.patch_weight.size)))
        self.share = law.patch_weight / law.patch_weight.sum()

    def pressures(self, gap_over_h: np.ndarray, vz: np.ndarray) -> tuple[np.ndarray, float]:
        """(p, factor) at the patches' gaps (units of h) and speeds ``vz`` (m/s)."""
        c, r1 = self.law.field_conductance, self.law.film_scale
        factor = 1.0
        for _ in range(FIXED_POINT_ITERATIONS):
            p = pressure_field.field_pressures(c / factor, r1, self.side, gap_over_h, vz)
            q = float(self.share @ (c @ p)) / factor
            factor = 1.0 + abs(q) / self.u_f
        return pressure_field.field_pressures(c / factor, r1, self.side, gap_over_h, vz), factor

    def apply(self, law: aero.AeroLaw, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """Add this field's vertical patch forces minus the model's to qfrc_applied."""
        body = law.body_id
        vel6 = np.empty(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, body, vel6, 0)
        xpos, xmat = d.xpos[body], d.xmat[body].reshape(3, 3)
        w, v = vel6[:3], vel6[3:]
        r = xmat @ law.patch_pos_m.T
        vz = v[2] + w[0] * r[1] - w[1] * r[0]
        gap_a = height_above_bed_m(law.bed, (r + xpos[:, None]).T) / law.amplitude_m
        g = np.maximum(gap_a, 0.0) / law.h
        p0 = pressure_field.field_pressures(law.field_conductance, law.film_scale, self.side,
                                            g, vz)
        p1, _ = self.pressures(g, vz)
        fz = -law.alpha_z * law.mass_kg * law.omega_rad_s * law.patch_weight * (p1 - p0)
        f = np.zeros((3, fz.size))
        f[2] = fz
        mujoco.mj_applyFT(m, d, f.sum(axis=1), np.cross(r.T, f.T).sum(axis=0), xpos, body,
                          d.qfrc_applied)


def run(case: tuple[str, float, str, float]) -> dict[str, Any]:
    """One run: (substrate, voltage, constants' label or "none", duration)."""
    substrate, voltage_v, label, duration_s = case
    terms: dict[int, Forchheimer] = {}
    u_f = math.inf if label == "none" else forchheimer_speed_m_s(substrate, CONSTANTS[label])

    def extra(law: aero.AeroLaw, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        if id(law) not in terms:
            terms[id(law)] = Forchheimer(law, u_f)
        terms[id(law)].apply(law, m, d)

    r = tilt_film_trial.run_case(substrate, voltage_v, model_overrides(), 1.0,
                                 duration_s=duration_s, seed=SEED,
                                 extra=None if math.isinf(u_f) else extra)
    return {"substrate": substrate, "voltage_v": voltage_v, "constants": label,
            "u_f_m_s": u_f, **r}


def cases(duration_s: float) -> list[tuple[str, float, str, float]]:
    return [(s, v, label, duration_s) for label in ("none", *CONSTANTS) for s in GRANULAR
            for v in VOLTAGES]


def markdown(rows: list[dict[str, Any]], duration_s: float, command: str) -> str:
    p = HopperParams()
    a_omega = {v: HopperParams(voltage_v=v) for v in VOLTAGES}
    out = ["# The bed's Forchheimer term: a trial\n",
           f"Generated by `{command}` (method in its docstring); the reading is in "
           "docs/validation_reading.md.\n",
           f"{duration_s:g} s, free joint, seed {SEED}, the default model (alpha_x "
           f"{p.alpha_x:g}, the pressure field on {p.aero_patches} x {p.aero_patches} "
           f"patches, the Winkler bed), the field's C_bed / (1 + |q| / u_F). Porosity "
           f"{airflow.BED_POROSITY:g}, air {paper.AIR_DENSITY_KG_M3:g} kg/m^3 and "
           f"{paper.AIR_DYNAMIC_VISCOSITY_PA_S:g} Pa s.\n",
           "| bed | kappa (m^2, from S) | "
           + " | ".join(f"u_F, {k} (m/s)" for k in CONSTANTS) + " | "
           + " | ".join(f"1 + A omega / u_F at {v:g} V, {k.split(' (')[0]}"
                        for v in VOLTAGES for k in CONSTANTS) + " |",
           "|---" * (2 + len(CONSTANTS) * (1 + len(VOLTAGES))) + "|"]
    for s in GRANULAR:
        kappa = permeability_m2(paper.substrate(s).slope_m_s_pa)
        u = {k: forchheimer_speed_m_s(s, c) for k, c in CONSTANTS.items()}
        out.append(f"| {s} | {kappa:.3g} | " + " | ".join(f"{u[k]:.2f}" for k in CONSTANTS)
                   + " | " + " | ".join(
                       f"{1 + a_omega[v].amplitude_m * a_omega[v].omega_rad_s / u[k]:.3f}"
                       for v in VOLTAGES for k in CONSTANTS) + " |")
    out += ["", f"O2 on each run: a one-period stretch of >= {STRETCH_PERIODS} periods with "
            f"every hop within {BED_HEIGHT_A:g} A (its length in the column 'within').\n",
            "| constants | bed | V | speed (cm/s) | one-period run (periods) | its highest hop "
            "(A) | within 2 A (periods) | median hop (A) | tilt (deg) | O2 |",
            "|---" * 10 + "|"]
    for r in rows:
        ok = o2_holds(r)
        out.append(f"| {r['constants']} | {r['substrate']} | {r['voltage_v']:g} | "
                   f"{r['speed_cm_s']:.1f} | {r['period1_periods']} | "
                   f"{r['period1_max_apex_a']:.2f} | {r['period1_within_periods']} | "
                   f"{r['apex_median_a']:.2f} | {r['tilt_deg']:.2f} | "
                   f"{'yes' if ok else 'no'} |")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> None:
    args = parse_args(__doc__, argv)
    rows = run_parallel(run, cases(args.duration_s))
    finish(markdown(rows, args.duration_s, command_line("forchheimer_trial", args.out)),
           args.out)


if __name__ == "__main__":
    main()
