"""Does the air's inertia in the gap make the regular gallop? (issue 12: a trial, not the model)

    .venv/bin/python benchmarks/air_inertia_trial.py [--duration-s 2] [--out FILE.md]

docs/validation_reading.md named the inertia of the air squeezed out of and drawn into the
gap as the best candidate for what the model lacks for O2 (the paper's once-a-period gallop
at 5.5 V on every bed): its unsteady Reynolds number rho omega g^2 / mu is ~11 at g = A.
This trial adds it to the default model as lubrication theory's added mass, without viscosity
(the suction law already carries the viscous squeeze film): for a rigid L x W plate at gap g,
del^2 p = rho g''/g with p = 0 at the edges gives a heave mass m_a = kappa_z rho L^2 W^2 / g
and, for tilt, a rotational inertia I_a = kappa_t rho L^3 W^3 / g, where kappa_z and kappa_t
are the unit square's Poisson integrals (computed below; kappa_z = 0.0351 is a quarter of
the square's torsion constant 0.1406, Timoshenko & Goodier, Theory of Elasticity, Sec. 109).
The air's kinetic energy T = (m_a vz^2 + I_a (wx^2 + wy^2)) / 2 then adds, by Lagrange's
equations (g' = vz for a flat base), the masses to the mass matrix and the forces
(m_a vz^2 - I_a w^2) / (2 g) on z and (I_a / g) vz w on the tilt rates (Kirchhoff's
potential-flow form; with viscosity the coefficients change by order one: Kuzma, Appl. Sci.
Res. 18, 15 (1967)).

In MuJoCo: the masses as the armature of the free joint's z, roll and pitch dofs, reset
before every step from the base centre's gap at the step's start (held through its stages),
the velocity terms as qfrc_applied. The gap is floored at g_0 (the base resting on the
grains still leaves air between them; its value is unknown, so it is scanned), and the
strength is scanned around the estimate. Free joint, seed 0, the default bed. Prints, per
case, the speed, the longest run of one-period lift-offs and its highest hop (O2 asks >= 10
periods within 2 A), the longest period-doubled run (O4 on cornmeal at 3 V), the visible hops
per period and the tilt amplitude. Events from the bed contact's presence (``data.ncon``),
so the baseline's runs can differ by a period from the scorecard's recorder.
"""

from __future__ import annotations

import functools
import math
import time
from typing import Any

import mujoco
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from trial_common import SOFT_CONTACT, command_line, finish, parse_args, step_gait

import hopper_mj
from hopper_mj.physics import aero
from hopper_mj.physics.params import HopperParams

AIR_DENSITY_KG_M3 = 1.2
DOF_Z, DOF_ROLL, DOF_PITCH = 2, 3, 4  # the free joint's world z and body-frame x, y rates
MIN_GAP_A = 1e-3  # FilmInertia's state at smaller gaps: the film's resistance keeps it at ~0
CASES: tuple[tuple[str, float, float, float], ...] = (
    # (substrate, voltage_v, strength against the estimate, gap floor g_0 in A)
    ("poppy", 5.5, 0.0, 0.5), ("poppy", 5.5, 0.5, 0.5), ("poppy", 5.5, 1.0, 0.5),
    ("poppy", 5.5, 2.0, 0.5), ("poppy", 5.5, 1.0, 0.25), ("poppy", 5.5, 1.0, 1.0),
    ("millet", 5.5, 0.0, 0.5), ("millet", 5.5, 1.0, 0.5), ("millet", 5.5, 2.0, 0.5),
    ("cornmeal", 3.0, 0.0, 0.5), ("cornmeal", 3.0, 1.0, 0.5))


@functools.cache  # a sparse solve each; every run of a trial asks for the same two numbers
def square_integrals(n: int = 120) -> tuple[float, float]:
    """(kappa_z, kappa_t): -int phi and -int x psi over the unit square centred on 0, with
    del^2 phi = 1 and del^2 psi = x, both 0 on the edges (finite differences, n x n cells)."""
    dx = 1.0 / n
    x = (np.arange(n) + 0.5) * dx - 0.5
    d2 = sp.diags([np.ones(n - 1), -2.0 * np.ones(n), np.ones(n - 1)], [-1, 0, 1]).tolil()
    d2[0, 0] = d2[n - 1, n - 1] = -3.0  # the wall half a cell out: ghost = -inside
    d2 = d2.tocsr() / dx**2
    eye = sp.identity(n)
    lap = (sp.kron(d2, eye) + sp.kron(eye, d2)).tocsc()
    xx = np.repeat(x, n)  # first index is x
    phi = spl.spsolve(lap, np.ones(n * n))
    psi = spl.spsolve(lap, xx)
    return float(-phi.sum() * dx**2), float(-(psi * xx).sum() * dx**2)


class AddedAir:
    """The air's added masses on a free platform's model, set before each step from the gap
    at the step's start (the module docstring's method); ``strength`` 0 adds nothing."""

    def __init__(self, p: HopperParams, model: mujoco.MjModel, strength: float, floor_a: float,
                 kappa: tuple[float, float]) -> None:
        lx, wy = p.platform_length_m, p.platform_width_m
        self.kz = strength * kappa[0] * AIR_DENSITY_KG_M3 * lx**2 * wy**2  # m_a = kz / g
        self.kt = strength * kappa[1] * AIR_DENSITY_KG_M3 * lx**3 * wy**3  # I_a = kt / g
        self.floor_m = floor_a * p.amplitude_m
        self.armature = model.dof_armature.copy()

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, gap_m: float) -> None:
        """Set the armature for ``gap_m`` and add the velocity forces to qfrc_applied."""
        kz, kt = self.kz, self.kt
        g = max(gap_m, 0.0) + self.floor_m
        model.dof_armature[DOF_Z] = self.armature[DOF_Z] + kz / g
        model.dof_armature[DOF_ROLL] = self.armature[DOF_ROLL] + kt / g
        model.dof_armature[DOF_PITCH] = self.armature[DOF_PITCH] + kt / g
        if gap_m > 0.0:  # the velocity forces, where the masses vary (above the floor)
            f = data.qfrc_applied
            vz, wx, wyr = data.qvel[DOF_Z], data.qvel[DOF_ROLL], data.qvel[DOF_PITCH]
            f[DOF_Z] += 0.5 * (kz * vz**2 - kt * (wx**2 + wyr**2)) / g**2
            f[DOF_ROLL] += kt * vz * wx / g**2
            f[DOF_PITCH] += kt * vz * wyr / g**2


class FilmInertia:
    """The film path's air with its inertia where it acts, in the gap's path in parallel with
    the bed's, one state per mode (benchmarks/film_inertia_trial.py's docstring): ``apply``
    adds the difference from the quasi-static law and advances the states."""

    def __init__(self, p: HopperParams, law: aero.AeroLaw, beta: float | tuple[float, float],
                 kappa: tuple[float, float]) -> None:
        beta_bed, beta_film = beta if isinstance(beta, tuple) else (beta, beta)
        sc = p.suction
        if not math.isfinite(sc.alpha_bed):
            raise ValueError(f"substrate={p.substrate!r}: the trial needs a bed the air flows "
                             "through (poppy, cornmeal, millet, salt)")
        k = law.mass_kg * law.omega_rad_s
        second = law.patch_weight @ law.patch_pos_m[:, :2] ** 2  # (sum w x^2, sum w y^2)
        s_roll, s_pitch = float(second[1]), float(second[0])  # roll turns y into z
        self.r_bed = np.array([k * sc.alpha_bed, beta_bed * k * sc.alpha_bed * s_roll,
                               beta_bed * k * sc.alpha_bed * s_pitch])
        self.r_film_at_a = np.array([k * sc.alpha_film, beta_film * k * sc.alpha_film * s_roll,
                                     beta_film * k * sc.alpha_film * s_pitch])
        lx, wy = p.platform_length_m, p.platform_width_m
        rho = AIR_DENSITY_KG_M3
        self.inertance_m = np.array([kappa[0] * rho * lx**2 * wy**2,
                                     kappa[1] * rho * lx**3 * wy**3,
                                     kappa[1] * rho * lx**3 * wy**3])  # x 1/g: kg, kg m^2
        self.amplitude_m = p.amplitude_m
        self.lag = np.zeros(3)  # u - u_qs: m/s, then rad/s (roll, pitch)
        self.u_qs: np.ndarray | None = None  # the last step's quasi-static u

    def apply(self, model: mujoco.MjModel, d: mujoco.MjData, gap_m: float) -> None:
        """Add this step's force (qfrc_applied) and advance the states over the step."""
        timestep_s = model.opt.timestep
        g = max(gap_m, MIN_GAP_A * self.amplitude_m)
        z = g / self.amplitude_m
        rate = d.qvel[[DOF_Z, DOF_ROLL, DOF_PITCH]]
        r_b, r_f, mass = self.r_bed, self.r_film_at_a / z**3, self.inertance_m / g
        u_qs = r_b * rate / (r_b + r_f)
        if self.u_qs is None:
            self.u_qs = u_qs
        u = u_qs + self.lag
        force = r_b * self.lag
        force[0] -= 0.5 * float(mass @ u**2) / g  # d/dg of the film's kinetic energy
        d.qfrc_applied[[DOF_Z, DOF_ROLL, DOF_PITCH]] += force
        # the lag w = u - u_qs: w' = -decay w - u_qs' + (v_z / g) u_qs, exactly over the step
        # with u_qs' the last step's change (a thin film's fast decay leaves w ~ -u_qs' / decay)
        decay = (r_b + r_f) / mass - rate[0] / g
        drive = -(u_qs - self.u_qs) / timestep_s + rate[0] / g * u_qs
        x = decay * timestep_s
        gain = np.where(np.abs(x) > 1e-12, -np.expm1(-x) / np.where(x == 0, 1, decay),
                        timestep_s)
        self.lag = self.lag * np.exp(-x) + drive * gain
        self.u_qs = u_qs


def run_case(substrate: str, voltage_v: float, strength: float, floor_a: float, *,
             duration_s: float, kappa: tuple[float, float], seed: int = 0) -> dict[str, Any]:
    """One 3D run with the added masses (strength 0: the default model), measured."""
    p = HopperParams(substrate=substrate, voltage_v=voltage_v, **SOFT_CONTACT)
    hop = hopper_mj.Hopper(p, seed=seed)
    m, d = hop.model, hop.data
    air = AddedAir(p, m, strength, floor_a, kappa)
    n = int(round(duration_s / m.opt.timestep))
    omega, a = p.omega_rad_s, p.amplitude_m
    tau, gap_a, x_m, pitch = (np.empty(n) for _ in range(4))
    contact = np.empty(n, dtype=bool)
    with hop.suction():
        gap = hop.gap_m
        for i in range(n):
            d.qfrc_applied[:] = 0.0
            air.apply(m, d, gap)
            hop.step()  # raises SimulationDiverged, naming the time, if it goes unstable
            gap = hop.gap_m  # the Stepper notices the step: one mj_forward for the new state
            tau[i], gap_a[i], x_m[i] = omega * d.time, gap / a, d.qpos[0]
            pitch[i], contact[i] = hop.pitch_rad, d.ncon > 0  # ncon of that forward
    return {"substrate": substrate, "voltage_v": voltage_v, "strength": strength,
            "floor_a": floor_a, "added_mass_at_a": air.kz / a / p.mass_kg if air.kz else 0.0,
            **step_gait(tau, gap_a, x_m, pitch, contact, omega)}


def markdown(rows: list[dict[str, Any]], kappa: tuple[float, float], duration_s: float,
             command: str) -> str:
    head = (f"# The air's inertia in the gap: a trial\n\nGenerated by `{command}` "
            "(method in its docstring); the reading is in docs/validation_reading.md.\n\n"
            f"kappa_z = {kappa[0]:.4f}, kappa_t = {kappa[1]:.3g}; {duration_s:g} s, free joint, "
            "seed 0, the default bed. Strength 0 is the default model. m_a(A) / M: the heave "
            "mass at a gap of one A, against the mechanism's mass.\n\n"
            "| bed | V | strength | g_0 (A) | m_a(A) / M | speed (cm/s) | one-period run "
            "(periods) | its highest hop (A) | two-period run | hops per period | tilt (deg) |\n"
            + "|---" * 11 + "|\n")
    lines = [
        f"| {r['substrate']} | {r['voltage_v']:g} | {r['strength']:g} | {r['floor_a']:g} | "
        f"{r['added_mass_at_a']:.2f} | {r['speed_cm_s']:.1f} | {r['period1_periods']} | "
        f"{r['period1_max_apex_a']:.2f} | {r['period2_periods']} | {r['hops_per_period']:.2f} | "
        f"{r['tilt_deg']:.2f} |" for r in rows]
    return head + "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    args = parse_args(__doc__, argv)
    kappa = square_integrals()
    rows = []
    for case in CASES:
        t0 = time.perf_counter()
        rows.append(run_case(*case, duration_s=args.duration_s, kappa=kappa))
        print(f"  {case}: {rows[-1]['period1_periods']} one-period, "
              f"{time.perf_counter() - t0:.1f} s", flush=True)
    command = command_line("air_inertia_trial", args.out)
    finish(markdown(rows, kappa, args.duration_s, command), args.out)


if __name__ == "__main__":
    main()
