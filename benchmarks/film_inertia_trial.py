"""The air's two paths with the gap's inertia, and no gap floor (issue 12: a trial, not the model)

    .venv/bin/python benchmarks/film_inertia_trial.py [--duration-s 2] [--out FILE.md]

The suction law is two paths in parallel (hopper_core.airflow): the bed's, alpha_bed, and the
gap's squeeze film, alpha_film / z^3, so 1/alpha(z) = 1/alpha_bed + z^3 / alpha_film. Both
carry the same pressure under the base. air_inertia_trial.py added the film's inertia
(lubrication theory's m_a = kappa_z rho L^2 W^2 / g) to the whole platform. That needed a gap
floor g_0 that nobody knows, and docs/tilt_film_air.md found that no one g_0 holds both beds
flat. But the inertia belongs to the gap's path alone. Where the film is thin, its resistance
(~g^-3) outgrows its inertia (~g^-1), the air goes through the bed, and the film's inertia is
not felt. So the floor is not needed.

Each mode (heave; roll and pitch) has a state u, the share of its rate that the film carries.
The Lagrangian is T = M v^2 / 2 + m_f(g) u^2 / 2, with the dissipation R_f u^2 / 2 +
R_b (v - u)^2 / 2. It gives
    m_f u' = R_b (v - u) - R_f u + (m_f / g) v_z u,
    the base feels -R_b (v - u), and the heave feels -(m_f / g) u^2 / 2 as well.
With m_f = 0, u is R_b v / (R_b + R_f) and the force is the law's -(R_b R_f / (R_b + R_f)) v.
The trial adds the difference to the model: R_b (u - u_qs) on each mode, with u_qs that
quasi-static u, and the heave's Kirchhoff term. The coefficients:
- heave: R_b = M omega alpha_bed, R_f = M omega alpha_film / z^3,
  m_f = kappa_z rho L^2 W^2 / g;
- tilt: R_b = beta_bed M omega alpha_bed S2, R_f = beta_film M omega alpha_film S2 / z^3,
  I_f = kappa_t rho L^3 W^3 / g. Here S2 = sum w x^2 over the suction's patches, and beta_bed
  and beta_film are the paths' tilt shares of tilt_film_trial.py.
- z = g / A is the base centre's gap. The gap is taken as at least 1e-3 A, where u_qs is ~0.
- The rotation's part of the law is scaled by path (tilt_film_trial.scale_rotation_part), so
  the tilt's quasi-static part is each path's own.
- The states advance exactly over each step at the step's start coefficients (they are
  linear in u); the forces are held through the RK4 stages, as qfrc_applied.
- With the local law's tilt (beta 1) the tilt modes take beta_bed = beta_film = 1.
The bed's own air inertia (the pores' air, ~(4/3) rho R^3 tortuosity / porosity ~ 6 % of M)
and viscosity's change of the film's inertia coefficient (order one: Kuzma 1967) are left out.
For scale the header also prints the power wires' pitch dashpot. Sec. 2 gives two
36 AWG stranded wires with silicone insulation. As strings that carry their own hanging
weight, each takes the impedance sqrt(T mu_l) and it acts at a lever of at most half the
base: D_wire = 2 sqrt(T mu_l) (L/2)^2. That is an upper bound: wires taped at the motor have
no lever. It is set beside the law's pitch dashpot D_law (tilt_film_trial.pitch_dashpots).
Free joint, the default model otherwise, seeds 0-2. Prints per case the speed, the longest
one-period run and its highest hop (O2), the longest two-period run (O4 on cornmeal at 3 V),
hops per period and the tilt amplitude (O5).
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np
import tilt_film_trial
from air_inertia_trial import DOF_PITCH, FilmInertia, square_integrals
from tilt_film_trial import BETA_BED, beta_label, film_share, pitch_dashpots
from trial_common import LOCAL_LAW, command_line, finish, parse_args, per_seed_cells, run_parallel

import hopper_mj
from hopper_mj.physics import aero
from hopper_mj.physics.params import HopperParams

SEEDS = (0, 1, 2)
# Sec. 2's wires: 36 AWG (0.127 mm copper) in silicone, ~0.45 mm across (ours), 0.3 m hanging
WIRE_COPPER_DIAMETER_M, WIRE_OUTER_DIAMETER_M, WIRE_HANGING_M = 0.127e-3, 0.45e-3, 0.3
COPPER_KG_M3, SILICONE_KG_M3 = 8900.0, 1100.0
CASES: tuple[tuple[str, str, float], ...] = (
    ("poppy 5.5 V", "poppy", 5.5), ("millet 5.5 V", "millet", 5.5),
    ("cornmeal 3 V", "cornmeal", 3.0))


def run_case(case: tuple[str, float, float | tuple[float, float], bool, int, float]
             ) -> dict[str, Any]:
    """One run: (substrate, voltage, tilt share, film inertia on, seed, duration)."""
    substrate, voltage_v, beta, inertia, seed, duration_s = case
    r = tilt_film_trial.run_case(substrate, voltage_v, {}, beta, duration_s=duration_s,
                                 seed=seed, film_inertia=inertia)
    return {"substrate": substrate, "voltage_v": voltage_v, "beta": beta, "inertia": inertia,
            "seed": seed, **r}


def wire_pitch_dashpot(platform_length_m: float) -> float:
    """D_wire (N m s/rad): two hanging wires as strings at a lever of half the base."""
    core, outer = WIRE_COPPER_DIAMETER_M, WIRE_OUTER_DIAMETER_M
    mu_l = math.pi / 4 * (COPPER_KG_M3 * core**2 + SILICONE_KG_M3 * (outer**2 - core**2))
    tension = mu_l * WIRE_HANGING_M * 9.81
    return 2.0 * math.sqrt(tension * mu_l) * (platform_length_m / 2.0) ** 2


def pitch_inertia_kg_m2(hop: hopper_mj.Hopper) -> float:
    """The mechanism's inertia against pitching at the start (the mass matrix's pitch entry)."""
    m, d = hop.model, hop.data
    mujoco.mj_forward(m, d)
    unit, column = np.zeros(m.nv), np.zeros(m.nv)
    unit[DOF_PITCH] = 1.0
    mujoco.mj_mulM(m, d, column, unit)
    return float(column[DOF_PITCH])


def variants() -> list[tuple[float | tuple[float, float], bool]]:
    """(tilt share, film inertia): the model; the model with the film's inertia; the bed's
    share with it (docs/tilt_film_air.md's flat windows were at that share, with a floor);
    each path its own tilt share without and with the film's inertia."""
    by_path = (BETA_BED, film_share())
    return [(1.0, False), (1.0, True), (BETA_BED, True), (by_path, False), (by_path, True)]


def markdown(rows: list[dict[str, Any]], duration_s: float, command: str) -> str:
    kz, kt = square_integrals()
    d_law, _ = pitch_dashpots("poppy", 5.5)
    p = HopperParams(substrate="poppy", voltage_v=5.5, **LOCAL_LAW)
    hop = hopper_mj.Hopper(p, seed=None)
    law = aero.law_of(hop.model)
    assert law is not None
    heave_at_a, tilt_at_a = FilmInertia(p, law, 1.0, (kz, kt)).inertance_m[:2] / p.amplitude_m
    d_wire = wire_pitch_dashpot(p.platform_length_m)
    out = ["# The air's two paths with the gap's inertia: a trial\n",
           f"Generated by `{command}` (method in its docstring); the reading is in "
           "docs/validation_reading.md.\n",
           f"{duration_s:g} s, free joint, the default model otherwise; seeds "
           + ", ".join(map(str, SEEDS)) + " (per seed, separated by /). kappa_z = "
           f"{kz:.4f}, kappa_t = {kt:.3g}. Tilt share 1: the local law (and with no inertia "
           f"the default model); {BETA_BED:.3f}: the bed's share at every gap; by path: the "
           f"bed's and the film's tilt shares ({BETA_BED:.3f}, {film_share():.3f}). Inertia: "
           "the film path's air as a state per mode, no gap floor. Tilt: sqrt 2 x RMS "
           "pitch.\n",
           f"At a gap of one A the film's heave inertia is {heave_at_a:.2g} kg, "
           f"{heave_at_a / p.mass_kg:.2f} M, and its tilt inertia {tilt_at_a:.2g} "
           f"kg m^2, {tilt_at_a / pitch_inertia_kg_m2(hop):.2f} of the mechanism's "
           "against pitching; both go as 1/g.\n",
           f"For scale, the wires' pitch dashpot at most {d_wire:.2g} N m s/rad, "
           f"{d_wire / d_law:.1e} of the law's D_law = {d_law:.2g} on poppy seeds at 5.5 V.\n",
           "| case | tilt share | film inertia | speed (cm/s) | one-period run (periods) | "
           "its highest hop (A) | two-period run | hops per period | tilt (deg) |",
           "|---" * 9 + "|"]
    for label, sub, volts in CASES:
        for beta, inertia in variants():
            runs = [r for r in rows if r["substrate"] == sub and r["voltage_v"] == volts
                    and r["beta"] == beta and r["inertia"] == inertia]
            out.append(f"| {label} | {beta_label(beta)} | {'yes' if inertia else 'no'} | "
                       f"{per_seed_cells(runs)} |")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> None:
    args = parse_args(__doc__, argv)
    cases = [(sub, volts, beta, inertia, seed, args.duration_s) for _, sub, volts in CASES
             for beta, inertia in variants() for seed in SEEDS]
    rows = run_parallel(run_case, cases)
    finish(markdown(rows, args.duration_s, command_line("film_inertia_trial", args.out)),
           args.out)


if __name__ == "__main__":
    main()
